"""The grip parameters of one trial from the racket's motion in the hand (thesis 4.5.2, Table 4.7).

The eight parameters of the hand-racket interface (hypothenar and thenar stiffness, damping and
pre-force; handle torsion stiffness and damping) are varied until the simulated racket moves in
the hand as the performance did. S_GRIP (Figure 4.11): the RMS differences of the three racket-point
displacements (cm) and the three hand-racket angles (deg), weighted 1/6 each (1 cm = 1 deg), plus
one penalty point per m/s between the simulated outbound ball speed and ``ball_speed_out_m_s`` when
given. The performance file is the format of :mod:`backhand.simulation.s_mod_score`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from backhand.identification.optimise import FreeParameter, Objective, Result, fingerprint, optimise
from backhand.mechanics.problem import SolveError, solve_batch
from backhand.motion.chain import chain_state_from_motion
from backhand.simulation import s_mod_score
from backhand.simulation import trial as sim

# (path, lower, upper, log): generous bounds around Table 4.7's values.
GRIP = (("grip.hypothenar_stiffness_n_m", 1e3, 1e6, True), ("grip.thenar_stiffness_n_m", 1e3, 1e6, True),
        ("grip.hypothenar_damping_ns_m2", 1e3, 1e7, True), ("grip.thenar_damping_ns_m2", 1e3, 1e7, True),
        ("grip.hypothenar_preload_n", 0.0, 100.0, False), ("grip.thenar_preload_n", 0.0, 100.0, False),
        ("grip.torsion_stiffness_nm_rad", 1.0, 1e4, True), ("grip.torsion_damping_nms_rad", 0.01, 1e3, True))
FAILED_RUN_SCORE = 1e3  # a run that fails scores as a very poor match


@dataclass(frozen=True)
class GripRuns:
    """The trial's racket group, prepared once: each evaluation changes only the grip values (and
    re-solves the initial grip forces, which depend on them)."""

    setup: sim.Setup
    racket: sim.RacketProblem
    chain_fine: object
    chain_samples: object

    @classmethod
    def prepare(cls, trial, overrides: dict | None = None, subject=None) -> GripRuns:
        setup = sim.prepare(trial, end_ms=50.0, overrides=overrides, subject=subject)
        fine = chain_state_from_motion(setup.trial.motion, sim.time_grid(setup.end_s), setup.chain)
        samples = np.round(np.arange(0.0, setup.end_s + 1e-12, setup.sample_s), 12)
        return cls(setup, sim.racket_problem(setup, fine), fine,
                   chain_state_from_motion(setup.trial.motion, samples, setup.chain))

    def run(self, grips: list[dict]) -> list[tuple[pd.DataFrame, float | None] | None]:
        """Per set of grip values: the racket kinematics (4.5.2 format) and the outbound ball speed."""
        problems = []
        for values in grips:
            problem = self.racket.problem.with_parameters(values)
            problems.append(problem.with_parameters(sim.solve_initial_grip_forces(problem)))

        def kinematics(_, solution):
            series = solution.outputs(grid_only=True)
            end = solution.event_time(self.racket.event)
            speed = None
            if end is not None:
                at = int(np.flatnonzero(solution.times == end)[0])
                v = sim.global_ball_velocity(solution.states[at], solution.problem.model, self.chain_fine, end)
                speed = float(np.linalg.norm(v))
            return s_mod_score.racket_kinematics(self.chain_samples, series), speed

        try:
            return solve_batch(problems[0], problems, then=kinematics)
        except SolveError:
            return [None for _ in problems]


def s_grip(simulated: pd.DataFrame, measured: pd.DataFrame, speed: float | None, limit: float | None) -> np.ndarray:
    """The six RMS components (cm and deg) and the ball-speed penalty, as one residual row whose
    weighted mean is S_GRIP."""
    times = measured["time_s"].to_numpy()
    parts = []
    for name, scale in [(n, 100.0) for n in s_mod_score.POINT] + [(n, np.degrees(1.0)) for n in s_mod_score.ANGLES]:
        model = np.interp(times, simulated["time_s"], simulated[name])
        parts.append(np.sqrt(np.mean((model - measured[name]) ** 2)) * scale)
    penalty = abs(speed - limit) if (limit is not None and speed is not None) else 0.0
    return np.array(parts + [penalty])


@dataclass
class GripFit:
    result: Result
    trial: int | str  # a bundled trial's number or a user trial's name

    def summary(self) -> dict:
        r = self.result
        parts = dict(zip([*(n.removesuffix("_m") + "_rms_cm" for n in s_mod_score.POINT),
                          *(n.removesuffix("_rad") + "_rms_deg" for n in s_mod_score.ANGLES), "ball_speed_penalty"],
                         r.residuals.tolist(), strict=True))
        return {"procedure": "grip", "trial": self.trial, "parameters": r.parameters, "s_grip_percent": float(r.score),
                "components": parts, "evaluations": r.evaluations, "method": r.method, "seed": r.seed,
                "wall_s": r.wall_s, "stopped_by": r.stopped_by}


def identify_grip(trial, measured: pd.DataFrame, ball_speed_out_m_s: float | None = None, *, method: str = "lsq",
                  seed: int = 0, max_evaluations: int = 400, checkpoint=None, progress: bool = False, sa=None,
                  start: dict | None = None, subject=None) -> GripFit:
    runs = GripRuns.prepare(trial, subject=subject)
    start = {**runs.setup.grip, **{k.removeprefix("grip."): v for k, v in (start or {}).items()}}
    free = tuple(FreeParameter(path, lo, hi, float(np.clip(start[path.removeprefix("grip.")], lo, hi)), log=log)
                 for path, lo, hi, log in GRIP)
    names = [p.name for p in free]

    def residuals(x):
        out = []
        for run in runs.run([dict(zip(names, map(float, row), strict=True)) for row in x]):
            out.append(np.full(7, FAILED_RUN_SCORE) if run is None else s_grip(run[0], measured, run[1],
                                                                               ball_speed_out_m_s))
        return np.array(out)

    weights = np.array([1 / 6] * 6 + [1.0])  # the penalty adds its points to the score
    objective = Objective(free, residuals, lambda res: res @ weights,
                          fingerprint("grip", runs.setup.trial.ref, measured.to_numpy(float), ball_speed_out_m_s))
    result = optimise(objective, method, seed=seed, max_evaluations=max_evaluations, checkpoint=checkpoint,
                      progress=progress, sa=sa)
    return GripFit(result, runs.setup.trial.ref)
