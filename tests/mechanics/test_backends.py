"""Both backends on every model: the compiled integrator and the reference path (lambdify +
scipy's solve_ivp, sharing nothing after derivation) agree on each rig and on the backhand's groups."""

from dataclasses import replace

import numpy as np
import pytest

from backhand.mechanics.model import InputPlan, Ramp
from backhand.mechanics.problem import Problem, solve
from backhand.models import rigs
from backhand.models.backhand import REFERENCE
from backhand.parameters.ball import load_ball
from backhand.parameters.racket import load_racket
from backhand.simulation import arm, experiments
from backhand.simulation import trial as sim


def _short(problem: Problem, t_end: float) -> Problem:
    phases = tuple(replace(phase, must_end_by_event=False) for phase in problem.phases)
    return replace(problem, t_end=t_end, phases=phases,
                   settings=replace(problem.settings, rtol=1e-10, atol=1e-12, h_max=2e-5))


def _free_racket(with_ball: bool) -> Problem:
    racket = load_racket("lm8-75")
    values = experiments.racket_values(racket, (1, -1))
    key = "racket-free-ball" if with_ball else "racket-free"
    m = rigs.model(key)
    if with_ball:
        ball_values, plan = experiments._ball_values(load_ball(), 25.0)
        values |= ball_values
    else:
        plan = InputPlan()
    plan.constants.update({f"gravity.{a}": 0.0 for a in "xyz"})
    plan.ramps = {k: v for k, v in {"ramp.ball_force": Ramp(0.0, 1e-4)}.items() if k in m.inputs}
    lateral, along = experiments._node_position(racket, (1, -1))
    pin = racket["frame.pin_from_butt_m"] - racket["frame.handle_point_from_butt_m"]
    q = {"ball.x": lateral, "ball.z": pin + along} if with_ball else {"racket.bend_out_of_plane": 0.01}
    u = {"ball.y": -20.0, "racket.handle_angle_1": 2.0} if with_ball else {"racket.handle_angle_1": 2.0}
    return Problem(m, m.vector_from(values), m.state(q=q, u=u), plan, 0.002)


def _problems():
    yield "plate", experiments.plate_problem(load_ball(), 25.0)
    for hold in ("clamped", "handle"):
        yield f"racket-{hold}", experiments.prepare_stringbed_impact("lm8-57", (0, 1), 28.0, 10.0,
                                                                     hold=hold).problem
    yield "frame-suspended", experiments.hammer_problem(load_racket("lm8-57"), "out_of_plane", duration_s=0.002)
    yield "racket-free-ball", _free_racket(True)
    yield "racket-free", _free_racket(False)
    yield "arm-fixed-elbow", arm.fixed_elbow_problem(
        {"activation.wrist_flexion.extension": 0.4, "activation.forearm_supination.pronation": 0.2},
        u={"arm.wrist_flexion": 10.0, "arm.forearm_supination": -6.0, "arm.wrist_ulnar_deviation": 3.0})
    setup = sim.prepare(36, end_ms=1.0)
    chain = sim.chain_state_from_motion(setup.trial.motion, sim.time_grid(setup.end_s), setup.chain)
    yield "backhand-racket", sim.racket_problem(setup, chain).problem
    yield "backhand-wobbling-mass", sim.wobbling_problem(setup, chain, "forearm")


PROBLEMS = dict(_problems())


def test_every_model_is_covered():
    # The reference formulation's rigs are compared with these in tests/components/test_formulations.py.
    lean = {key for key in rigs.FACTORIES if not key.endswith(REFERENCE)}
    assert set(PROBLEMS) == lean | {"backhand-racket", "backhand-wobbling-mass"}


@pytest.mark.parametrize("key", sorted(PROBLEMS))
def test_compiled_and_reference_backends_agree(key):
    problem = _short(PROBLEMS[key], min(PROBLEMS[key].t_end, 0.001))
    fast, slow = solve(problem), solve(problem, "reference")
    assert fast.t_final == pytest.approx(slow.t_final, rel=1e-7)
    scale = np.abs(fast.final_state).max()
    np.testing.assert_allclose(fast.final_state, slow.final_state, rtol=1e-6, atol=1e-9 * max(scale, 1.0))
    assert np.abs(fast.final_state - problem.initial_state).max() > 0  # something moved
