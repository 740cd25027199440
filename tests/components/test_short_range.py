"""The muscles' short-range stiffness on the fixed-elbow rig (``arm-fixed-elbow``): a step stretch of
an active joint raises its torque by the stated stiffness times the isometric torque, none at zero
activation; past the elastic range the torque is the generator's again; the work of the joint
torques, short-range part included, balances the arm's energy."""

import numpy as np
import pytest

from backhand.components.arm import JOINTS
from backhand.mechanics.problem import solve
from backhand.player.strength import load_strength
from backhand.player.strength import max_voluntary_torque as numeric_torque
from backhand.presets.run_defaults import defaults
from backhand.simulation.arm import fixed_elbow_problem

WRIST = next(j for j in JOINTS if j.angle == "wrist_flexion")
PLANNED = 0.1  # rad of wrist flexion


def _torque(activations: dict, stretch: float, stiffness: float | None = None) -> float:
    """The wrist's active torque (chain sense) at rest ``stretch`` rad into flexion from the plan."""
    changes = {} if stiffness is None else {"arm.wrist_flexion.short_range_stiffness_per_rad": stiffness}
    problem = fixed_elbow_problem(activations, q={"arm.wrist_flexion": PLANNED + stretch}, changes=changes,
                                  planned={"arm.wrist_flexion.planned_rad": PLANNED})
    m = problem.model
    out = m.output_values(np.zeros(1), problem.initial_state[None, :], problem.parameters, problem.packed_inputs)
    return float(out[0, m.outputs.index("arm_wrist_flexion_active_torque_nm")])


def _isometric(movement: str, chain_angle: float) -> float:
    return float(numeric_torque(load_strength()["wrist"][movement], WRIST.sign * chain_angle, 0.0))


ACTIVE = {"activation.wrist_flexion.extension": 0.6, "activation.wrist_flexion.flexion": 0.25}
LIMIT = defaults()["arm.wrist_flexion.short_range_limit_rad"]
KAPPA = defaults()["arm.wrist_flexion.short_range_stiffness_per_rad"]


@pytest.mark.parametrize("fraction", [0.3, 1.0])
def test_a_step_stretch_raises_the_torque_by_the_short_range_stiffness(fraction):
    stretch = fraction * LIMIT
    # flexing stretches the extensors: their extra torque extends (negative in the chain's sense)
    rise = _torque(ACTIVE, stretch) - _torque(ACTIVE, stretch, stiffness=0.0)
    expected = -0.6 * KAPPA * _isometric("extension", PLANNED) * stretch
    assert rise == pytest.approx(expected, rel=1e-9)
    assert abs(expected) > 0.01  # a torque worth checking
    # and extending stretches the flexors instead
    back = _torque(ACTIVE, -stretch) - _torque(ACTIVE, -stretch, stiffness=0.0)
    assert back == pytest.approx(0.25 * KAPPA * _isometric("flexion", PLANNED) * stretch, rel=1e-9)


def test_no_short_range_torque_without_activation():
    resting = {"activation.wrist_flexion.extension": 0.0, "activation.wrist_flexion.flexion": 0.0}
    assert _torque(resting, 0.5 * LIMIT) == 0.0


def test_past_the_elastic_range_the_torque_is_the_generators():
    for stretch in (2.0 * LIMIT + 1e-6, 5 * LIMIT, -3 * LIMIT):
        assert _torque(ACTIVE, stretch) == _torque(ACTIVE, stretch, stiffness=0.0)
    # while just past the limit it is on its way down, not yet gone
    assert abs(_torque(ACTIVE, 1.5 * LIMIT) - _torque(ACTIVE, 1.5 * LIMIT, stiffness=0.0)) > 0


def test_the_work_of_the_joint_torques_with_short_range_stiffness_balances_the_energy():
    activations = {"activation.wrist_flexion.extension": 0.5, "activation.wrist_flexion.flexion": 0.3,
                   "activation.forearm_supination.pronation": 0.4, "activation.wrist_ulnar_deviation.radial_deviation":
                   0.3}
    # slow enough that each joint spends milliseconds inside its elastic range
    out = solve(fixed_elbow_problem(activations, u={"arm.wrist_flexion": 0.8, "arm.forearm_supination": -0.5,
                                                    "arm.wrist_ulnar_deviation": 0.4},
                                    t_end=0.1, sample_dt=2e-5)).outputs()
    short = sum(np.abs(out[f"arm_{j.angle}_short_range_torque_nm"]) for j in JOINTS).to_numpy()
    assert short.max() > 0.05  # the short-range torques acted
    power = sum(out[f"arm_{j.angle}_power_w"] for j in JOINTS).to_numpy()
    work = np.concatenate([[0.0], np.cumsum(0.5 * (power[1:] + power[:-1]) * np.diff(out["time_s"]))])
    energy = (out["kinetic_energy_j"] + out["potential_energy_j"]).to_numpy()
    assert np.abs(work).max() > 0.01
    assert np.abs(energy - energy[0] - work).max() < 1e-4 * np.abs(work).max()
