"""Sweep throughput for ``backhand bench``: a sweep of trial 36 over impact places drawn on the
face (the session-load shape: 50 ms, no no-ball baseline) on every local core, and the same
sweep on a local Dask cluster of two workers, one after the other in one run."""

from __future__ import annotations

import os
import time

from backhand.studies.sweep import parse_spec, run_sweep


def bench_spec(runs: int):
    return parse_spec({"sweep": {"trial": 36, "baseline": False},
                       "samples": {"n": runs, "seed": 0,
                                   "impact_mm": {"uniform": [[-60.0, -60.0], [60.0, 60.0]]}}})


def sweep_benchmark(runs: int = 1000, dask: bool = True) -> dict:
    spec = bench_spec(runs)
    workers = os.cpu_count() or 1
    started = time.perf_counter()
    local = run_sweep(spec, backend="local", workers=workers)
    local_wall = time.perf_counter() - started
    out = {"sweep_runs": runs, "sweep_workers": workers, "sweep_wall_s": local_wall,
           "sweep_runs_per_s": runs / local_wall, "sweep_failed": local.failed,
           "dask_efficiency": None, "dask_sweep_wall_s": None}
    if dask:
        try:
            import distributed  # noqa: F401
        except ImportError:
            out["dask_note"] = "dask[distributed] is not installed (pip install 'backhand[dask]')"
            return out
        started = time.perf_counter()
        remote = run_sweep(spec, backend="dask", workers=2)
        dask_wall = time.perf_counter() - started
        same = bool(local.dataset.identical(remote.dataset))
        out.update({"dask_sweep_wall_s": dask_wall, "dask_workers": 2, "dask_efficiency": local_wall / dask_wall,
                    "dask_matches_local": same})
    return out
