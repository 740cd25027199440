import dataclasses

import numpy as np
import pytest

from backhand import InputError
from backhand.motion.chain import ChainParameters
from backhand.motion.columns import INDEX
from backhand.motion.csvfile import read_csv
from backhand.trials import TRIAL_NUMBERS, load_trial
from backhand.trials.builder import write_trial_motion
from backhand.trials.reconstruct import impact_point_offset, in_hand_velocity, reconstruct
from backhand.trials.trial_file import face_angles_from_table, trial_targets

# Table 4.8 of the thesis: racket and groundstroke per trial.
TABLE_4_8 = {1: ("lm-prestige-57", "topspin"), 8: ("lm8-57", "topspin"), 24: ("lm8-57", "topspin"),
             31: ("lm-prestige-70", "topspin"), 36: ("lm8-75", "topspin"), 56: ("lm8-75", "slice")}


@pytest.mark.parametrize("number", TRIAL_NUMBERS)
def test_trial_files_hold_the_tables_and_say_reconstructed(number):
    trial = load_trial(number, with_motion=False)
    assert trial.reconstructed is True
    assert "RECONSTRUCTED" in trial.description
    assert (trial.racket, trial.groundstroke) == TABLE_4_8[number]
    np.testing.assert_allclose(trial.racket_velocity_m_s,
                               trial.relative_velocity_m_s + trial.ball_inbound_velocity_m_s, atol=1e-9)
    expected = face_angles_from_table(trial.racket_angles_deg)
    assert (trial.face_tilt_deg, trial.face_yaw_deg) == pytest.approx(expected)
    for path, source in trial.sources.items():
        assert source, f"{path} has no source"


def test_trial_values_spot_checks():
    t1, t36 = load_trial(1, with_motion=False), load_trial("trial-36", with_motion=False)
    assert t1.grip.hypothenar_damping_ns_m2 == 716500  # Table 4.7
    assert t1.grip.handle_torsion_stiffness_nm_rad == 70.0
    assert t36.grip.thenar_preload_n == 10.0
    # The listing's ball velocity (U35 = -9.0, U36 = -1.35) is trial 36's (Table 4.1).
    np.testing.assert_allclose(t36.ball_inbound_velocity_m_s, [0.0, -9.0, -1.35])
    assert load_trial(8, with_motion=False).impact_point != "0,0"


def test_unknown_trial_names_the_valid_ones():
    with pytest.raises(InputError) as err:
        load_trial(7)
    assert err.value.field == "trial"
    assert "1, 8, 24, 31, 36, 56" in err.value.fix


@pytest.mark.parametrize("number", TRIAL_NUMBERS)
def test_motion_meets_the_impact_conditions(number):
    trial = load_trial(number)
    state = trial.chain_state([-0.05, 0.0, 0.05])
    offset = impact_point_offset(trial_targets(trial), ChainParameters.listing())
    point = state.point("hand", offset)
    targets = trial_targets(trial)
    np.testing.assert_allclose(point.position[1], trial.ball_position_m, atol=1e-6)
    # the arm gives the impact point the racket velocity less the racket's own speed in the hand
    carried = trial.racket_velocity_m_s - state.bodies["hand"].rotation[1] @ in_hand_velocity(targets)
    np.testing.assert_allclose(point.velocity[1], carried, atol=2e-3)
    np.testing.assert_allclose(state.points["thorax_centre"].position[1], 0.0, atol=1e-9)
    speed = np.linalg.norm(point.velocity, axis=1)
    assert speed[1] > speed[0] and speed[1] > speed[2]  # fastest at impact, slowing after
    # The elbow within its range of motion at impact (the in-line racket of 6.3.4 and the listing's
    # ball position make it flex well beyond chapter 2's nearly straight arm: docs/trials.md).
    values, _, _ = trial.motion.evaluate([0.0])
    assert -5 < np.degrees(values[0, INDEX["elbow_flexion"]]) < 145


def test_trial_36_starts_at_rest_in_the_hand_so_its_arm_carries_the_whole_racket_velocity():
    """Trial 36's default is the racket at rest in the hand (docs/decisions.md): its rebuilt motion
    gives the impact point all of Table 6.3's racket velocity. The listing's U17..U22 would have
    taken some 3.7 m/s of it off the arm."""
    trial = load_trial(36)
    targets = trial_targets(trial)
    assert not trial.racket_in_hand_handle_velocity_m_s.any() and not trial.racket_in_hand_angle_rates_rad_s.any()
    np.testing.assert_array_equal(in_hand_velocity(targets), np.zeros(3))
    state = trial.chain_state([0.0])
    point = state.point("hand", impact_point_offset(targets, ChainParameters.listing()))
    np.testing.assert_allclose(point.velocity[0], trial.racket_velocity_m_s, atol=2e-3)
    listing = dataclasses.replace(targets, in_hand_handle_velocity_m_s=(-0.2, 3.5, 1.0),
                                  in_hand_angle_rates_rad_s=(1.42, -3.14, 0.55))
    assert 3.5 < np.linalg.norm(in_hand_velocity(listing)) < 4.0


@pytest.mark.parametrize("number", TRIAL_NUMBERS)
def test_prior_only_reconstruction_keeps_the_elbow_nearly_straight(number):
    """Chapter 2's nearly straight arm at impact (flexion 10..30 deg) is what the priors alone give."""
    rec = reconstruct(trial_targets(load_trial(number, with_motion=False)), method="priors")
    assert 10 < np.degrees(rec.impact_values[INDEX["elbow_flexion"]]) < 30


# Slow: the bundled file rebuilt from scratch, some 30 s. The fast set keeps the constrained
# reconstruction of trial 36 and its checks (tests/trials/test_constraints.py).
@pytest.mark.slow
def test_builder_reproduces_the_bundled_file(tmp_path):
    trial = load_trial(36, with_motion=False)
    rebuilt = read_csv(write_trial_motion(trial, tmp_path))
    bundled = read_csv(trial.motion_path)
    assert rebuilt.metadata == bundled.metadata
    np.testing.assert_allclose(rebuilt.time_s, bundled.time_s, rtol=0, atol=1e-12)
    # The reconstruction is a least-squares solve: its last digits differ between machines and
    # libraries (an iterative constrained solve), so the rebuilt angles need only agree to far
    # below a motion-capture error (1e-4 rad = 0.006 deg).
    np.testing.assert_allclose(rebuilt.values, bundled.values, rtol=0, atol=1e-4)
