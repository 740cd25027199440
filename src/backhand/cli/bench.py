"""``backhand bench``: wall times of the fast path, and its speed-up over the reference path,
measured in one run on this machine (ratios are what to compare across machines).

Warm times are medians over repeated runs after a first run that loads the compiled models.
The cold start is measured in a child process with an empty model cache.
"""

from __future__ import annotations

import os
import sys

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


def _bench(args) -> int:
    if not 1 <= args.repeats <= 100:  # a median of more than 100 runs says nothing more, and takes hours
        raise InputError("--repeats", f"{args.repeats} is outside 1..100", "give e.g. 5")
    if not 2 <= args.sweep_runs <= 100_000:
        raise InputError("--sweep-runs", f"{args.sweep_runs} is outside 2..100000", "give e.g. 1000")
    import xarray  # noqa: F401  (the sweep benchmark's dataset, at its end: refused before the runs, not after)

    from backhand.bench import trial

    result: dict = {"backhand_version": __version__, "cpu_count": os.cpu_count()}
    cold = None if args.skip_cold else [sys.executable, "-m", "backhand.cli", "simulate", "--trial", str(trial.TRIAL)]
    result.update(trial.trial_benchmark(repeats=args.repeats, cold_command=cold))
    result.update(trial.component_timings(args.repeats))
    result.update(trial.experiment_timings(args.repeats))
    from backhand.bench.parts import part_timings

    result.update(part_timings(args.repeats))
    from backhand.bench.sweep import sweep_benchmark

    result.update(sweep_benchmark(args.sweep_runs))
    if args.identification:
        from backhand.bench.identification import sa_against_modern

        result["identification"] = sa_against_modern(progress=not args.json)
    if args.reconstruction:
        result.update(trial.reconstruction_benchmark())
    emit(result, args.json)
    return 0
