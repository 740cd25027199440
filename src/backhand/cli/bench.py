"""``backhand bench``: wall times of the fast path, and its speed-up over the reference path,
measured in one run on this machine (ratios are what to compare across machines).

Warm times are medians over repeated runs after a first run that loads the compiled models.
The cold start is measured in a child process with an empty model cache.
"""

from __future__ import annotations

import os

from backhand import __version__
from backhand.cli.output import emit
from backhand.errors import InputError


def register(subparsers) -> None:
    parser = subparsers.add_parser("bench", help="wall times of the fast path against the reference path")
    parser.add_argument("--json", action="store_true", help="print one JSON object on standard output")
    parser.add_argument("--repeats", type=int, default=5, help="warm runs per timing (median reported)")
    parser.add_argument("--skip-cold", action="store_true", help="skip the cold-start measurement")
    parser.add_argument("--identification", action="store_true",
                        help="also compare simulated annealing with the modern optimisers on the stringbed twin "
                             "experiment (several minutes)")
    parser.add_argument("--reconstruction", action="store_true",
                        help="also time the constrained reconstruction of trial 36 with its batched Jacobian "
                             "against scipy's forward differences (a minute or two)")
    parser.add_argument("--sweep-runs", type=int, default=1000,
                        help="runs of the sweep benchmark (sweep_runs_per_s, dask_efficiency; default 1000)")
    parser.set_defaults(handler=_bench)


def _part_timings(repeats: int) -> dict:
    """Parts that sweeps and studies call thousands of times (their speed was once a test's): a
    spec-sheet racket built, and the joint loads of a 100-sample window by Kane's method."""
    import time

    import numpy as np

    from backhand.motion.chain import chain_state
    from backhand.motion.loads import joint_loads
    from backhand.rackets.build import build
    from backhand.rackets.specs import read_specs

    sheet = read_specs(dict(mass_g=318, strung=True, balance_cm=32.5, swingweight=325, ra=63, length_in=27,
                            head_in2=98, pattern="16x19", tension_lbs=55))
    build(sheet)
    started = time.perf_counter()
    for _ in range(10 * repeats):
        build(sheet)
    racket_ms = (time.perf_counter() - started) / (10 * repeats) * 1e3
    t = np.linspace(0.0, 0.05, 100)
    values = np.outer(np.sin(40 * t), np.linspace(0.1, 1.0, 14))
    rates = np.outer(40 * np.cos(40 * t), np.linspace(0.1, 1.0, 14))
    state = chain_state(t, values, rates, -1600 * values)  # a smooth motion: sin(40 t) per joint
    joint_loads(state)
    started = time.perf_counter()
    for _ in range(2 * repeats):
        joint_loads(state)
    loads_ms = (time.perf_counter() - started) / (2 * repeats) * 1e3
    return {"racket_build_ms": racket_ms, "joint_loads_100_samples_ms": loads_ms}


def _bench(args) -> int:
    from backhand.simulation import benchmark

    if not 1 <= args.repeats <= 100:  # a median of more than 100 runs says nothing more, and takes hours
        raise InputError("--repeats", f"{args.repeats} is outside 1..100", "give e.g. 5")
    if not 2 <= args.sweep_runs <= 100_000:
        raise InputError("--sweep-runs", f"{args.sweep_runs} is outside 2..100000", "give e.g. 1000")
    import xarray  # noqa: F401  (the sweep benchmark's dataset, at its end: refused before the runs, not after)
    result: dict = {"backhand_version": __version__, "cpu_count": os.cpu_count()}
    result.update(benchmark.trial_benchmark(repeats=args.repeats, cold=not args.skip_cold))
    result.update(benchmark.component_timings(args.repeats))
    result.update(benchmark.experiment_timings(args.repeats))
    result.update(_part_timings(args.repeats))
    from backhand.studies.sweep.benchmark import sweep_benchmark

    result.update(sweep_benchmark(args.sweep_runs))
    if args.identification:
        from backhand.identification.benchmark import sa_against_modern

        result["identification"] = sa_against_modern(progress=not args.json)
    if args.reconstruction:
        result.update(benchmark.reconstruction_benchmark())
    emit(result, args.json)
    return 0
