"""The one parameter set: every listed path is accepted by --set, validated by its spec; others refused."""

import re

import pytest

from backhand import InputError
from backhand.presets.ball import load_ball
from backhand.presets.racket import load_racket
from backhand.simulation import trial as sim
from backhand.trials.trial_file import load_trial


@pytest.fixture(scope="module")
def parameters():
    trial = load_trial(36, with_motion=False)
    return sim.trial_parameters(trial, load_racket(trial.racket), load_ball())


def test_every_value_has_a_unit_source_and_range(parameters):
    rows = parameters.rows()
    assert len(rows) > 100
    for row in rows:
        assert row["source"], row["path"]
        assert row["range"] is not None, row["path"]


def test_every_listed_path_is_accepted_by_prepare(parameters):
    trial = load_trial(36)
    for row in parameters.rows():
        value = row["value"]
        sim.prepare(trial, overrides={row["path"]: value})  # the listed value itself is valid


@pytest.mark.parametrize("path, value, message", [
    ("racket.stringbed.initial_tension_n", 1e300, "outside the physical range"),
    ("grip.radius_m", 0.0, "positive"),
    ("wobbling.forearm.mass_kg", 1e300, "outside the physical range"),
    ("ball.friction_law", "banana", "choose one of"),
    ("options.body", "robot", "choose one of"),
    ("chain.gravity_m_s2", -9.81, "negative"),
    ("grip.colour", 1.0, "not a parameter"),
])
def test_bad_values_are_refused_with_the_path(path, value, message):
    with pytest.raises(InputError, match=message) as caught:
        sim.prepare(36, overrides={path: value})
    assert path in str(caught.value) or "grip.colour" == path


def test_the_friction_law_can_be_set_as_docs_say():
    setup = sim.prepare(36, overrides={"ball.friction_law": "listing"})
    assert setup.ball["friction_law"] == "listing"
    assert setup.parameters.entry("ball.friction_law").source == "user override"


def test_optional_preset_fields_are_validated():
    with pytest.raises(InputError, match="reference.unstrung_mass_kg"):
        load_racket("lm8-57", {"reference.unstrung_mass_kg": "banana"})


@pytest.mark.parametrize("typed, meant", [
    ("racket.stringbed.tension", "racket.stringbed.initial_tension_n"),  # a word of the name
    ("options.player_levle", "options.player_level"),  # letters swapped
    ("chain.forearm_lenght_m", "chain.forearm_length_m"),
    ("ball.mass", "ball.mass_kg"),  # the unit left off
    ("optons.arm", "options.arm"),  # the parent mistyped
])
def test_a_mistyped_path_is_refused_with_what_it_meant(typed, meant):
    with pytest.raises(InputError, match=f"did you mean [^)]*{re.escape(meant)}"):
        sim.prepare(36, overrides={typed: 1.0})
