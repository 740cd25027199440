"""The statements of trials.constraints: each penalty is zero while its statement holds and grows
by one per tolerance beyond it; the constrained reconstruction meets the impact conditions and
the statements, checked on the written motion with the independent Newton-Euler joint loads."""

import math
from dataclasses import replace

import numpy as np
import pytest

from backhand.loads.chain_loads import joint_loads
from backhand.loads.held_racket import held_racket_loads, rigid_racket
from backhand.loads.strength_check import AXES, demand_ratios
from backhand.motion.chain import ChainParameters, chain_state_from_motion
from backhand.motion.columns import INDEX, N_SIGNALS
from backhand.motion.rotations import matrix
from backhand.motion.spline import JointAngleHistory
from backhand.player.strength import load_strength
from backhand.trials.constraints import Constraints, evaluate, in_line_angle
from backhand.trials.reconstruct import (
    GRIP_ORIENTATION_RAD,
    RACKET_GEOMETRY,
    impact_point_offset,
    in_hand_velocity,
    reconstruct,
)
from backhand.trials.trial_file import load_trial, trial_targets

DEG = math.pi / 180
C = Constraints()
GRID = C.grid()


def _quiet():
    """A motion that keeps every statement: still, in line, no torque."""
    values, rates = np.zeros((GRID.size, N_SIGNALS)), np.zeros((GRID.size, N_SIGNALS))
    ratios = {a.torque: np.zeros(GRID.size) for a in AXES}
    return values, rates, np.zeros(GRID.size), ratios


def _at(t):
    return int(np.argmin(np.abs(GRID - t)))


def test_a_motion_that_keeps_every_statement_has_no_penalty():
    values, rates, in_line, ratios = _quiet()
    result = evaluate(C, GRID, values, rates, in_line, ratios, GRID)
    assert all(v == 0.0 for v in result.worst().values())


@pytest.mark.parametrize("statement, change, expected", [
    ("racket_forearm_in_line", lambda v, r, a, q: a.__setitem__(_at(0.007), 30 * DEG), 5.0),
    ("within_capability", lambda v, r, a, q: q["elbow_torque_flexion_nm"].__setitem__(_at(0.02), 1.2), 4.0),
    ("low_before_impact", lambda v, r, a, q: q["wrist_torque_flexion_nm"].__setitem__(_at(-0.004), 0.7), 2.0),
    ("wrist_extending", lambda v, r, a, q: r.__setitem__((_at(-0.01), INDEX["wrist_flexion"]), 1.0), 2.0),
    ("wrist_flexes_after", lambda v, r, a, q: v.__setitem__((_at(0.02), INDEX["wrist_flexion"]), -2 * DEG), 2.0),
    ("range_of_motion", lambda v, r, a, q: v.__setitem__((_at(0.06), INDEX["wrist_ulnar_deviation"]), 40 * DEG), 5.0),
])
def test_breaking_one_statement_costs_its_excess_in_tolerances(statement, change, expected):
    values, rates, in_line, ratios = _quiet()
    change(values, rates, in_line, ratios)
    worst = evaluate(C, GRID, values, rates, in_line, ratios, GRID).worst()
    assert worst[statement] == pytest.approx(expected)
    assert all(v == 0.0 for k, v in worst.items() if k != statement)


@pytest.fixture(scope="module")
def trial36():
    trial = load_trial(36, with_motion=False)
    targets = trial_targets(trial)
    rec = reconstruct(targets)
    motion = JointAngleHistory(rec.time_s, rec.values, noise_sd=0.0, source="test")
    return targets, rec, motion


def test_constrained_reconstruction_meets_the_impact_conditions(trial36):
    targets, rec, motion = trial36
    params = ChainParameters.listing()
    state = chain_state_from_motion(motion, np.array([0.0]), params)
    point = state.bodies["hand"].point(impact_point_offset(targets, params))
    assert np.allclose(point.position[0], targets.ball_position_m, atol=1e-5)
    # the arm supplies the racket velocity less what the racket's own speed in the hand adds
    carried = np.asarray(targets.racket_velocity_m_s) - state.bodies["hand"].rotation[0] @ in_hand_velocity(targets)
    # trial 36 starts the racket at rest in the hand: the arm carries all of it; the listing's
    # in-hand speeds would be some 3.7 m/s of it
    assert np.linalg.norm(in_hand_velocity(targets)) == 0.0
    listing = replace(targets, in_hand_handle_velocity_m_s=(-0.2, 3.5, 1.0), in_hand_angle_rates_rad_s=(1.42, -3.14,
                                                                                                        0.55))
    assert np.linalg.norm(in_hand_velocity(listing)) > 1.0
    assert np.allclose(point.velocity[0], carried, atol=5e-3)  # through the spline


def test_constrained_reconstruction_keeps_the_statements_on_the_written_motion(trial36):
    targets, rec, motion = trial36
    slack = 5.0  # tolerances, as the ensemble accepts
    params = ChainParameters.listing()
    grip = matrix(*GRIP_ORIENTATION_RAD)
    # 6.3.4: racket and forearm almost in line 7 ms after impact; the prior-only motion is not.
    state = chain_state_from_motion(motion, np.array([C.in_line_time_s]), params)
    angle = in_line_angle(state, grip)[0]
    assert angle <= C.in_line_max_rad + slack * C.in_line_tolerance_rad
    prior_only = reconstruct(targets, method="priors")
    old = chain_state_from_motion(JointAngleHistory(prior_only.time_s, prior_only.values, noise_sd=0.0, source="t"),
                                  np.array([C.in_line_time_s]), params)
    assert in_line_angle(old, grip)[0] > angle + 20 * DEG
    # 2.2.7: the wrist extends up to impact and has flexed 20 ms after it.
    before = np.arange(-0.030, 0.0, 0.002)
    _, rates, _ = motion.evaluate(before)
    assert rates[:, INDEX["wrist_flexion"]].max() <= slack * C.wrist_extending_tolerance_rad_s
    values, _, _ = motion.evaluate(np.array([0.0, C.wrist_flexes_after_s]))
    flexed = values[1, INDEX["wrist_flexion"]] - values[0, INDEX["wrist_flexion"]]
    assert flexed >= -slack * C.wrist_flexes_tolerance_rad
    # 6.2.5: the swing's own torques within the subject's strength, by the Newton-Euler formulation.
    window = np.round(np.arange(-0.010, 0.0501, 0.002), 6)
    state = chain_state_from_motion(motion, window, params)
    racket = rigid_racket(targets.racket, RACKET_GEOMETRY[targets.racket].handle_to_centre_m)
    loads = joint_loads(state, params, held_racket_loads(state, racket, GRIP_ORIENTATION_RAD, params),
                        method="newton-euler")
    values, rates, _ = motion.evaluate(window)
    ratios = demand_ratios({n: values[:, i] for n, i in INDEX.items()}, {n: rates[:, i] for n, i in INDEX.items()},
                           loads, load_strength())
    worst = np.max(np.array(list(ratios.values())), axis=0)
    assert worst.max() <= C.capability_ratio_max + slack * C.capability_tolerance
    assert worst[window <= 0].max() <= C.low_ratio_max + slack * C.low_tolerance
    # and the solver's own account agrees with this independent one
    assert rec.info["constraint_measures"]["swing_strength_ratio_max"] == pytest.approx(worst.max(), abs=0.05)
    assert rec.info["constraint_measures"]["racket_forearm_angle_deg"] == pytest.approx(angle / DEG, abs=0.2)


def test_an_unknown_method_or_jacobian_is_refused_by_name():
    from backhand.errors import InputError

    targets = trial_targets(load_trial(36, with_motion=False))
    with pytest.raises(InputError, match="jacobian"):
        reconstruct(targets, jacobian="central")
    with pytest.raises(InputError, match="method"):
        reconstruct(targets, method="fit-the-tables")
