"""Stringbed parameters from clamped-racket COR measurements (thesis 5.6.2).

The thesis fired balls normally at six points of the clamped racket at the lowest and highest
speed (18 and 33 m/s), and varied the eleven stringbed parameters (ST0, KS1-4, K5-10) with
simulated annealing until the simulated CORs matched: score = mean absolute percentage COR
difference over the rows (Table 5.20). The parameters were then put in the static model, a
weight hung from each point, and scored the same way against the measured deflections
(Table 5.21). For the higher tensions it also refitted ST0 alone, the other ten taken from
the lower tension.

Input files (units in the column names):

* COR data: ``row, column, speed_in_m_s, cor`` (one row per impact or per mean);
* static data (optional): ``row, column, mass_kg, deflection_mm``.

Every evaluation solves one prepared impact per COR row (:class:`StringbedImpact`, built once)
with new racket values; all rows of all parameter vectors of a batch run on every core.
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from backhand.components.stringbed import BASE_STIFFNESS, FRAME_FACTOR
from backhand.errors import InputError
from backhand.identification.data import points_of, read_table
from backhand.identification.optimise import FreeParameter, Objective, Result, SASettings, fingerprint, optimise
from backhand.mechanics.problem import SolveError, solve
from backhand.presets.racket import load_racket
from backhand.simulation import experiments as rigs

COR_COLUMNS = ["row", "column", "speed_in_m_s", "cor"]
STATIC_COLUMNS = ["row", "column", "mass_kg", "deflection_mm"]
TENSION = "racket.stringbed.initial_tension_n"
ALL_FREE = (TENSION, *(f"racket.stringbed.{n}" for n in BASE_STIFFNESS.values()),
            *(f"racket.stringbed.{n}" for n in FRAME_FACTOR.values()))
# Search bounds: wide around the spread of Table 5.20 (KS 0.98e5 to 9.44e5 N/m, K 0.34 to 3.03,
# ST0 648 to 1068 N); stiffnesses and factors searched in log, the tension linearly.
BOUNDS = {"initial_tension_n": (200.0, 2000.0, False), **{n: (2e4, 2e6, True) for n in BASE_STIFFNESS.values()},
          **{n: (0.1, 5.0, True) for n in FRAME_FACTOR.values()}}
FAILED_COR = 0.0  # a run that fails (the ball never leaves) scores as COR 0: a 100 % miss


def read_cor(path: str | Path) -> pd.DataFrame:
    table = read_table(path, "--cor", COR_COLUMNS, integer=("row", "column"))
    points_of(table, "--cor", Path(path).name)
    if not ((table["speed_in_m_s"] > 0) & (table["speed_in_m_s"] <= 100)).all():
        raise InputError("--cor", f"{Path(path).name}: speed_in_m_s must lie in (0, 100] m/s")
    if not ((table["cor"] > 0) & (table["cor"] < 1.5)).all():
        raise InputError("--cor", f"{Path(path).name}: cor must lie in (0, 1.5)", "give outbound / inbound speed")
    return table


def read_static(path: str | Path) -> pd.DataFrame:
    table = read_table(path, "--static", STATIC_COLUMNS, integer=("row", "column"))
    points_of(table, "--static", Path(path).name)
    if not ((table["mass_kg"] > 0) & (table["deflection_mm"] > 0)).all():
        raise InputError("--static", f"{Path(path).name}: mass_kg and deflection_mm must be positive")
    return table


def free_parameters(racket_name: str, free: str | list[str] = "all") -> tuple[FreeParameter, ...]:
    """The parameters to vary (``all`` = the eleven of 5.6.2), started at the racket's values."""
    names = list(ALL_FREE) if free in ("all", ["all"]) else ([free] if isinstance(free, str) else list(free))
    racket = load_racket(racket_name)
    out = []
    for name in names:
        key = name.removeprefix("racket.").removeprefix("stringbed.")
        if key not in BOUNDS:
            raise InputError("--free", f"{name!r} is not a stringbed parameter of the 5.6.2 fit",
                             f"choose 'all' or paths among {', '.join(ALL_FREE)}")
        low, high, log = BOUNDS[key]
        start = float(np.clip(racket[f"stringbed.{key}"], low, high))
        out.append(FreeParameter(f"racket.stringbed.{key}", low, high, start, log))
    if len({p.name for p in out}) != len(out):
        raise InputError("--free", "a parameter is named twice")
    return tuple(out)


def solve_all(problems: list) -> list:
    """Solve independent problems on every core (the compiled integrator releases the GIL); a
    failed run gives None. :func:`solve_batch` does this for one problem with many parameter sets;
    here the rows differ in initial state too."""
    def run(problem):
        try:
            return solve(problem)
        except SolveError:
            return None

    with ThreadPoolExecutor(max_workers=os.cpu_count() or 1) as pool:
        return list(pool.map(run, problems))


@dataclass(frozen=True)
class CorRows:
    """The prepared impacts of the COR rows: evaluating new racket values reads no file."""

    impacts: tuple[rigs.StringbedImpact, ...]
    measured: np.ndarray

    @classmethod
    def prepare(cls, racket_name: str, table: pd.DataFrame, ball_name: str = "pro-penn-titanium") -> CorRows:
        impacts = tuple(rigs.prepare_stringbed_impact(racket_name, (int(r), int(c)), float(v), ball_name=ball_name)
                        for r, c, v in zip(table["row"], table["column"], table["speed_in_m_s"], strict=True))
        return cls(impacts, table["cor"].to_numpy(float))

    def cors(self, overrides: list[dict]) -> np.ndarray:
        """Model CORs, one row per set of racket values (preset paths), one column per COR row."""
        problems = [impact.with_racket(o).problem for o in overrides for impact in self.impacts]
        solutions = solve_all(problems)
        out = np.empty(len(problems))
        for k, (problem, solution) in enumerate(zip(problems, solutions, strict=True)):
            impact = self.impacts[k % len(self.impacts)]
            if solution is None or solution.event_time("ball_leaves") is None:
                out[k] = FAILED_COR
                continue
            m = problem.model
            out[k] = solution.final_state[m.n + m.coordinates.index("ball.y")] / impact.normal_speed
        return out.reshape(len(overrides), len(self.impacts))


def _overrides(names: list[str], x: np.ndarray) -> list[dict]:
    return [{n.removeprefix("racket."): float(v) for n, v in zip(names, row, strict=True)} for row in np.atleast_2d(x)]


def cor_objective(rows: CorRows, free: tuple[FreeParameter, ...], racket_name: str = "") -> Objective:
    names = [p.name for p in free]

    def residuals(x):  # percentage COR differences, one column per row
        return (rows.cors(_overrides(names, x)) - rows.measured) / rows.measured * 100

    return Objective(free, residuals, lambda r: np.mean(np.abs(r), axis=1),
                     fingerprint("stringbed-cor", racket_name, rows.measured,
                                 [(i.point, i.speed) for i in rows.impacts]))


def static_deflections(racket_name: str, table: pd.DataFrame, values: dict[str, float]) -> np.ndarray:
    overrides = {k if k.startswith("racket.") else f"racket.{k}": v for k, v in values.items()}
    return np.array([rigs.static_load(racket_name, (int(r), int(c)), float(m), overrides=overrides)["deflection_mm"]
                     for r, c, m in zip(table["row"], table["column"], table["mass_kg"], strict=True)])


@dataclass
class StringbedFit:
    result: Result
    racket: str
    cor: pd.DataFrame
    static: pd.DataFrame | None
    model_cor: np.ndarray
    model_deflection_mm: np.ndarray | None

    @property
    def score_percent(self) -> float:
        return float(self.result.score)

    @property
    def static_score_percent(self) -> float | None:
        if self.static is None:
            return None
        measured = self.static["deflection_mm"].to_numpy(float)
        return float(np.mean(np.abs(self.model_deflection_mm - measured) / measured) * 100)

    def summary(self) -> dict:
        r = self.result
        per_row = [{"row": int(a), "column": int(b), "speed_in_m_s": float(v), "cor_measured": float(c),
                    "cor_model": float(m), "difference_percent": float((m - c) / c * 100)}
                   for a, b, v, c, m in zip(self.cor["row"], self.cor["column"], self.cor["speed_in_m_s"],
                                            self.cor["cor"], self.model_cor, strict=True)]
        out = {"procedure": "stringbed", "racket": self.racket, "parameters": r.parameters,
               "score_percent": self.score_percent,
               "score_sd_percent": float(np.std(np.abs(r.residuals), ddof=1)) if r.residuals.size > 1 else 0.0,
               "static_score_percent": self.static_score_percent, "per_row": per_row,
               "evaluations": r.evaluations, "evaluations_replayed": r.evaluations_replayed, "method": r.method,
               "seed": r.seed, "wall_s": r.wall_s, "stopped_by": r.stopped_by}
        if self.static is not None:
            out["per_static_row"] = [
                {"row": int(a), "column": int(b), "mass_kg": float(m), "deflection_mm_measured": float(d),
                 "deflection_mm_model": float(s), "difference_percent": float((s - d) / d * 100)}
                for a, b, m, d, s in zip(self.static["row"], self.static["column"], self.static["mass_kg"],
                                         self.static["deflection_mm"], self.model_deflection_mm, strict=True)]
        return out


def identify_stringbed(racket_name: str, cor: pd.DataFrame, static: pd.DataFrame | None = None,
                       free: str | list[str] = "all", *, method: str = "lsq", seed: int = 0,
                       max_evaluations: int = 2000, checkpoint: str | Path | None = None, progress: bool = False,
                       sa: SASettings | None = None, target_score: float | None = None) -> StringbedFit:
    """Fit the free stringbed parameters of ``racket_name`` to measured CORs (5.6.2)."""
    parameters = free_parameters(racket_name, free)
    rows = CorRows.prepare(racket_name, cor)
    objective = cor_objective(rows, parameters, racket_name)
    result = optimise(objective, method, seed=seed, max_evaluations=max_evaluations, checkpoint=checkpoint,
                      progress=progress, sa=sa, target_score=target_score)
    model_cor = rows.measured * (1 + result.residuals / 100)
    deflection = static_deflections(racket_name, static, result.parameters) if static is not None else None
    return StringbedFit(result, racket_name, cor, static, model_cor, deflection)
