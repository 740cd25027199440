"""Declarative sweeps: a TOML spec (:mod:`.spec`) read into runs, computed on this machine's
cores or a Dask cluster (:mod:`.backends`), journaled as they finish (:mod:`.journal`) and
gathered into one xarray Dataset (:mod:`.dataset`) written as NetCDF."""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

from backhand.studies.sweep.spec import Run, SweepSpec, load_spec, parse_spec

__all__ = ["Run", "SweepResult", "SweepSpec", "load_spec", "parse_spec", "run_sweep", "versions"]


@dataclass
class SweepResult:
    out: Path | None
    dataset: object
    runs: int
    failed: int
    resumed: int
    wall_s: float


def versions() -> dict[str, str]:
    import numba
    import numpy
    import scipy

    from backhand.version import __version__

    return {"backhand_version": __version__, "numpy_version": numpy.__version__, "scipy_version": scipy.__version__,
            "numba_version": numba.__version__}


def _parameter_sources(spec: SweepSpec) -> dict[str, dict]:
    """The first run's parameter set, value and source of every path (the sweep's base)."""
    from backhand.errors import InputError
    from backhand.studies.sweep.run import prepare_run

    try:
        setup = prepare_run(spec, spec.run(0))
    except InputError:
        return {}
    return {row["path"]: {"value": row["value"], "source": row["source"]} for row in setup.parameters.rows()}


def run_sweep(spec: SweepSpec, out: Path | None = None, *, resume: bool = False, backend: str = "local",
              workers: int | None = None, scheduler: str | None = None, progress=None) -> SweepResult:
    """Run every run of ``spec`` not already journaled for ``out``, then write the Dataset to
    ``out`` (NetCDF) if given. ``progress(n)`` is called with the number of runs each chunk adds."""
    from backhand.studies.sweep import backends, dataset
    from backhand.studies.sweep.journal import Journal
    from backhand.studies.sweep.run import validate

    validate(spec)
    started = time.perf_counter()
    journal = Journal.open(out, spec.fingerprint(), spec.run_count, resume) if out is not None else None
    done = journal.done if journal is not None else {}
    resumed = len(done)
    if progress is not None and resumed:
        progress(resumed)
    todo = [i for i in range(spec.run_count) if i not in done]
    if todo:
        for results in backends.backend(backend, workers, scheduler)(spec, todo):
            if journal is not None:
                journal.record(results)
            else:
                done.update({i: (s, f) for i, s, f in results})
            if progress is not None:
                progress(len(results))
    ds = dataset.build(spec, done, {**versions(), "parameters": _parameter_sources(spec)})
    if out is not None:
        dataset.write(ds, out)
        journal.remove()
    failed = sum(1 for s, _ in done.values() if s is None)
    return SweepResult(out, ds, spec.run_count, failed, resumed, time.perf_counter() - started)
