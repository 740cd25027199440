"""The preparation for impact and the player levels (docs/arm.md, "Players"): the co-contraction and
grip-force laws, the grip's stiffness following the grip force, each level's swing meeting the
trial's racket at impact with the level's wrist, within the subject's strength, and bad input
refused."""

import math

import numpy as np
import pytest

from backhand.errors import InputError
from backhand.motion.chain import ChainParameters
from backhand.motion.columns import INDEX
from backhand.presets.players import level_values
from backhand.simulation import preparation
from backhand.simulation import trial as sim
from backhand.simulation.racket_group import racket_parameter_values
from backhand.trials.reconstruct import impact_point_offset
from backhand.trials.trial_file import trial_targets


def test_the_preparation_rises_from_its_baseline_at_onset_to_its_level():
    p = sim.prepare(36, overrides={"preparation.co_contraction_baseline": 0.1, "options.co_contraction": 0.5,
                                   "preparation.co_contraction_onset_ms": -100.0,
                                   "preparation.co_contraction_rise_ms": 120.0}).parameters
    t = np.linspace(-0.2, 0.05, 251)
    co = preparation.co_contraction(p, t)
    assert co[t <= -0.1] == pytest.approx(0.1)
    assert co[t >= 0.02 - 1e-12] == pytest.approx(0.5)
    assert np.all(np.diff(co) >= -1e-15)
    # the quintic's middle: half-way at the middle of the rise, still rising at impact
    assert float(preparation.co_contraction(p, -0.04)) == pytest.approx(0.3)
    assert 0.1 < float(preparation.co_contraction(p, 0.0)) < 0.5


def test_the_grip_stiffness_follows_the_grip_force_at_impact():
    normal = sim.prepare(36)
    half = sim.prepare(36, overrides={"preparation.grip_force_n": 20.0})
    loose = sim.prepare(36, overrides={"options.grip_tightness": "loose"})
    a, b, c = (racket_parameter_values(s, 25.0, 1.0) for s in (normal, half, loose))
    assert preparation.grip_force_at_impact(normal.parameters) == pytest.approx(40.0)
    assert b["grip.thenar_stiffness_n_m"] == pytest.approx(0.5 * a["grip.thenar_stiffness_n_m"])
    assert b["grip.hypothenar_damping_ns_m2"] == pytest.approx(math.sqrt(0.5) * a["grip.hypothenar_damping_ns_m2"])
    for key in ("grip.thenar_stiffness_n_m", "grip.torsion_stiffness_nm_rad", "grip.torsion_damping_nms_rad"):
        assert c[key] == pytest.approx(b[key])  # the shortcut is the same grip force
    # a grip still tightening at impact: the force there, not the level
    rising = sim.prepare(36, overrides={"preparation.grip_onset_ms": -10.0, "preparation.grip_rise_ms": 20.0})
    assert 20.0 < preparation.grip_force_at_impact(rising.parameters) < 40.0


def test_a_player_level_sets_its_preparation_unless_set_by_hand():
    skilled = sim.prepare(36, overrides={"options.player_level": "skilled"}).parameters
    values = level_values("skilled")
    assert skilled["options.co_contraction"] == values["co_contraction"]
    assert skilled["preparation.grip_force_n"] == values["grip_force_n"]
    mine = sim.prepare(36, overrides={"options.player_level": "elite", "options.co_contraction": 0.33}).parameters
    assert mine["options.co_contraction"] == 0.33
    assert mine["preparation.grip_force_n"] == values["grip_force_n"]  # elite is skilled


@pytest.mark.parametrize("level", ["skilled", "novice"])
def test_a_level_swing_meets_the_trials_racket_with_its_own_wrist(level):
    trial = sim.prepare(36).trial
    setup = sim.prepare(36, overrides={"options.player_level": level})
    values = level_values(level)
    q, qd, _ = setup.trial.motion.evaluate(np.zeros(1))
    wrist = INDEX["wrist_flexion"]
    assert math.degrees(q[0, wrist]) == pytest.approx(values["wrist_flexion_deg"], abs=1.5)
    assert qd[0, wrist] == pytest.approx(values["wrist_flexion_rate_rad_s"], abs=0.3)
    # the same racket pose and velocity at impact: the hand carries the racket in the listing's grip frame
    own, rebuilt = (t.chain_state(np.zeros(1)).bodies["hand"] for t in (trial, setup.trial))
    np.testing.assert_allclose(rebuilt.rotation[0], own.rotation[0], atol=1e-4)
    offset = impact_point_offset(trial_targets(trial), ChainParameters.listing())
    # (to the splines' fit of the 500 Hz samples: a tenth of a millimetre, a few mm/s)
    for kind, atol in (("position", 1e-4), ("velocity", 3e-3)):
        np.testing.assert_allclose(getattr(rebuilt.point(offset), kind)[0], getattr(own.point(offset), kind)[0],
                                   atol=atol, err_msg=kind)
    # while the wrist's share of it is the level's own
    assert abs(qd[0, wrist] - trial.motion.evaluate(np.zeros(1))[1][0, wrist]) > 3.0
    # and within the subject's strength before impact (the reconstruction's measure over the last 10 ms)
    measures = setup.swing["constraint_measures"]
    assert measures["swing_strength_ratio_before_impact_max"] <= 1.0


def test_bad_preparations_and_levels_are_refused():
    with pytest.raises(InputError, match="options.player_level"):
        sim.prepare(36, overrides={"options.player_level": "pro"})
    with pytest.raises(InputError, match="preparation.co_contraction_onset_ms"):
        sim.prepare(36, overrides={"preparation.co_contraction_onset_ms": 20.0})
    with pytest.raises(InputError, match="preparation.grip_onset_ms"):
        sim.prepare(36, overrides={"preparation.grip_onset_ms": 5.0})
    with pytest.raises(InputError, match="preparation.grip_force_n"):
        sim.prepare(36, overrides={"preparation.grip_force_n": -10.0})



def test_an_ensemble_of_a_level_swing_is_refused():
    from backhand.simulation.ensemble import run_ensemble

    with pytest.raises(InputError, match="--ensemble"):
        run_ensemble(sim.prepare(36).trial, 2, overrides={"options.player_level": "skilled"})
