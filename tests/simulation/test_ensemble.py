"""The ensemble of plausible reconstructions: every member meets the impact conditions and the
statements of trials.constraints, the same seed gives the same members, and the ranges are the
members' percentiles. The real members (constrained reconstructions, some 35 s each here) are the
slow tests; the fast set checks the draws and the ranges on prior-only stand-in members."""

import numpy as np
import pytest

from backhand.errors import InputError
from backhand.motion.chain import ChainParameters, chain_state_from_motion
from backhand.motion.columns import INDEX
from backhand.motion.rotations import matrix
from backhand.motion.spline import JointAngleHistory
from backhand.simulation import ensemble
from backhand.trials.reconstruct import (
    GRIP_ORIENTATION_RAD,
    impact_point_offset,
    in_hand_velocity,
    racket_rotation,
    reconstruct,
)
from backhand.trials.trial_file import load_trial, trial_targets


@pytest.fixture(scope="module")
def trial36():
    return load_trial(36)


@pytest.fixture(scope="module")
def members36(trial36):
    return ensemble.members(trial36, 2, seed=7)


@pytest.fixture(scope="module")
def stand_ins36(trial36):
    """Members as members() draws them (seed 7), each reconstructed from the priors alone: not
    plausible members, but what run_ensemble is given, at a second a member."""
    built = []
    for index in range(2):
        drawn, priors = ensemble.draw_inputs(trial_targets(trial36), np.random.default_rng([7, index]))
        rec = reconstruct(drawn, priors, method="priors")
        motion = JointAngleHistory(rec.time_s, rec.values, noise_sd=0.0, source=f"stand-in member {index}")
        built.append(ensemble.Member(index, drawn, priors, motion, 1, {}, {}))
    return built


@pytest.mark.slow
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


@pytest.mark.slow
def test_every_member_keeps_the_statements(trial36, members36):
    """Checked on the member's own motion, not on the solver's report: the racket almost in line
    with the forearm 7 ms after impact (6.3.4), the wrist extending before impact (2.2.7)."""
    from backhand.trials.constraints import Constraints, in_line_angle

    c, slack = Constraints(), ensemble.ACCEPT_EXCESS
    params = ChainParameters.listing()
    for m in members36:
        state = chain_state_from_motion(m.motion, np.array([c.in_line_time_s]), params)
        angle = in_line_angle(state, matrix(*GRIP_ORIENTATION_RAD))[0]
        assert angle <= c.in_line_max_rad + slack * c.in_line_tolerance_rad
        _, rates, _ = m.motion.evaluate(np.arange(-0.030, 0.0, 0.002))
        assert rates[:, INDEX["wrist_flexion"]].max() <= slack * c.wrist_extending_tolerance_rad_s
        assert max(m.constraint_excess.values()) <= slack


@pytest.mark.slow
def test_members_differ_and_the_same_seed_repeats(trial36, members36):
    """A member depends only on (seed, index): the first of a one-member ensemble is the first
    of a larger one, and another seed gives another member."""
    again = ensemble.members(trial36, 1, seed=7)
    other = ensemble.members(trial36, 1, seed=8)
    assert np.array_equal(members36[0].motion.samples, again[0].motion.samples)
    assert not np.allclose(members36[0].motion.samples, members36[1].motion.samples)
    assert not np.allclose(members36[0].motion.samples, other[0].motion.samples)


def _ranges_are_percentiles_of(result, members) -> list[list[float]]:
    """Checks the ensemble's runs are the members' and each range their percentiles; each
    measure's values."""
    runs = result["ensemble"]["runs"]
    for run, member in zip(runs, members, strict=True):
        assert run["racket_velocity_m_s"] == list(member.targets.racket_velocity_m_s)
    measured = []
    for key, measure in ensemble.MEASURES.items():
        values = [r[measure] for r in runs]
        p5, median, p95 = result[key]
        assert median == pytest.approx(np.median(values))
        assert min(values) <= p5 <= median <= p95 <= max(values)
        measured.append(values)
    return measured


@pytest.mark.slow
def test_ranges_are_the_members_percentiles(trial36, members36):
    # the same members as members() gives
    _ranges_are_percentiles_of(ensemble.run_ensemble(trial36, 2, seed=7), members36)


def test_ensemble_size_is_checked(trial36):
    with pytest.raises(InputError, match="ensemble"):
        ensemble.members(trial36, 0)


def test_a_draw_stays_within_the_uncertainty_and_repeats_from_its_stream(trial36):
    """The draws members() reconstructs (the fast counterpart of the member tests above)."""
    nominal = trial_targets(trial36)
    velocity_sd = ensemble.UNCERTAINTY["racket_velocity_m_s"][0]
    face_sd = ensemble.UNCERTAINTY["face_angle_rad"][0]
    first, priors = ensemble.draw_inputs(nominal, np.random.default_rng([7, 0]))
    again, priors_again = ensemble.draw_inputs(nominal, np.random.default_rng([7, 0]))
    second, _ = ensemble.draw_inputs(nominal, np.random.default_rng([7, 1]))
    other, _ = ensemble.draw_inputs(nominal, np.random.default_rng([8, 0]))
    assert again.racket_velocity_m_s == first.racket_velocity_m_s and priors_again == priors
    assert second.racket_velocity_m_s != first.racket_velocity_m_s != other.racket_velocity_m_s
    drawn = np.asarray(first.racket_velocity_m_s) - np.asarray(nominal.racket_velocity_m_s)
    assert np.all(np.abs(drawn) <= ensemble.CLIP_SD * velocity_sd + 1e-12)
    assert np.any(np.abs(drawn) > 1e-6)
    for angle in ("face_tilt_rad", "face_yaw_rad"):
        assert 0 < abs(getattr(first, angle) - getattr(nominal, angle)) <= ensemble.CLIP_SD * face_sd + 1e-12


def test_ranges_are_the_percentiles_of_the_members_given(trial36, stand_ins36):
    result = ensemble.run_ensemble(trial36, 2, seed=7, built=stand_ins36)
    for values in _ranges_are_percentiles_of(result, stand_ins36):
        assert values[0] != values[1]  # the members' motions differ, so do their loads
    with pytest.raises(InputError, match="2 members given"):
        ensemble.run_ensemble(trial36, 3, seed=7, built=stand_ins36)
