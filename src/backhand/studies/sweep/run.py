"""One run of a sweep, where it is computed (this process, a pool worker or a Dask worker): the
spec arrives once per worker and its trials are loaded once; each run returns its numeric
summary or the reason it failed."""

from __future__ import annotations

import math
from functools import lru_cache
from typing import Any

import numpy as np

from backhand.errors import InputError
from backhand.studies.sweep.spec import Run, SweepSpec


@lru_cache(maxsize=8)
def _trial(number: int | None, trial_file: str | None):
    from backhand.trials.trial_file import load_trial, load_trial_file

    return load_trial_file(trial_file) if trial_file else load_trial(number)


def prepare_run(spec: SweepSpec, run: Run):
    """The run's :class:`~backhand.simulation.setup.Setup` (validated like any simulate)."""
    from backhand.simulation.setup import prepare

    choices = run.choices
    overrides = dict(run.overrides)
    if "arm" in choices:
        overrides["options.arm"] = choices["arm"]
    impact_mm = choices.get("impact_mm")
    point = choices.get("point")
    return prepare(_trial(choices.get("trial") if "trial_file" not in spec.base else None,
                          spec.base.get("trial_file")),
                   racket=choices.get("racket"), point=str(point) if point is not None else None,
                   impact_mm=impact_mm, overrides=overrides, end_ms=float(spec.base.get("end_ms", 50.0)),
                   subject=spec.base.get("subject_file"))


def numeric_summary(summary: dict[str, Any]) -> dict[str, float]:
    """Every number of a run's summary (booleans as 0/1, undefined values as NaN); lists, texts
    and tables stay in single runs."""
    out = {}
    for key, value in summary.items():
        if isinstance(value, bool):
            out[key] = float(value)
        elif isinstance(value, int | float):
            out[key] = float(value)
        elif value is None and key.endswith(("_n", "_nm", "_ms", "_m_s", "_deg", "_s")):
            out[key] = math.nan
    return out


def run_one(spec: SweepSpec, index: int) -> tuple[int, dict[str, float] | None, str | None]:
    """(index, numeric summary, None) or (index, None, reason): a failed run never stops a sweep."""
    from backhand.simulation.trial import simulate

    run = spec.run(index)
    try:
        setup = prepare_run(spec, run)
        result = simulate(setup, no_ball_baseline=bool(spec.base.get("baseline", True)))
    except InputError as exc:
        return index, None, str(exc)
    except (RuntimeError, ValueError, ArithmeticError, FloatingPointError) as exc:
        return index, None, f"{type(exc).__name__}: {exc}"
    return index, numeric_summary(result.summary), None


def run_chunk(spec: SweepSpec, indices: list[int]) -> list[tuple[int, dict[str, float] | None, str | None]]:
    return [run_one(spec, i) for i in indices]


def validate(spec: SweepSpec) -> None:
    """Refuse a sweep whose grid names an unknown path or a value out of range before any run:
    each grid value is prepared once (with the other dimensions at their first value), and the
    first sample."""
    seen = {0}
    for axis, values in enumerate(spec.grid.values()):
        for i in range(1, len(values)):
            position = [0] * len(spec.shape)
            position[axis] = i
            seen.add(int(np.ravel_multi_index(position, spec.shape)))
    for index in sorted(seen):
        run = spec.run(index)
        try:
            prepare_run(spec, run)
        except InputError as exc:
            if run.sample is not None and exc.field in spec.draws:
                continue  # a draw out of range fails that run only
            varied = {**run.choices, **run.overrides}
            raise InputError(exc.field, f"{exc.problem} (in the sweep's run {index}: "
                             + ", ".join(f"{k} = {v}" for k, v in varied.items()) + ")",
                             exc.fix or "change that value in the sweep's spec") from None
