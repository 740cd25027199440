"""Every parameter path of ``backhand parameters`` given a value outside its range or of the
wrong type through ``--set``: refused with exit 2 and the path named, before anything runs.
The bad values are generated from the listed ranges, so a new parameter is fuzzed too."""

from __future__ import annotations

import math

import pytest
from contract import assert_refused

from backhand.presets.ball import load_ball
from backhand.presets.racket import load_racket
from backhand.simulation.trial import trial_parameters
from backhand.trials.trial_file import load_trial


def _rows():
    trial = load_trial(36, with_motion=False)
    return trial_parameters(trial, load_racket(trial.racket), load_ball()).rows()


def bad_values(row) -> list[str]:
    """TOML texts that the row's spec must refuse: beyond each bound, not finite, wrong type."""
    value = row["value"]
    if isinstance(row["range"][0], str):  # a choice, or a list of choices
        return ["'no-such-choice'", "5"]
    low, high = row["range"]
    if isinstance(low, bool):
        return ["5", "'yes'"]
    if isinstance(value, list):  # a vector: any reals of a length
        return ["'x'", "[1.0, 'a']", "5"]
    out = ["nan", "inf", "'text'", "true"]
    out.append(repr(high * 10 + 1) if high is not None else "1e308")
    if low is not None:
        out.append(repr(low - (abs(low) + 1)))
    else:
        out.append("-1e308")
    return out


ROWS = _rows()
SIMULATE_CASES = [(row["path"], v) for row in ROWS for v in bad_values(row)]
EQUIPMENT_CASES = [(path, v) for path, v in SIMULATE_CASES if path.startswith(("racket.", "ball."))]


def test_the_generated_cases_cover_every_path():
    assert {path for path, _ in SIMULATE_CASES} == {row["path"] for row in ROWS}
    assert len(ROWS) > 100
    for row in ROWS:  # every number listed has finite bounds to generate from
        if isinstance(row["value"], float | int) and not isinstance(row["value"], bool):
            low, high = row["range"]
            assert low is not None and high is not None and math.isfinite(high), row["path"]


@pytest.mark.parametrize("path, text", SIMULATE_CASES)
def test_simulate_refuses_a_bad_set_value(path, text, capsys, workdir):
    assert_refused(["simulate", "--trial", "36", "--end-ms", "1", "--set", f"{path}={text}", "--json"], capsys,
                   names=path)


@pytest.mark.parametrize("path, text", EQUIPMENT_CASES)
def test_stringbed_experiment_refuses_a_bad_set_value(path, text, capsys, workdir):
    assert_refused(["experiment", "stringbed", "--speed", "25", "--set", f"{path}={text}", "--json"], capsys,
                   names=path.removeprefix("racket.").removeprefix("ball."))


@pytest.mark.parametrize("item, names", [
    ("=5", "--set"), ("racket.frame.length_m=", "racket.frame.length_m"), ("", "--set"),
    ("nonsense", "--set"), ("racket.frame.lenght_m=0.7", "racket.frame.lenght_m"),
    ("no.such.path=1", "no.such.path"),
])
def test_malformed_assignments(item, names, capsys, workdir):
    assert_refused(["simulate", "--trial", "36", "--end-ms", "1", "--set", item, "--json"], capsys, names=names)
