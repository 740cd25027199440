"""``backhand bench``: wall times of the fast path, and its speed-up over the reference path,
measured in one run on this machine (ratios are what to compare across machines).

Warm times are medians over repeated runs after a first run that loads the compiled models.
The cold start is measured in a child process with an empty model cache.
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable


def _median_wall(fn: Callable[[], object], repeats: int) -> float:
    fn()  # load compiled code
    times = []
    for _ in range(repeats):
        started = time.perf_counter()
        fn()
        times.append(time.perf_counter() - started)
    return statistics.median(times)


def experiment_timings(repeats: int = 5) -> dict[str, float]:
    from backhand.experiments import rigs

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

    from backhand.equipment.ball import load_ball
    from backhand.experiments.assemblies import FACTORIES, model
    from backhand.experiments.rigs import _ball_parameters, _node_position, _racket_setup
    from backhand.mechanics.reference import ReferenceModel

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


def trial_timings(args) -> dict:
    """The full backhand, trial 36: warm wall time, the reference path, and their ratio."""
    try:
        from backhand.studies.benchmark import trial_benchmark
    except ModuleNotFoundError:
        return {}
    return trial_benchmark(repeats=args.repeats, cold=not args.skip_cold)


def register(subparsers) -> None:
    parser = subparsers.add_parser("bench", help="wall times of the fast path against the reference path")
    parser.add_argument("--json", action="store_true", help="print one JSON object on standard output")
    parser.add_argument("--repeats", type=int, default=5, help="warm runs per timing (median reported)")
    parser.add_argument("--skip-cold", action="store_true", help="skip the cold-start measurement")
    parser.set_defaults(handler=_bench)


def _bench(args) -> int:
    from backhand import __version__
    from backhand.cli import emit

    if args.repeats < 1:
        from backhand.errors import InputError

        raise InputError("--repeats", "must be at least 1")
    result: dict = {"backhand_version": __version__, "cpu_count": os.cpu_count()}
    result.update(trial_timings(args))
    result.update(experiment_timings(args.repeats))
    result.update(stringbed_speedup(args.repeats))
    if not args.skip_cold:
        result["experiment_cold_start_s"] = cold_start(
            "from backhand.experiments import rigs; rigs.stringbed_impact('lm8-57', (0, 0), 25.0)")
    emit(result, args.json)
    return 0
