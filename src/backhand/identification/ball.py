"""The ball's contact law from force-plate traces (thesis 5.5.1, Eq. 3.3, Table 5.9).

Each trace is one ball fired normally at the rigid plate: the inbound speed and the normal force
over time (time zero is first contact). Per trace the stiffness k and damping c of Eq. 3.3 are
matched so that the simulated force follows the measured one, the score being the RMS difference
as a percentage of the largest measured force; then, as Table 5.9, k and c are fitted as linear
laws in the inbound speed, which is what the ball preset holds.

Input file: ``speed_in_m_s, time_s, force_n`` (one row per sample, traces told apart by their
speed). The top-plate motion correction of 5.5.1 (column ``plate_acceleration_m_s2``) needs the
plate's mass, which the thesis does not give: such a column is refused rather than ignored.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from backhand.errors import InputError
from backhand.identification.data import read_table
from backhand.identification.optimise import FreeParameter, Objective, Result, fingerprint, optimise
from backhand.mechanics.problem import SolveError, solve_batch
from backhand.presets.ball import contact_coefficients, load_ball
from backhand.simulation import experiments

COLUMNS = ["speed_in_m_s", "time_s", "force_n"]
STIFFNESS_BOUNDS = (5e3, 5e5)  # N/m; Table 5.9 fits 43-65 kN/m
DAMPING_BOUNDS = (0.1, 500.0)  # N s/m; Table 5.9 fits 19-36 N s/m


def read_traces(path: str | Path) -> dict[float, pd.DataFrame]:
    """The traces by inbound speed, each sorted in time, checked."""
    name = Path(path).name
    table = read_table(path, "--traces", COLUMNS, optional=("plate_acceleration_m_s2",))
    if "plate_acceleration_m_s2" in table.columns:
        raise InputError("--traces", f"{name}: the top-plate correction (plate_acceleration_m_s2) needs the plate's "
                         "mass, which backhand does not have", "correct the force before, and drop the column")
    traces = {}
    for speed, trace in table.groupby("speed_in_m_s", sort=True):
        if not 0 < speed <= 100:
            raise InputError("--traces", f"{name}: speed_in_m_s {speed:g} is not an impact speed", "give (0, 100] m/s")
        trace = trace.sort_values("time_s")
        if len(trace) < 10 or trace["force_n"].max() <= 0:
            raise InputError("--traces", f"{name}: the trace at {speed:g} m/s has too few samples or no force",
                             "give at least 10 samples through the contact")
        traces[float(speed)] = trace.reset_index(drop=True)
    return traces


@dataclass(frozen=True)
class TraceFit:
    speed_in_m_s: float
    result: Result
    contact_time_ms: float

    def row(self) -> dict:
        k, c = self.result.x
        return {"speed_in_m_s": self.speed_in_m_s, "stiffness_n_m": float(k), "damping_ns_m": float(c),
                "contact_time_ms": self.contact_time_ms, "rms_percent": float(self.result.score)}


def _fit_trace(ball, speed: float, trace: pd.DataFrame, **options) -> TraceFit:
    problem = experiments.plate_problem(ball, speed)
    times, measured = trace["time_s"].to_numpy(), trace["force_n"].to_numpy()
    peak = measured.max()
    k0, c0 = contact_coefficients(ball, speed)
    free = (FreeParameter("ball.contact_stiffness_n_m", *STIFFNESS_BOUNDS, float(np.clip(k0, *STIFFNESS_BOUNDS)),
                          log=True),
            FreeParameter("ball.contact_damping_ns_m", *DAMPING_BOUNDS, float(np.clip(c0, *DAMPING_BOUNDS)),
                          log=True))

    def forces(x: np.ndarray) -> list[np.ndarray | None]:
        def trace_of(_, solution):
            out = solution.outputs()
            return np.interp(times, out["time_s"], out["ball_force_n"], left=0.0, right=0.0)

        sets = [{p.name: float(v) for p, v in zip(free, row, strict=True)} for row in x]
        try:
            return solve_batch(problem, sets, then=trace_of)
        except SolveError:  # a run that fails scores as no force at all
            return [np.zeros_like(measured) for _ in sets]

    def residuals(x):
        return np.array([(f - measured) / peak * 100 for f in forces(x)])

    objective = Objective(free, residuals, lambda res: np.sqrt(np.mean(res**2, axis=1)),
                          fingerprint("ball", speed, trace[COLUMNS].to_numpy(float)))
    result = optimise(objective, **options)
    fitted = problem.with_parameters(dict(zip(objective.names, result.x, strict=True)))
    contact = solve_batch(fitted, [{}], then=lambda _, s: s.t_final)[0]
    return TraceFit(speed, result, float(contact * 1e3))


@dataclass
class BallFit:
    traces: list[TraceFit]
    stiffness_law: tuple[float, float]  # slope (N/m per m/s), intercept (N/m)
    damping_law: tuple[float, float]

    @property
    def parameters(self) -> dict[str, float]:
        return {"ball.stiffness_slope_n_m_per_m_s": self.stiffness_law[0],
                "ball.stiffness_intercept_n_m": self.stiffness_law[1],
                "ball.damping_slope_ns_m_per_m_s": self.damping_law[0],
                "ball.damping_intercept_ns_m": self.damping_law[1]}

    def summary(self) -> dict:
        results = [t.result for t in self.traces]
        return {"procedure": "ball", "parameters": self.parameters,
                "per_trace": [t.row() for t in self.traces],
                "stiffness_law": {"stiffness_slope": self.stiffness_law[0],
                                  "stiffness_intercept_n_m": self.stiffness_law[1]},
                "damping_law": {"damping_slope": self.damping_law[0], "damping_intercept_ns_m": self.damping_law[1]},
                "rms_percent": float(np.mean([r.score for r in results])),
                "evaluations": sum(r.evaluations for r in results), "method": results[0].method,
                "seed": results[0].seed, "wall_s": sum(r.wall_s for r in results)}


def identify_ball(traces: dict[float, pd.DataFrame], ball_name: str = "pro-penn-titanium", *, method: str = "lsq",
                  seed: int = 0, max_evaluations: int = 300, checkpoint=None, progress: bool = False,
                  sa=None) -> BallFit:
    """k and c per trace, then their linear laws in the inbound speed (Table 5.9)."""
    ball = load_ball(ball_name)
    fits = []
    for i, (speed, trace) in enumerate(traces.items()):
        journal = None if checkpoint is None else Path(checkpoint) / f"trace-{i:02d}"
        fits.append(_fit_trace(ball, speed, trace, method=method, seed=seed, max_evaluations=max_evaluations,
                               checkpoint=journal, progress=progress, sa=sa))
    speeds = np.array([f.speed_in_m_s for f in fits])
    if len(fits) < 2:
        raise InputError("--traces", "one speed cannot give a law in the inbound speed",
                         "give traces at two or more speeds (Table 5.9 has six)")
    k_law = np.polyfit(speeds, [f.result.x[0] for f in fits], 1)
    c_law = np.polyfit(speeds, [f.result.x[1] for f in fits], 1)
    return BallFit(fits, (float(k_law[0]), float(k_law[1])), (float(c_law[0]), float(c_law[1])))
