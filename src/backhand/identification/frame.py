"""Identifying equipment parameters from measurements, as chapter 5 did.

Frame stiffness and damping (5.4.2): the thesis perturbed the torsional stiffness and damping of
the pin until the simulated hammer-test acceleration matched the measured trace, compared every
1 ms over 100 ms, scored by the RMS difference as a percentage of the measured peak (Tables 5.7,
5.8 report it). :func:`fit_frame` does the same with a least-squares search instead of manual
perturbation, for any measured trace (time in s, acceleration in m/s² along the blow).

The measured traces are not in the document, so the tests plant known values in a simulated
trace, add noise, and recover them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import optimize

from backhand.errors import InputError
from backhand.simulation import experiments as rigs

COMPARE_DT = 1e-3  # s, as 5.4.2
COMPARE_WINDOW = 0.1  # s


@dataclass(frozen=True)
class FrameFit:
    stiffness_nm_rad: float
    damping_nms_rad: float
    rms_percent: float  # RMS difference as a percentage of the measured peak (Tables 5.7, 5.8)
    evaluations: int


def _simulated(racket: str, mode: str, stiffness: float, damping: float, times: np.ndarray,
               peak_force_n: float, pulse_s: float) -> np.ndarray:
    overrides = {f"frame.{mode}_stiffness_nm_rad": stiffness, f"frame.{mode}_damping_nms_rad": damping}
    trace = rigs.hammer_test(racket, mode, overrides=overrides, peak_force_n=peak_force_n, pulse_s=pulse_s,
                             duration_s=float(times[-1]) + 1e-3, sample_dt=5e-5)["trace"]
    return np.interp(times, trace["time_s"], trace["acceleration_m_s2"])


def fit_frame(racket: str, mode: str, time_s, acceleration_m_s2, *, initial: tuple[float, float] | None = None,
              peak_force_n: float = 50.0, pulse_s: float = 5e-4) -> FrameFit:
    """Torsional stiffness and damping of one bending mode from a hammer-test trace."""
    if mode not in ("out_of_plane", "in_plane"):
        raise InputError("mode", f"unknown mode {mode!r}", "choose out_of_plane or in_plane")
    time_s, measured = np.asarray(time_s, float), np.asarray(acceleration_m_s2, float)
    if time_s.shape != measured.shape or time_s.ndim != 1 or time_s.size < 10:
        raise InputError("trace", "time and acceleration must be 1-D arrays of the same length (10 samples or more)")
    if np.any(np.diff(time_s) <= 0) or not np.all(np.isfinite(measured)):
        raise InputError("trace", "time must increase and accelerations be finite")
    compare = np.arange(0.0, min(COMPARE_WINDOW, time_s[-1]) + 1e-12, COMPARE_DT)
    target = np.interp(compare, time_s, measured)
    peak = np.max(np.abs(target))
    start = initial or (1000.0, 0.05)
    count = 0

    def residual(log_x):
        nonlocal count
        count += 1
        stiffness, damping = np.exp(log_x)
        return (_simulated(racket, mode, stiffness, damping, compare, peak_force_n, pulse_s) - target) / peak

    solution = optimize.least_squares(residual, np.log(start), x_scale=1.0, diff_step=1e-3, max_nfev=200)
    stiffness, damping = np.exp(solution.x)
    rms = float(np.sqrt(np.mean(solution.fun**2)) * 100)
    return FrameFit(float(stiffness), float(damping), rms, count)


# -- the same fit through the optimiser layer (``backhand identify frame``) ---------------------------

TRACE_COLUMNS = ["time_s", "acceleration_m_s2"]
PLANES = {"out": "out_of_plane", "in": "in_plane"}
STIFFNESS_BOUNDS = (50.0, 2e4)  # N m/rad, log; Tables 5.7, 5.8 give about 1e3 to 2e3
DAMPING_BOUNDS = (1e-3, 2.0)  # N m s/rad, log


def read_trace(path) -> tuple[np.ndarray, np.ndarray]:
    from backhand.identification.data import read_table

    table = read_table(path, "--trace", TRACE_COLUMNS)
    time_s, acc = table["time_s"].to_numpy(float), table["acceleration_m_s2"].to_numpy(float)
    if time_s.size < 10 or np.any(np.diff(time_s) <= 0):
        raise InputError("--trace", "time_s must increase, over 10 samples or more")
    return time_s, acc


def identify_frame(racket: str, plane: str, time_s, acceleration_m_s2, *, method: str = "lsq", seed: int = 0,
                   max_evaluations: int = 300, checkpoint=None, progress: bool = False, sa=None,
                   peak_force_n: float = 50.0, pulse_s: float = 5e-4):
    """Torsional stiffness and damping of one bending mode (``plane`` 'out' or 'in') from a
    hammer-test trace; residuals every 1 ms over 100 ms as percentages of the measured peak."""
    from concurrent.futures import ThreadPoolExecutor

    from backhand.identification.optimise import FreeParameter, Objective, fingerprint, optimise
    from backhand.presets.racket import load_racket

    if plane not in PLANES:
        raise InputError("--plane", f"unknown plane {plane!r}", "choose out or in")
    mode = PLANES[plane]
    time_s, measured = np.asarray(time_s, float), np.asarray(acceleration_m_s2, float)
    compare = np.arange(0.0, min(COMPARE_WINDOW, time_s[-1]) + 1e-12, COMPARE_DT)
    target = np.interp(compare, time_s, measured)
    peak = float(np.max(np.abs(target)))
    if peak <= 0:
        raise InputError("--trace", "the acceleration is zero throughout")
    preset = load_racket(racket)
    free = (FreeParameter(f"racket.frame.{mode}_stiffness_nm_rad", *STIFFNESS_BOUNDS,
                          float(np.clip(preset[f"frame.{mode}_stiffness_nm_rad"], *STIFFNESS_BOUNDS)), log=True),
            FreeParameter(f"racket.frame.{mode}_damping_nms_rad", *DAMPING_BOUNDS,
                          float(np.clip(preset[f"frame.{mode}_damping_nms_rad"], *DAMPING_BOUNDS)), log=True))

    def residuals(x):
        with ThreadPoolExecutor() as pool:  # one hammer test per thread (the integrator releases the GIL)
            runs = list(pool.map(lambda row: _simulated(racket, mode, row[0], row[1], compare, peak_force_n, pulse_s),
                                 x))
        return (np.array(runs) - target) / peak * 100

    objective = Objective(free, residuals, lambda r: np.sqrt(np.mean(r**2, axis=1)),
                          fingerprint("frame", racket, plane, target, peak_force_n, pulse_s))
    return optimise(objective, method, seed=seed, max_evaluations=max_evaluations, checkpoint=checkpoint,
                    progress=progress, sa=sa)
