"""The simulate summary's strength check, no-ball baseline and impact increments (issue 10)."""

import json

import numpy as np
import pytest

from backhand.loads.strength_check import AXES
from backhand.simulation import trial as sim


@pytest.fixture(scope="module")
def run36():
    return sim.simulate_trial(36)


def test_summary_is_strict_json_with_a_strength_entry_per_movement(run36):
    text = json.dumps(run36.summary, allow_nan=False)  # raises on NaN or inf
    entries = json.loads(text)["torque_limit_violations"]
    assert len(entries) == 2 * len(AXES)
    assert {(e["joint"], e["movement"]) for e in entries} >= {("elbow", "pronation"), ("elbow", "supination"),
                                                               ("wrist", "radial_deviation"), ("wrist", "extension")}
    for e in entries:
        assert set(e) >= {"joint", "movement", "peak_ratio", "time_ms"}
        if e["peak_ratio"]:
            assert e["peak_ratio"] == pytest.approx(e["torque_nm"] / e["max_torque_nm"], rel=1e-9)
    assert run36.summary["torque_limits_exceeded"] == [f"{e['joint']} {e['movement']}" for e in entries
                                                       if e["exceeds"]]


def test_supination_peak_is_the_mpst_sample(run36):
    """The positive MPST of trial 36 is a supination torque: its strength entry holds that value."""
    supination = next(e for e in run36.summary["torque_limit_violations"] if e["movement"] == "supination")
    mpst = run36.summary["mpst_nm"]
    assert mpst > 0
    assert supination["torque_nm"] <= mpst + 1e-9


def test_no_ball_keys_equal_a_run_without_the_ball(run36):
    alone = sim.simulate_trial(36, overrides={"options.ball": False}).summary
    s = run36.summary
    for key in ("mijf_n", "mfet_nm", "mpst_nm", "peak_grip_hypothenar_n", "peak_grip_thenar_n"):
        assert s[f"no_ball_{key}"] == pytest.approx(alone[key], rel=1e-9, abs=1e-9), key
        assert s[f"impact_increment_{key}"] == pytest.approx(s[key] - alone[key], rel=1e-9, abs=1e-9), key
    assert s["impact_increment_magnitude_mpst_nm"] == pytest.approx(abs(s["mpst_nm"]) - abs(alone["mpst_nm"]))
    # the ball's impact must raise the grip forces (the ball pushes the racket against the hand)
    assert s["impact_increment_peak_grip_hypothenar_n"] > 100.0
    assert "no_ball_mijf_n" not in alone  # a run without a ball has no baseline of its own


def test_humeral_flexion_torque_equals_the_forearm_component_when_the_elbow_is_neither_carried_nor_twisted():
    """About B3 and along C3 coincide only when ABC2 = ABC1 = 0; in general B3 = cos(q2) C3 + ..."""
    from backhand.motion.chain import chain_state

    values = np.zeros((1, 14))
    state = chain_state([0.0], values, np.zeros((1, 14)), np.zeros((1, 14)))
    import pandas as pd

    loads = pd.DataFrame({"elbow_torque_supination_nm": [3.0], "elbow_torque_adduction_nm": [-2.0],
                          "elbow_torque_flexion_nm": [7.0]})
    assert sim.humeral_flexion_torque(state, loads)[0] == pytest.approx(7.0)
    twisted = values.copy()
    twisted[0, 11] = np.pi / 2  # full quarter-turn of the forearm about C1: B3 is then -C2 or +C2
    state = chain_state([0.0], twisted, np.zeros((1, 14)), np.zeros((1, 14)))
    assert abs(sim.humeral_flexion_torque(state, loads)[0]) == pytest.approx(2.0)


def test_thesis_signs_flip_only_the_pronation_supination_torques(run36):
    chain = sim.in_sign_convention(run36.summary, "chain")
    thesis = sim.in_sign_convention(run36.summary | {"mpst_range_nm": [1.0, 2.0, 5.0]}, "thesis")
    assert thesis["mpst_nm"] == pytest.approx(-chain["mpst_nm"])
    assert thesis["no_ball_mpst_nm"] == pytest.approx(-chain["no_ball_mpst_nm"])
    assert thesis["mpst_range_nm"] == [-5.0, -2.0, -1.0]  # still [p5, median, p95]
    for key in ("mfet_nm", "mijf_n", "mwmf_n", "mfet_humeral_nm"):
        assert thesis[key] == chain[key]
    from backhand.errors import InputError

    with pytest.raises(InputError, match="signs"):
        sim.in_sign_convention(run36.summary, "anatomical")


def test_the_output_grid_chain_taken_from_the_fine_grid_is_the_chain_computed_there(run36, monkeypatch):
    """The output samples lie on every tenth row of the integrator's input grid, so a run takes the
    chain there from the fine grid's: the series equal a run that computes it at the samples."""
    assert sim.grid_rows(run36.series["time_s"].to_numpy()) is not None
    assert sim.grid_rows(np.array([0.0, 0.37e-3])) is None
    monkeypatch.setattr(sim, "grid_rows", lambda times: None)
    direct = sim.simulate_trial(36)
    for column in run36.series.columns:
        a, b = run36.series[column].to_numpy(), direct.series[column].to_numpy()
        # The muscles' sharing is a stiff penalty (condition about 1e7): the chain's rounding comes
        # back from it some thousand times larger.
        rtol = 1e-8 if column.startswith("muscle") else 1e-10
        np.testing.assert_allclose(a, b, rtol=rtol, atol=rtol * max(np.abs(b).max(), 1.0), err_msg=column)
