"""Both backends on every model: the compiled integrator and the reference path (lambdify +
scipy's solve_ivp, sharing nothing after derivation) agree on each rig and on the backhand's groups."""

import functools
from dataclasses import replace

import numpy as np
import pytest

from backhand.mechanics.model import InputPlan, Ramp
from backhand.mechanics.problem import Problem, solve
from backhand.models import rigs
from backhand.models.backhand import REFERENCE
from backhand.presets.ball import load_ball
from backhand.presets.racket import load_racket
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


def _stringbed(hold: str) -> Problem:
    return experiments.prepare_stringbed_impact("lm8-57", (0, 1), 28.0, 10.0, hold=hold).problem


@functools.cache
def _trial_36_setup():
    setup = sim.prepare(36, end_ms=1.0)
    return setup, sim.chain_state_from_motion(setup.trial.motion, sim.time_grid(setup.end_s), setup.chain)


def _backhand_racket() -> Problem:
    setup, chain = _trial_36_setup()
    return sim.racket_problem(setup, chain).problem


def _backhand_wobbling_mass() -> Problem:
    setup, chain = _trial_36_setup()
    return sim.wobbling_problem(setup, chain, "forearm")


# Each problem by its model, built when its test runs (collection builds nothing).
PROBLEMS = {
    "plate": lambda: experiments.plate_problem(load_ball(), 25.0),
    "racket-clamped": lambda: _stringbed("clamped"),
    "racket-handle": lambda: _stringbed("handle"),
    "frame-suspended": lambda: experiments.hammer_problem(load_racket("lm8-57"), "out_of_plane", duration_s=0.002),
    "racket-free-ball": lambda: _free_racket(True),
    "racket-free": lambda: _free_racket(False),
    "arm-fixed-elbow": lambda: arm.fixed_elbow_problem(
        {"activation.wrist_flexion.extension": 0.4, "activation.forearm_supination.pronation": 0.2},
        u={"arm.wrist_flexion": 10.0, "arm.forearm_supination": -6.0, "arm.wrist_ulnar_deviation": 3.0}),
    "backhand-racket": _backhand_racket,
    "backhand-wobbling-mass": _backhand_wobbling_mass,
}


def test_every_model_is_covered():
    # The reference formulation's rigs are compared with these in tests/components/test_formulations.py.
    lean = {key for key in rigs.FACTORIES if not key.endswith(REFERENCE)}
    assert set(PROBLEMS) == lean | {"backhand-racket", "backhand-wobbling-mass"}


@pytest.mark.parametrize("key", sorted(PROBLEMS))
def test_compiled_and_reference_backends_agree(key):
    built = PROBLEMS[key]()
    problem = _short(built, min(built.t_end, 0.001))
    fast, slow = solve(problem), solve(problem, "reference")
    assert fast.t_final == pytest.approx(slow.t_final, rel=1e-7)
    scale = np.abs(fast.final_state).max()
    np.testing.assert_allclose(fast.final_state, slow.final_state, rtol=1e-6, atol=1e-9 * max(scale, 1.0))
    assert np.abs(fast.final_state - problem.initial_state).max() > 0  # something moved
