"""Timing of a full trial for ``backhand bench``: the fast path against the reference path.

The reference path integrates the same racket and wobbling-mass equations with
``sympy.lambdify`` and scipy's ``solve_ivp`` (RK45) at the same tolerances; kinematics and joint
loads are shared, so the ratio measures the integration of the free bodies.
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable

from backhand.mechanics.model import derive_equations
from backhand.mechanics.reference import ReferenceModel
from backhand.models.backhand import FACTORIES
from backhand.motion.chain import chain_state_from_motion
from backhand.simulation import trial as sim

TRIAL = 36


def _median_wall(fn: Callable[[], object], repeats: int) -> float:
    fn()  # load compiled code
    times = []
    for _ in range(repeats):
        started = time.perf_counter()
        fn()
        times.append(time.perf_counter() - started)
    return statistics.median(times)


def experiment_timings(repeats: int = 5) -> dict[str, float]:
    from backhand.simulation import experiments as rigs

    cases = {
        "plate": lambda: rigs.plate(25.0),
        "frame_modes_linear": lambda: rigs.frame_linear_modes("lm8-57"),
        "frame_modes_hammer": lambda: rigs.hammer_test("lm8-57", "out_of_plane"),
        "stringbed": lambda: rigs.stringbed_impact("lm-prestige-57", (0, 0), 25.0),
        "static": lambda: rigs.static_load("lm8-57", (0, 0), 10.74),
        "oblique": lambda: rigs.stringbed_impact("lm8-57", (0, 0), 28.9, 20.0),
    }
    return {f"experiment_{name}_wall_s": _median_wall(fn, repeats) for name, fn in cases.items()}


def stringbed_speedup(repeats: int = 5) -> dict[str, float]:
    """The same clamped-racket impact through the compiled path and the reference path."""
    import numpy as np

    from backhand.mechanics.reference import ReferenceModel
    from backhand.models.rigs import FACTORIES, model
    from backhand.parameters.ball import load_ball
    from backhand.simulation.experiments import _ball_parameters, _node_position, _racket_setup

    racket, params = _racket_setup("lm-prestige-57", None, (0, 0))
    ball = load_ball()
    ball_params, plan = _ball_parameters(ball, 25.0, None)
    params.update(ball_params)
    plan.constants["gravity.z"] = -9.81
    m = model("racket-clamped")
    p = m.parameter_vector(params)
    x, z = _node_position(racket, (0, 0))
    y0 = m.state(q={"ball.x": x, "ball.z": z}, u={"ball.y": -25.0})
    kwargs = dict(rtol=1e-7, atol=1e-8, events=("ball_leaves_0_0",))
    fast = _median_wall(lambda: m.run(p, y0, 0.02, plan, **kwargs), repeats)
    reference = ReferenceModel(FACTORIES["racket-clamped"]().derive())
    started = time.perf_counter()
    slow_run = reference.run(p, y0, 0.02, plan, **kwargs)
    slow = time.perf_counter() - started
    fast_run = m.run(p, y0, 0.02, plan, **kwargs)
    agree = bool(np.isclose(fast_run.t, slow_run.t_events[0][0], rtol=1e-4))
    return {"stringbed_fast_wall_s": fast, "stringbed_reference_wall_s": slow,
            "stringbed_speedup": slow / fast, "stringbed_paths_agree": agree}


def cold_start(module_code: str) -> float:
    """Seconds for a fresh process, with an empty model cache, to run ``module_code``."""
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, BACKHAND_CACHE_DIR=cache)
        started = time.perf_counter()
        subprocess.run([sys.executable, "-c", module_code], check=True, env=env, capture_output=True)
        return time.perf_counter() - started


def _reference_racket_and_tissue(setup: sim.Setup) -> float:
    """Seconds for the reference path to integrate the racket group (both phases) and both
    wobbling masses over the trial."""
    chain = chain_state_from_motion(setup.trial.motion, sim._grid(setup.end_s), setup.chain)
    problem = sim.racket_problem(setup, chain)
    racket = ReferenceModel(derive_equations("backhand-racket", FACTORIES["backhand-racket"]))
    tissue = ReferenceModel(derive_equations("backhand-wobbling-mass", FACTORIES["backhand-wobbling-mass"]))
    m = problem.model
    p = m.parameter_vector(problem.values)
    started = time.perf_counter()
    contact = racket.run(p, problem.y0, setup.end_s, problem.plan, rtol=setup.rtol, atol=setup.atol,
                         events=(problem.event,))
    if contact.t_events and len(contact.t_events[0]):
        p_free = p.copy()
        p_free[m.parameters.index("ball.in_contact")] = 0.0
        t_event = contact.t_events[0][0]
        racket.run(p_free, contact.y_events[0][0], setup.end_s - t_event,
                   _shifted(problem.plan, t_event), rtol=setup.rtol, atol=setup.atol)
    for segment in ("upper_arm", "forearm"):
        body = chain.bodies[segment]
        plan = sim.InputPlan(columns=sim.base_inputs(body, body.origin), grid_t0=0.0, grid_dt=sim.INPUT_DT)
        length = {"upper_arm": setup.chain.upper_arm_length_m, "forearm": setup.chain.forearm_length_m}[segment]
        tm = sim.model("backhand-wobbling-mass")
        values = {f"wobbling.{k}": v for k, v in setup.wobbling[segment].items()} | {"wobbling.length_m": length}
        y0 = tm.state({"wobbling.end_x": 1e-5, "wobbling.end_y": 1e-5, "wobbling.end_z": 1e-5})
        tissue.run(tm.parameter_vector(values), y0, setup.end_s, plan, rtol=setup.rtol, atol=setup.atol * 1e-3)
    return time.perf_counter() - started


def _shifted(plan: sim.InputPlan, t0: float) -> sim.InputPlan:
    """The same inputs with time measured from ``t0`` (the reference integrator starts at 0)."""
    ramps = {name: sim.Ramp(r.start - t0, r.end - t0, r.kind) for name, r in plan.ramps.items()}
    return sim.InputPlan(ramps=ramps, constants=dict(plan.constants), columns=plan.columns,
                         grid_t0=plan.grid_t0 - t0, grid_dt=plan.grid_dt)


def trial_benchmark(repeats: int = 5, cold: bool = True) -> dict:
    setup = sim.prepare(TRIAL)
    sim.simulate(setup)  # load compiled code
    walls, integration = [], []
    for _ in range(repeats):
        started = time.perf_counter()
        result = sim.simulate(setup)
        walls.append(time.perf_counter() - started)
        integration.append(result.timings["racket_s"] + result.timings["wobbling_s"])
    wall, fast_integration = statistics.median(walls), statistics.median(integration)
    reference_integration = _reference_racket_and_tissue(setup)
    # Kinematics and joint loads are the same code on both paths: add them to the reference.
    reference = reference_integration + (wall - fast_integration)
    out = {
        "trial": TRIAL,
        "trial_wall_s": wall,
        "reference_wall_s": reference,
        "speedup": reference / wall,
        "trial_integration_wall_s": fast_integration,
        "reference_integration_wall_s": reference_integration,
        "integration_speedup": reference_integration / fast_integration,
        "trial_simulated_ms": setup.end_s * 1e3,
    }
    if cold:
        out["cold_start_s"] = cold_start("from backhand.simulation.trial import simulate_trial; simulate_trial(36)")
    else:
        out["cold_start_s"] = float("nan")
    return out

