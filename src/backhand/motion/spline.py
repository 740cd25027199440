"""Quintic smoothing splines for joint-angle time histories (Wood & Jennings, 1979).

Each signal gets its own quintic spline, fitted by FITPACK (``scipy.interpolate.UnivariateSpline``
with ``k=5``): the smoothest spline whose sum of squared residuals does not exceed ``s``. The
smoothing ``s`` is set from the noise in that signal, using the expected residual of a fit that
removes exactly the noise:

    s = n * sigma**2

with sigma the standard deviation of the measurement noise (Reinsch's criterion). sigma is
either given per signal or estimated from the data. The estimate follows the thesis's idea
(section 4.2.2, after King 1998) of comparing each sample with what its neighbours predict, but
uses the fourth difference rather than the mean of the two neighbours: for white noise the
fourth difference has variance 70 sigma**2, while a smooth signal sampled at motion-capture
rates contributes almost nothing to it, so the motion itself is not mistaken for noise. A
median-based spread keeps a few outliers from dominating.

After fitting, all signals are merged into one vector-valued piecewise polynomial, so that
evaluating 14 angles, rates and accelerations costs three polynomial evaluations.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping

import numpy as np
from scipy.interpolate import PPoly, UnivariateSpline

from backhand.errors import InputError
from backhand.motion.columns import N_SIGNALS, SIGNAL_NAMES

DEGREE = 5
_DIFFERENCE_ORDER = 4
_MAD_TO_SD = 1.482602218505602  # standard deviation / median absolute deviation, normal noise


def estimate_noise_sd(y, order: int = _DIFFERENCE_ORDER) -> float:
    """Standard deviation of white noise in uniformly sampled ``y``, from its ``order``-th
    difference (variance ``C(2 order, order) sigma**2`` for white noise)."""
    y = np.asarray(y, dtype=float)
    if len(y) <= order + 2:
        return 0.0
    d = np.diff(y, n=order)
    spread = _MAD_TO_SD * np.median(np.abs(d - np.median(d)))
    return float(spread / math.sqrt(math.comb(2 * order, order)))


def fit_quintic(t, y, noise_sd: float | None = None) -> tuple[UnivariateSpline, float, float]:
    """Quintic smoothing spline of one signal; returns (spline, noise_sd used, smoothing s)."""
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    sigma = estimate_noise_sd(y) if noise_sd is None else float(noise_sd)
    if not math.isfinite(sigma) or sigma < 0:
        raise InputError("noise_sd", f"must be a non-negative number, got {noise_sd!r}")
    s = len(y) * sigma**2
    with warnings.catch_warnings():
        # FITPACK warns when even the smoothest quintic fits closer than s (e.g. a straight line):
        # the closer fit it returns is the right answer, so the warning is noise.
        warnings.simplefilter("ignore", UserWarning)
        spline = UnivariateSpline(t, y, k=DEGREE, s=s)
    return spline, sigma, s


def _merge(splines, t0: float, t1: float) -> PPoly:
    """One vector-valued piecewise quintic holding every spline exactly."""
    breaks = np.unique(np.concatenate([sp.get_knots() for sp in splines] + [[t0, t1]]))
    left = breaks[:-1]
    coefficients = np.empty((DEGREE + 1, len(left), len(splines)))
    for j, sp in enumerate(splines):
        for order in range(DEGREE + 1):
            # Taylor coefficients at each piece's left end (the spline is right-continuous there).
            coefficients[DEGREE - order, :, j] = sp(left, nu=order) / math.factorial(order)
    return PPoly(coefficients, breaks, extrapolate=False)


class JointAngleHistory:
    """Smoothed histories of the 14 prescribed inputs and their first two derivatives.

    ``noise_sd``: ``None`` (estimate every signal), one number for all, or a mapping from signal
    name (see :data:`~backhand.motion.columns.SIGNAL_NAMES`) to a value in SI units (m or rad);
    signals the mapping leaves out are estimated."""

    def __init__(self, time_s, values, noise_sd: float | Mapping[str, float] | None = None,
                 metadata: Mapping[str, str] | None = None, source: str = ""):
        time_s = np.asarray(time_s, dtype=float)
        values = np.asarray(values, dtype=float)
        if values.shape != (len(time_s), N_SIGNALS):
            raise InputError("values", f"expected shape ({len(time_s)}, {N_SIGNALS}), got {values.shape}")
        if isinstance(noise_sd, Mapping):
            unknown = sorted(set(noise_sd) - set(SIGNAL_NAMES))
            if unknown:
                raise InputError(f"noise_sd.{unknown[0]}", "not a signal name",
                                 "see backhand.motion.SIGNAL_NAMES")
        self.time_s = time_s
        self.samples = values
        self.metadata = dict(metadata or {})
        self.source = source
        self.noise_sd: dict[str, float] = {}
        self.smoothing: dict[str, float] = {}
        splines = []
        for j, name in enumerate(SIGNAL_NAMES):
            given = noise_sd.get(name) if isinstance(noise_sd, Mapping) else noise_sd
            spline, sigma, s = fit_quintic(time_s, values[:, j], given)
            splines.append(spline)
            self.noise_sd[name], self.smoothing[name] = sigma, s
        self._value = _merge(splines, time_s[0], time_s[-1])
        self._rate = self._value.derivative(1)
        self._acceleration = self._value.derivative(2)

    @classmethod
    def from_csv(cls, path, noise_sd=None) -> JointAngleHistory:
        """Read a joint-angle CSV file (:mod:`backhand.motion.csvfile`) and fit its splines."""
        from backhand.motion.csvfile import read_csv

        table = read_csv(path)
        return cls(table.time_s, table.values, noise_sd, table.metadata, table.source)

    @property
    def time_range(self) -> tuple[float, float]:
        return float(self.time_s[0]), float(self.time_s[-1])

    def evaluate(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(values, rates, accelerations) at times ``t``, each (m, 14), SI units."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        lo, hi = self.time_range
        tol = 1e-9 * max(1.0, hi - lo)
        if t.size and (t.min() < lo - tol or t.max() > hi + tol):
            raise InputError("time", f"requested {t.min():g} to {t.max():g} s, outside the motion data "
                             f"({lo:g} to {hi:g} s)", "stay within the sampled window")
        t = np.clip(t, lo, hi)
        return self._value(t), self._rate(t), self._acceleration(t)

    def evaluate_named(self, t) -> dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """Like :meth:`evaluate`, keyed by signal name."""
        v, d1, d2 = self.evaluate(t)
        return {name: (v[:, j], d1[:, j], d2[:, j]) for j, name in enumerate(SIGNAL_NAMES)}
