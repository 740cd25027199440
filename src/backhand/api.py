"""The functions the package root offers (``backhand.simulate``, ``backhand.load_trial``,
``backhand.parameters(...)``): the command line's main jobs, callable from Python with the same
names, defaults and checks.

Each one only gathers what the modules below it already do, so that a newcomer needs no module
path; whoever wants more reaches those modules directly (``backhand.simulation.trial.prepare``,
``backhand.mechanics.problem``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pandas as pd

from backhand.simulation.setup import prepare
from backhand.simulation.trial import BackhandResult, in_sign_convention
from backhand.simulation.trial import simulate as _simulate_setup
from backhand.trials.trial_file import Trial
from backhand.trials.trial_file import load_trial as _bundled_trial
from backhand.trials.trial_file import load_trial_file as _trial_file


def load_trial(trial: int | str | Path | Trial = 36, *, with_motion: bool = True) -> Trial:
    """A trial: a bundled one by number or name (``36``, ``"trial-36"``), or your own
    ``trial-36.toml``-shaped file (a path ending in ``.toml``); a :class:`Trial` is returned as it is."""
    if isinstance(trial, Trial):
        return trial
    if isinstance(trial, Path) or str(trial).strip().endswith(".toml"):
        return _trial_file(trial, with_motion=with_motion)
    return _bundled_trial(trial, with_motion=with_motion)


def simulate(trial: int | str | Path | Trial = 36, *, racket: str | Path | None = None,
             point: str | tuple[int, int] | None = None, impact_mm: str | tuple[float, float] | None = None,
             arm: str | None = None,
             overrides: dict[str, Any] | None = None, end_ms: float = 50.0, sample_ms: float = 0.5,
             rtol: float = 1e-7, atol: float = 1e-8, signs: str = "chain", no_ball_baseline: bool = True,
             out: str | Path | None = None, subject: str | Path | None = None) -> BackhandResult:
    """One full-backhand run, as ``backhand simulate``: the trial with its own racket and point
    unless given (``impact_mm``: any place on the strings, along and across from the centre in mm),
    ``overrides`` by parameter path (what ``--set`` takes), ``arm`` ``"torque-driven"``
    for the wrist and forearm answering the ball. ``signs`` puts the pronation-supination torques in
    the chain's convention (supination positive) or the thesis's (pronation positive).
    ``no_ball_baseline=False`` skips the second run without the ball (the ``no_ball_*`` and
    ``impact_increment_*`` keys), halving the time. With ``out`` every file of ``--out`` is written
    there as well, and ``summary["outputs"]`` names them. ``subject``: a player's subject or
    measurement file (``--subject``; docs/own-trial.md), else the trial file's, else the thesis's.

    Returns the result: ``summary`` (a dict, the keys of ``--json``), ``series`` (a DataFrame, one
    row per sample, units in the column names), ``parameters`` and ``timings``."""
    overrides = dict(overrides or {})
    if arm is not None:
        overrides["options.arm"] = arm  # checked against its choices with every other override
    setup = prepare(load_trial(trial), racket=None if racket is None else str(racket), point=point,
                    impact_mm=impact_mm, overrides=overrides, end_ms=end_ms, sample_ms=sample_ms, rtol=rtol, atol=atol,
                    subject=subject)
    result = _simulate_setup(setup, no_ball_baseline=no_ball_baseline)
    result.summary = in_sign_convention(result.summary, signs)
    if out is not None:
        from backhand.report.run_folder import write_outputs

        result.summary["outputs"] = write_outputs(result, Path(out), overrides, summary=result.summary)
    return result


def parameter_table(trial: int | str | Path | Trial = 36, racket: str | Path | None = None,
                    overrides: dict[str, Any] | None = None) -> pd.DataFrame:
    """Every parameter path of a simulation of ``trial`` (with its racket, or ``racket``), as
    ``backhand parameters`` lists them: a DataFrame indexed by path with value, unit, source and
    range; ``overrides`` are applied and checked as :func:`simulate` would."""
    from backhand.presets.ball import load_ball
    from backhand.presets.racket import load_racket, split_overrides
    from backhand.simulation.setup import trial_parameters

    chosen = load_trial(trial, with_motion=False)
    overrides = dict(overrides or {})
    equipment = {k: overrides.pop(k) for k in list(overrides) if k.startswith(("racket.", "ball."))}
    racket_overrides, ball_overrides = split_overrides(equipment)
    rows = trial_parameters(chosen, load_racket(racket or chosen.racket, racket_overrides),
                            load_ball("pro-penn-titanium", ball_overrides)).with_overrides(overrides).rows()
    return pd.DataFrame(rows).set_index("path")


def sweep(spec: str | Path | dict, out: str | Path | None = None, *, resume: bool = False, backend: str = "local",
          workers: int | None = None, scheduler: str | None = None):
    """A declarative sweep, as ``backhand sweep`` (docs/sweeps.md): ``spec`` a TOML file or the
    same content as a dict. Returns the results as an xarray Dataset (also written to ``out``,
    NetCDF, when given; ``resume`` finishes an interrupted one). ``backend``: ``"local"`` (every
    core), ``"serial"`` (this process) or ``"dask"`` (a local cluster, or ``scheduler``'s)."""
    from backhand.studies.sweep import load_spec, parse_spec, run_sweep

    parsed = parse_spec(spec) if isinstance(spec, dict) else load_spec(spec)
    return run_sweep(parsed, None if out is None else Path(out), resume=resume, backend=backend, workers=workers,
                     scheduler=scheduler).dataset
