"""The ensemble of plausible reconstructions: every member meets the impact conditions and the
statements of motion.constraints, the same seed gives the same members, and the ranges are the
members' percentiles."""

import numpy as np
import pytest

from backhand.motion.chain import ChainParameters, chain_state_from_motion
from backhand.motion.columns import INDEX
from backhand.motion.reconstruct import GRIP_ORIENTATION_RAD, impact_point_offset, in_hand_velocity, racket_rotation
from backhand.motion.rotations import matrix
from backhand.motion.trials import load_trial, trial_targets
from backhand.simulation import ensemble


@pytest.fixture(scope="module")
def trial36():
    return load_trial(36)


@pytest.fixture(scope="module")
def members36(trial36):
    return ensemble.members(trial36, 2, seed=7)


def test_every_member_meets_the_impact_constraints(trial36, members36):
    nominal = trial_targets(trial36)
    velocity_sd = ensemble.UNCERTAINTY["racket_velocity_m_s"][0]
    params = ChainParameters.listing()
    for m in members36:
        state = chain_state_from_motion(m.motion, np.array([0.0]), params)
        hand = state.bodies["hand"]
        offset = impact_point_offset(m.targets, params)
        point = hand.point(offset)
        # the impact point at the ball, the racket face as the member's face angles, its velocity drawn
        assert np.allclose(point.position[0], trial36.ball_position_m, atol=1e-6)
        # the face normal E2 as the member's tilt and yaw say (the elevation turns about the normal)
        normal = (hand.rotation[0] @ matrix(*GRIP_ORIENTATION_RAD))[:, 1]
        expected = racket_rotation(0.0, m.targets.face_tilt_rad, m.targets.face_yaw_rad)[:, 1]
        assert np.allclose(normal, expected, atol=1e-6)
        carried = np.asarray(m.targets.racket_velocity_m_s) - hand.rotation[0] @ in_hand_velocity(m.targets)
        assert np.allclose(point.velocity[0], carried, atol=2e-3)
        # the drawn conditions stay within the documented uncertainty (cut at CLIP_SD)
        drawn = np.asarray(m.targets.racket_velocity_m_s) - np.asarray(nominal.racket_velocity_m_s)
        assert np.all(np.abs(drawn) <= ensemble.CLIP_SD * velocity_sd + 1e-12)
        assert np.any(np.abs(drawn) > 1e-6)  # and they were actually perturbed


def test_every_member_keeps_the_statements(trial36, members36):
    """Checked on the member's own motion, not on the solver's report: the racket almost in line
    with the forearm 7 ms after impact (6.3.4), the wrist extending before impact (2.2.7)."""
    from backhand.motion.constraints import Constraints, in_line_angle

    c, slack = Constraints(), ensemble.ACCEPT_EXCESS
    params = ChainParameters.listing()
    for m in members36:
        state = chain_state_from_motion(m.motion, np.array([c.in_line_time_s]), params)
        angle = in_line_angle(state, matrix(*GRIP_ORIENTATION_RAD))[0]
        assert angle <= c.in_line_max_rad + slack * c.in_line_tolerance_rad
        _, rates, _ = m.motion.evaluate(np.arange(-0.030, 0.0, 0.002))
        assert rates[:, INDEX["wrist_flexion"]].max() <= slack * c.wrist_extending_tolerance_rad_s
        assert max(m.constraint_excess.values()) <= slack


def test_members_differ_and_the_same_seed_repeats(trial36, members36):
    """A member depends only on (seed, index): the first of a one-member ensemble is the first
    of a larger one, and another seed gives another member."""
    again = ensemble.members(trial36, 1, seed=7)
    other = ensemble.members(trial36, 1, seed=8)
    assert np.array_equal(members36[0].motion.samples, again[0].motion.samples)
    assert not np.allclose(members36[0].motion.samples, members36[1].motion.samples)
    assert not np.allclose(members36[0].motion.samples, other[0].motion.samples)


def test_ranges_are_the_members_percentiles(trial36, members36):
    result = ensemble.run_ensemble(trial36, 2, seed=7)
    runs = result["ensemble"]["runs"]
    for run, member in zip(runs, members36, strict=True):  # the same members as members() gives
        assert run["racket_velocity_m_s"] == list(member.targets.racket_velocity_m_s)
    for key, measure in ensemble.MEASURES.items():
        values = [r[measure] for r in runs]
        p5, median, p95 = result[key]
        assert median == pytest.approx(np.median(values))
        assert min(values) <= p5 <= median <= p95 <= max(values)


def test_ensemble_size_is_checked(trial36):
    from backhand.errors import InputError

    with pytest.raises(InputError, match="ensemble"):
        ensemble.members(trial36, 0)
