"""``backhand bench``'s trials and impacts: wall times of the fast path, and its speed-ups, measured
side by side in one run.

Warm times are medians over repeated runs after a first run that loads the compiled models; the
cold start runs the README's main command (given by ``cli/bench.py``, which names the command line:
nothing here ties the bench to the floor above it) in a child process with an empty model cache. The
reference path integrates the same equations with ``sympy.lambdify`` and scipy's ``solve_ivp``
(RK45) at the same tolerances, through the same :func:`~backhand.mechanics.problem.solve`.
"""

from __future__ import annotations

import os
import statistics
import subprocess
import tempfile
import time
from collections.abc import Callable

import numpy as np

from backhand.mechanics import kernels
from backhand.mechanics.problem import solve
from backhand.simulation import experiments
from backhand.simulation import trial as sim
from backhand.simulation.arm import prepare_distal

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
    cases = {
        "plate": lambda: experiments.plate(25.0),
        "frame_modes_linear": lambda: experiments.frame_linear_modes("lm8-57"),
        "frame_modes_hammer": lambda: experiments.hammer_test("lm8-57", "out_of_plane"),
        "stringbed": lambda: experiments.stringbed_impact("lm-prestige-57", (0, 0), 25.0),
        "static": lambda: experiments.static_load("lm8-57", (0, 0), 10.74),
        "oblique": lambda: experiments.stringbed_impact("lm8-57", (0, 0), 28.9, 20.0),
    }
    return {f"experiment_{name}_wall_s": _median_wall(fn, repeats) for name, fn in cases.items()}


def component_timings(repeats: int = 5, batch_size: int = 64) -> dict:
    """The clamped LM 8 (57 lbs), centre, 30 m/s: one impact through the public API, the same
    impact solved again from its prepared problem, the reference path, and a batch of impacts
    with different stringbed values against as many single calls (medians of ``repeats`` of each,
    in turn)."""
    single = _median_wall(lambda: experiments.stringbed_impact("lm8-57", (0, 0), 30.0), repeats)
    impact = experiments.prepare_stringbed_impact("lm8-57", (0, 0), 30.0)
    resolve = _median_wall(lambda: solve(impact.problem), repeats)
    started = time.perf_counter()
    reference = solve(impact.problem, "reference")
    reference_wall = time.perf_counter() - started
    compiled = solve(impact.problem)
    tensions = np.linspace(600.0, 900.0, batch_size)
    overrides = [{"stringbed.initial_tension_n": float(t)} for t in tensions]
    experiments.stringbed_impact_batch(impact, overrides[:2])  # threads warm
    batch_walls, single_walls = [], []
    for _ in range(repeats):  # in turn: a batch lasts a tenth of a second, as long as the host's slow spells
        started = time.perf_counter()
        batch = experiments.stringbed_impact_batch(impact, overrides)
        batch_walls.append(time.perf_counter() - started)
        started = time.perf_counter()
        singles = [impact.with_racket(o) for o in overrides]
        singles = [s.summarise(solve(s.problem)) for s in singles]
        single_walls.append(time.perf_counter() - started)
    batch_wall, singles_wall = statistics.median(batch_walls), statistics.median(single_walls)
    agree = all(abs(a["cor"] - b["cor"]) < 1e-12 for a, b in zip(batch, singles, strict=True))
    return {"component_impact_wall_s": single, "component_resolve_wall_s": resolve,
            "component_reference_wall_s": reference_wall, "component_speedup": reference_wall / resolve,
            "component_paths_agree": bool(abs(compiled.t_final - reference.t_final) < 1e-6),
            "batch_size": batch_size, "batch_wall_s": batch_wall, "single_calls_wall_s": singles_wall,
            "batch_speedup": singles_wall / batch_wall, "batch_matches_single_calls": agree}


def rhs_timing(setup: sim.Setup, calls: int = 20000) -> dict:
    """One right-hand side of the racket model (its compiled functions and the linear solve, called
    in a compiled loop at the impact state, so no Python dispatch is timed)."""
    problem = sim.racket_problem(setup, sim.chain_state_from_motion(setup.trial.motion, sim.time_grid(setup.end_s),
                                                                    setup.chain)).problem
    model = problem.model
    integrator = model.integrator
    x = np.zeros(problem.packed_inputs[0].shape[0])
    integrator.evaluate_inputs(0.0, *problem.packed_inputs, x)
    y, p = np.ascontiguousarray(problem.initial_state, float), np.ascontiguousarray(problem.parameters, float)
    integrator.repeat_rhs(model.functions, 10, 0.0, y, p, x)  # compile
    started = time.perf_counter()
    integrator.repeat_rhs(model.functions, calls, 0.0, y, p, x)
    per_call = (time.perf_counter() - started) / calls
    return {"rhs_us": per_call * 1e6, "rhs_model": model.key, "rhs_state_size": int(y.size),
            "compiler": kernels.compiler(), "formulation": setup.options["options.formulation"]}


def integration_counts(setup: sim.Setup) -> dict[str, dict[str, int]]:
    """Right-hand sides and accepted steps of each integration a run of ``setup`` makes: the racket
    group (or, torque-driven, the distal arm with it) with and without the ball, and the wobbling
    masses integrated on their own."""
    chain = sim.chain_state_from_motion(setup.trial.motion, sim.time_grid(setup.end_s), setup.chain)
    if setup.parameters["options.arm"] == "torque-driven":
        def group(s):
            return prepare_distal(s, chain).problem
        tissue = ("upper_arm",)  # the forearm's is integrated with the distal arm
    else:
        def group(s):
            return sim.racket_problem(s, chain).problem
        tissue = ("upper_arm", "forearm")
    runs = {"with_ball": group(setup), "without_ball": group(sim.without_ball(setup))}
    runs |= {f"{segment}_tissue": sim.wobbling_problem(setup, chain, segment) for segment in tissue}
    counts = {}
    for name, problem in runs.items():
        solution = solve(problem)
        counts[name] = {"rhs_evaluations": solution.n_rhs, "steps": solution.n_steps}
    return counts


def cold_start(command: list[str]) -> float:
    """Seconds for a fresh process, with an empty model cache, to run ``command``."""
    with tempfile.TemporaryDirectory() as cache, tempfile.TemporaryDirectory() as out:
        env = dict(os.environ, BACKHAND_CACHE_DIR=cache)
        started = time.perf_counter()
        subprocess.run(command + ["--out", out], check=True, env=env, capture_output=True)
        return time.perf_counter() - started


def _reference_integration(setup: sim.Setup) -> float:
    """Seconds for the reference path to integrate the racket group (both phases) and both
    wobbling masses over the trial."""
    chain = sim.chain_state_from_motion(setup.trial.motion, sim.time_grid(setup.end_s), setup.chain)
    racket = sim.racket_problem(setup, chain).problem
    tissue = [sim.wobbling_problem(setup, chain, s) for s in ("upper_arm", "forearm")]
    solve(racket, "reference")  # derive (or load) the reference equations outside the timing
    started = time.perf_counter()
    for problem in (racket, *tissue):
        solve(problem, "reference")
    return time.perf_counter() - started


def trial_benchmark(repeats: int = 5, cold_command: list[str] | None = None) -> dict:
    """Trial :data:`TRIAL`'s timings; ``cold_start_s`` runs ``cold_command`` (the command line's
    ``simulate --trial 36``) in a fresh process, or is None without one."""
    setup = sim.prepare(TRIAL)
    sim.simulate(setup)  # load compiled code
    bare = sim.prepare(TRIAL, overrides={"options.muscles": False})
    walls, integration, bare_walls, muscle_walls = [], [], [], []
    for _ in range(repeats):  # with and without the muscles in turn: their cost as a ratio
        started = time.perf_counter()
        result = sim.simulate(setup)
        walls.append(time.perf_counter() - started)
        integration.append(result.timings["racket_s"])  # the wobbling masses run meanwhile
        muscle_walls.append(result.timings["muscles_s"])
        started = time.perf_counter()
        sim.simulate(bare)
        bare_walls.append(time.perf_counter() - started)
    wall, fast_integration = statistics.median(walls), statistics.median(integration)
    torque_driven = sim.prepare(TRIAL, overrides={"options.arm": "torque-driven"})
    sim.simulate(torque_driven)  # load compiled code
    torque_walls = []
    for _ in range(repeats):  # in turn with nothing else: a ratio with trial_wall_s on one machine
        started = time.perf_counter()
        sim.simulate(torque_driven)
        torque_walls.append(time.perf_counter() - started)
    reference_integration = _reference_integration(setup)
    # Kinematics and joint loads are the same code on both paths: add them to the reference.
    reference = reference_integration + (wall - fast_integration)
    tight = sim.simulate(sim.prepare(TRIAL, rtol=setup.rtol / 10, atol=setup.atol / 10)).summary
    peaks = ("mfet_nm", "mpst_nm", "mijf_n", "mwmf_n", "peak_grip_hypothenar_n", "peak_grip_thenar_n")
    accuracy = max(abs(result.summary[k] - tight[k]) / abs(tight[k]) for k in peaks) * 100
    out = {
        "trial": TRIAL,
        "trial_wall_s": wall,
        "trial_wall_s_min": min(walls),  # on a shared machine the least disturbed run
        "trial_wall_s_muscles": wall,  # the default run has the muscles (options.muscles)
        "trial_wall_s_no_muscles": statistics.median(bare_walls),
        "muscle_cost_ratio": wall / statistics.median(bare_walls),
        "muscles_wall_s": statistics.median(muscle_walls),
        "trial_wall_s_torque_driven": statistics.median(torque_walls),
        "trial_wall_s_torque_driven_min": min(torque_walls),
        "torque_driven_cost_ratio": statistics.median(torque_walls) / wall,
        "reference_wall_s": reference,
        "speedup": reference / wall,
        "trial_integration_wall_s": fast_integration,
        "reference_integration_wall_s": reference_integration,
        "integration_speedup": reference_integration / fast_integration,
        "trial_simulated_ms": setup.end_s * 1e3,
        "real_time_factor": (setup.end_s) / wall,
        "peak_change_10x_tighter_percent": accuracy,
    }
    out.update(rhs_timing(setup))
    out["integrations"] = integration_counts(setup)
    out["integrations_torque_driven"] = integration_counts(torque_driven)
    # how many right-hand sides (and steps) the trial's run with the ball takes
    out["rhs_evaluations"] = out["integrations"]["with_ball"]["rhs_evaluations"]
    out["steps"] = out["integrations"]["with_ball"]["steps"]
    out["cold_start_s"] = cold_start(cold_command) if cold_command else None
    return out


def reconstruction_benchmark() -> dict:
    """The constrained reconstruction of trial 36 (docs/trials.md, step 6) with its batched
    Jacobian against scipy's own forward differences, one run each, side by side: wall times,
    the speed-up and how far apart the two solutions' impact angles and rates end."""
    from backhand.trials.reconstruct import reconstruct
    from backhand.trials.trial_file import load_trial, trial_targets

    targets = trial_targets(load_trial(TRIAL, with_motion=False))
    runs = {}
    for kind in ("batched", "scipy"):
        started = time.perf_counter()
        rec = reconstruct(targets, jacobian=kind)
        runs[kind] = (time.perf_counter() - started, rec)
    (fast, a), (slow, b) = runs["batched"], runs["scipy"]
    return {"reconstruction_batched_wall_s": fast, "reconstruction_scipy_wall_s": slow,
            "reconstruction_jacobian_speedup": slow / fast,
            "reconstruction_evaluations": {"batched": a.info["constraint_evaluations"],
                                           "scipy": b.info["constraint_evaluations"]},
            "reconstruction_angles_agree_rad": float(np.abs(a.impact_values - b.impact_values).max()),
            "reconstruction_rates_agree_rad_s": float(np.abs(a.impact_rates - b.impact_rates).max())}
