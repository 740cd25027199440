"""The torque-driven distal arm in the full backhand (options.arm = torque-driven): without the
ball it follows the trial's motion when its activations follow the swing's plan; its joint loads
are the chain's inverse dynamics of its own motion, by either formulation; the applied joint torques
are the generalised torques of that motion; grip tightness scales the grip."""

from dataclasses import replace

import numpy as np
import pytest

from backhand.components.arm import JOINTS
from backhand.errors import InputError
from backhand.loads.newton_euler import joint_reactions
from backhand.motion.columns import INDEX
from backhand.player.strength import load_strength
from backhand.simulation import arm
from backhand.simulation import trial as sim
from backhand.simulation.arm import run_distal, run_motion
from backhand.simulation.body_loads import external_loads
from backhand.simulation.racket_group import racket_parameter_values
from backhand.simulation.wobbling import run_wobbling

TORQUE_DRIVEN = {"options.arm": "torque-driven"}
# Activations that follow the swing's plan from the first instant: the arm's inverse dynamics, forwards.
TRACKING = TORQUE_DRIVEN | {"options.ball": False, "options.reaction_ms": 0.0, "options.after_reaction": "swing-plan",
                            "options.activation_rise_ms": 0.001, "options.co_contraction": 0.0}


def _stronger(factor: float):
    """The bundled subject with every generator's torques scaled by ``factor``."""
    strength = load_strength()
    return {joint: {movement: replace(p, t0_nm=factor * p.t0_nm, tmax_nm=factor * p.tmax_nm)
                    for movement, p in movements.items()} for joint, movements in strength.items()}


@pytest.mark.parametrize("level", ["trial", "skilled", "intermediate", "novice"])
def test_without_the_ball_the_arm_follows_the_trial(level, monkeypatch):
    # Trial 36's reconstructed swing needs more than the subject's strength about the wrist's own axes
    # some 20 ms after impact (the next test): here a subject three times as strong, so that the
    # inverse dynamics is never cut off at full activation and the check is of the dynamics alone.
    # Each player level's rebuilt swing (docs/arm.md, "Players") is followed as well.
    monkeypatch.setattr(arm, "load_strength", lambda preset=None: _stronger(3.0))
    setup = sim.prepare(36, overrides=TRACKING | {"options.player_level": level})
    result = sim.simulate(setup, no_ball_baseline=False)
    t = result.series["time_s"].to_numpy()
    values, _, _ = setup.trial.motion.evaluate(t)
    for joint in JOINTS:
        error = np.degrees(np.abs(result.series[f"{joint.angle}_rad"] - values[:, INDEX[joint.angle]]))
        assert error.max() < 0.2, joint.angle
    # the activations did change: the plan is a history, not the impact's values held
    ulnar = result.series["activation_wrist_ulnar_deviation_ulnar_deviation"].to_numpy()
    radial = result.series["activation_wrist_ulnar_deviation_radial_deviation"].to_numpy()
    assert np.ptp(ulnar) + np.ptp(radial) > 0.05
    assert not any("needs more than" in w for w in result.summary["warnings"])


def test_the_subject_falls_short_of_the_swing_and_says_so():
    result = sim.simulate(sim.prepare(36, overrides=TRACKING), no_ball_baseline=False)
    assert any("needs more than the subject's" in w for w in result.summary["warnings"])
    assert max(result.summary["peak_activation"].values()) == pytest.approx(1.0)


def test_with_activations_held_the_free_arm_departs_from_the_trial():
    held = TRACKING | {"options.reaction_ms": 60.0}
    setup = sim.prepare(36, overrides=held)
    result = sim.simulate(setup, no_ball_baseline=False)
    values, _, _ = setup.trial.motion.evaluate(result.series["time_s"].to_numpy())
    error = np.degrees(np.abs(result.series["wrist_ulnar_deviation_rad"] - values[:, INDEX["wrist_ulnar_deviation"]]))
    assert error.max() > 1.0  # so the tracking test above can fail


@pytest.fixture(scope="module")
def short_run():
    setup = sim.prepare(36, point="0,-1", overrides=TORQUE_DRIVEN, end_ms=10.0, sample_ms=0.25)
    return setup, sim.simulate(setup, no_ball_baseline=False)


def test_joint_loads_of_the_run_by_kane_and_newton_euler_agree(short_run):
    setup, result = short_run
    other = sim.simulate(sim.prepare(36, point="0,-1", overrides=TORQUE_DRIVEN | {
        "options.joint_load_method": "newton-euler"}, end_ms=10.0, sample_ms=0.25), no_ball_baseline=False)
    for column in ("elbow_force_n", "wrist_force_n", "elbow_torque_supination_nm", "elbow_torque_flexion_nm",
                   "wrist_torque_flexion_nm", "wrist_torque_ulnar_deviation_nm", "shoulder_torque_flexion_nm"):
        a, b = result.series[column].to_numpy(), other.series[column].to_numpy()
        np.testing.assert_allclose(a, b, rtol=1e-6, atol=1e-6 * np.abs(a).max(), err_msg=column)


def test_the_applied_joint_torques_are_the_generalised_torques_of_the_motion():
    """Newton-Euler on the run's motion, with the grip and tissue forces on the bones: the net joint
    torques about the free joints' axes are what the generators, passive torques and dampers applied."""
    setup = sim.prepare(36, point="0,-1", overrides=TORQUE_DRIVEN, end_ms=10.0, sample_ms=0.25)
    fine = sim.chain_state_from_motion(setup.trial.motion, sim.time_grid(setup.end_s), setup.chain)
    out = run_distal(setup, fine)
    series = out["series"]
    chain = run_motion(fine, series, out["joints"], series["time_s"])
    upper = run_wobbling(setup, fine, "upper_arm")
    loads = external_loads(setup, chain, series, upper, series)
    reactions = joint_reactions(chain, chain.params, loads.resolve(chain))
    forearm, hand = chain.bodies["forearm"], chain.bodies["hand"]
    generalised = {
        "forearm_supination": np.einsum("ki,ki->k", reactions["elbow"][1], forearm.axis(1)),
        "wrist_flexion": np.einsum("ki,ki->k", reactions["wrist"][1], forearm.axis(3)),
        "wrist_ulnar_deviation": np.einsum("ki,ki->k", reactions["wrist"][1], hand.axis(2)),
    }
    for joint, torque in generalised.items():
        applied = series[f"arm_{joint}_torque_nm"]
        scale = np.abs(applied).max()
        assert scale > 0.5
        np.testing.assert_allclose(torque, applied, atol=0.02 * scale, err_msg=joint)


def test_grip_tightness_scales_stiffness_and_damping():
    normal = sim.prepare(36)
    tight = sim.prepare(36, overrides={"options.grip_tightness": "tight"})
    a, b = racket_parameter_values(normal, 25.0, 1.0), racket_parameter_values(tight, 25.0, 1.0)
    assert b["grip.hypothenar_stiffness_n_m"] == pytest.approx(2 * a["grip.hypothenar_stiffness_n_m"])
    assert b["grip.torsion_damping_nms_rad"] == pytest.approx(np.sqrt(2) * a["grip.torsion_damping_nms_rad"])
    assert b["grip.hypothenar_preload_n"] == a["grip.hypothenar_preload_n"]


def test_unsupported_choices_are_refused():
    with pytest.raises(InputError, match="options.torque_driven_joints"):
        sim.prepare(36, overrides={"options.torque_driven_joints": ["elbow_flexion"]})
    with pytest.raises(InputError, match="options.reaction_ms"):
        sim.prepare(36, overrides={"options.reaction_ms": -1.0})
    with pytest.raises(InputError, match="options.arm"):
        sim.simulate(sim.prepare(36, overrides=TORQUE_DRIVEN | {"options.racket": False}))


def test_the_angle_driven_summary_says_why_forced_flexion_is_null():
    summary = sim.simulate_trial(36, end_ms=5.0).summary
    assert summary["forced_wrist_flexion_deg"] is None
    assert any("forced_wrist_flexion_deg is null" in w for w in summary["warnings"])
    assert isinstance(summary["racket_rotation_in_hand_deg"], float)
    assert summary["peak_wrist_extension_torque_nm"] >= 0
