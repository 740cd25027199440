"""Stringbed friction coefficients from oblique impacts (thesis 5.5.2, Fig. 3.6, Table 5.11).

Balls fired obliquely at the nine points of the clamped racket; the rebound angle measured from
the stringbed normal. The thesis varied only the friction coefficients of the three regions
(centre mu1, edges mu2, corners mu3) until the simulated rebound angles matched: score = mean
percentage difference of the rebound angles.

Input file: ``row, column, speed_in_m_s, angle_in_deg, rebound_deg``. Angles as ``backhand
experiment oblique``: the inbound angle from the stringbed normal, positive towards the tip
(plane longitudinal) or towards column +1 (plane lateral); the rebound angle is the outbound
velocity's angle from the normal, with the same sign convention.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from backhand.components.face import friction_region
from backhand.errors import InputError
from backhand.identification.data import points_of, read_table
from backhand.identification.optimise import FreeParameter, Objective, Result, fingerprint, optimise
from backhand.identification.stringbed import solve_all
from backhand.presets.racket import load_racket
from backhand.simulation import experiments as rigs

COLUMNS = ["row", "column", "speed_in_m_s", "angle_in_deg", "rebound_deg"]
REGIONS = ("centre", "edge", "corner")
BOUNDS = (0.02, 1.0)  # coefficient of friction; Table 5.11 spans 0.26 to 0.38


def read_angles(path: str | Path) -> pd.DataFrame:
    table = read_table(path, "--angles", COLUMNS, integer=("row", "column"))
    points_of(table, "--angles", Path(path).name)
    if not ((table["speed_in_m_s"] > 0) & (table["speed_in_m_s"] <= 100)).all():
        raise InputError("--angles", f"{Path(path).name}: speed_in_m_s must lie in (0, 100] m/s")
    if not (table["angle_in_deg"].abs() <= 80).all() or not (table["rebound_deg"].abs() < 90).all():
        raise InputError("--angles", f"{Path(path).name}: angles must lie within 80 degrees of the normal")
    if (table["rebound_deg"].abs() < 0.1).any():
        raise InputError("--angles", f"{Path(path).name}: a rebound angle near 0 degrees has no percentage difference",
                         "leave out near-normal rebounds")
    return table


@dataclass(frozen=True)
class ObliqueRows:
    impacts: tuple[rigs.StringbedImpact, ...]
    measured: np.ndarray

    @classmethod
    def prepare(cls, racket: str, table: pd.DataFrame, plane: str = "longitudinal") -> ObliqueRows:
        impacts = tuple(rigs.prepare_stringbed_impact(racket, (int(r), int(c)), float(v), float(a), plane)
                        for r, c, v, a in zip(table["row"], table["column"], table["speed_in_m_s"],
                                              table["angle_in_deg"], strict=True))
        return cls(impacts, table["rebound_deg"].to_numpy(float))

    def rebound_deg(self, overrides: list[dict]) -> np.ndarray:
        problems = [impact.with_racket(o).problem for o in overrides for impact in self.impacts]
        out = np.empty(len(problems))
        for k, solution in enumerate(solve_all(problems)):
            impact = self.impacts[k % len(self.impacts)]
            if solution is None or solution.event_time("ball_leaves") is None:
                out[k] = 0.0  # a failed run: a 100 % miss
                continue
            m = solution.problem.model
            i = m.n + m.coordinates.index("ball.x")
            v = solution.final_state[i:i + 3]
            tangent = v[2] if impact.plane == "longitudinal" else v[0]
            out[k] = math.degrees(math.atan2(tangent, v[1]))
        return out.reshape(len(overrides), len(self.impacts))


def free_parameters(racket: str, table: pd.DataFrame) -> tuple[FreeParameter, ...]:
    """The coefficients of the regions the data touch, started at the racket's values."""
    preset = load_racket(racket)
    touched = {friction_region(p) for p in points_of(table, "--angles", "the data")}
    return tuple(FreeParameter(f"racket.friction.mu_{r}", *BOUNDS, float(np.clip(preset[f"friction.mu_{r}"], *BOUNDS)))
                 for r in REGIONS if r in touched)


@dataclass
class FrictionFit:
    result: Result
    racket: str
    table: pd.DataFrame
    model_rebound_deg: np.ndarray

    def summary(self) -> dict:
        r = self.result
        rows = [{"row": int(a), "column": int(b), "speed_in_m_s": float(v), "angle_in_deg": float(g),
                 "rebound_deg_measured": float(m), "rebound_deg_model": float(s),
                 "difference_percent": float((s - m) / abs(m) * 100)}
                for a, b, v, g, m, s in zip(self.table["row"], self.table["column"], self.table["speed_in_m_s"],
                                            self.table["angle_in_deg"], self.table["rebound_deg"],
                                            self.model_rebound_deg, strict=True)]
        return {"procedure": "friction", "racket": self.racket, "parameters": r.parameters,
                "score_percent": float(r.score),
                "score_sd_percent": float(np.std(np.abs(r.residuals), ddof=1)) if r.residuals.size > 1 else 0.0,
                "per_row": rows, "evaluations": r.evaluations, "evaluations_replayed": r.evaluations_replayed,
                "method": r.method, "seed": r.seed, "wall_s": r.wall_s, "stopped_by": r.stopped_by}


def identify_friction(racket: str, table: pd.DataFrame, plane: str = "longitudinal", *, method: str = "lsq",
                      seed: int = 0, max_evaluations: int = 500, checkpoint=None, progress: bool = False,
                      sa=None) -> FrictionFit:
    rows = ObliqueRows.prepare(racket, table, plane)
    free = free_parameters(racket, table)
    names = [p.name for p in free]

    def residuals(x):
        overrides = [{n.removeprefix("racket."): float(v) for n, v in zip(names, row, strict=True)} for row in x]
        return (rows.rebound_deg(overrides) - rows.measured) / np.abs(rows.measured) * 100

    objective = Objective(free, residuals, lambda res: np.mean(np.abs(res), axis=1),
                          fingerprint("friction", racket, plane, table.to_numpy(float)))
    result = optimise(objective, method, seed=seed, max_evaluations=max_evaluations, checkpoint=checkpoint,
                      progress=progress, sa=sa)
    model = rows.measured + result.residuals / 100 * np.abs(rows.measured)
    return FrictionFit(result, racket, table, model)
