"""Maximum voluntary joint torque as a function of joint angle and angular velocity (thesis 4.6).

The nine-parameter function is the seven-parameter torque/angular-velocity function of
Yeadon, King & Wilson (2006) times the angle term of King et al. (2006)::

    T(theta, w) = T_tet(w) * a(w) * max(0, 1 - q (theta - theta_opt)^2)

Tetanic torque, two rectangular hyperbolas meeting at the isometric torque T0 (Eqs. 4.6, 4.7):

    concentric (w >= 0):  T_tet = C / (w_c + w) - T_c,   T_c = T0 w_c / w_max,
                          C = T_c (w_max + w_c); zero at w = w_max and beyond
    eccentric  (w <  0):  T_tet = T_max + E / (w_e - w),  E = -(T_max - T0) w_e,
                          w_e = (T_max - T0) / (k T0) * w_max w_c / (w_max + w_c)

where k = 4.3 is the ratio of eccentric to concentric slope at w = 0 (Yeadon et al. 2006).
Differential activation, rising from a_min (fast eccentric) to full activation (concentric):

    a(w) = a_min + (1 - a_min) / (1 + exp(-(w - w_1) / m))

Parameters per joint movement are Tables 4.10-4.12 (preset ``glynn-2007``). Conventions:
theta is the joint angle; w and T are positive in the direction of the movement named, so
w > 0 is concentric for that movement.

Fitting follows Forrester et al. (2011): dynamometer torques are maxima only if the effort
was maximal, so the noise is one-sided; a weighted root-mean-square difference that counts
data above the surface more heavily puts most of the data beneath it.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields
from pathlib import Path

import numpy as np

from backhand.errors import InputError
from backhand.presets import Schema, Spec, in_file, load

ECCENTRIC_SLOPE_RATIO = 4.3  # Yeadon, King & Wilson (2006)
DEFAULT_PRESET = "glynn-2007"

MOVEMENTS = {
    "wrist": ("flexion", "extension", "radial_deviation", "ulnar_deviation"),
    "elbow": ("flexion", "extension", "pronation", "supination"),
    "shoulder": ("flexion", "extension", "horizontal_abduction", "horizontal_adduction",
                 "internal_rotation", "external_rotation"),
}
OPPOSITE = {"flexion": "extension", "radial_deviation": "ulnar_deviation", "pronation": "supination",
            "horizontal_abduction": "horizontal_adduction", "internal_rotation": "external_rotation"}
OPPOSITE |= {b: a for a, b in OPPOSITE.items()}


@dataclass(frozen=True)
class TorqueParameters:
    """The nine parameters of one joint movement (names as in Tables 4.10-4.12)."""

    t0_nm: float
    tmax_nm: float
    omega_max_rad_s: float
    omega_c_rad_s: float
    a_min: float
    m_rad_s: float
    omega1_rad_s: float
    q_per_rad2: float
    theta_opt_rad: float
    k: float = ECCENTRIC_SLOPE_RATIO

    def check(self, where: str = "strength") -> TorqueParameters:
        if self.tmax_nm < self.t0_nm:
            raise InputError(f"{where}.tmax_nm", f"{self.tmax_nm:g} N m is below t0_nm ({self.t0_nm:g} N m)",
                             "the eccentric asymptote must be at least the isometric torque")
        if self.omega_c_rad_s >= self.omega_max_rad_s:
            raise InputError(f"{where}.omega_c_rad_s", "must be below omega_max_rad_s")
        if not 0 < self.a_min <= 1:
            raise InputError(f"{where}.a_min", f"must lie in (0, 1], got {self.a_min:g}")
        return self


NINE = tuple(f.name for f in fields(TorqueParameters) if f.name != "k")

_KINDS = {"t0_nm": "positive", "tmax_nm": "positive", "omega_max_rad_s": "positive",
          "omega_c_rad_s": "positive", "a_min": "fraction", "m_rad_s": "positive", "omega1_rad_s": "real",
          "q_per_rad2": "nonnegative", "theta_opt_rad": "real"}
# Ranges: generous bounds around Tables 4.10-4.12 (torques up to about 150 N m, velocities up to
# about 30 rad/s) so that a slip of units (degrees for radians) or a lost exponent is refused.
_BOUNDS = {"t0_nm": (0, 2000.0), "tmax_nm": (0, 4000.0), "omega_max_rad_s": (0, 200.0),
           "omega_c_rad_s": (0, 200.0), "a_min": (0, 1.0), "m_rad_s": (0, 100.0), "omega1_rad_s": (-100.0, 100.0),
           "q_per_rad2": (0, 100.0), "theta_opt_rad": (-2 * math.pi, 2 * math.pi)}
SCHEMA = Schema("strength", {f"{joint}.{movement}.{name}": Spec(_KINDS[name]).with_bounds(*_BOUNDS[name])
                             for joint, movements in MOVEMENTS.items() for movement in movements
                             for name in NINE})


def tetanic_torque(p: TorqueParameters, velocity_rad_s):
    """The four-parameter tetanic torque/angular-velocity relation (two hyperbolas)."""
    w = np.asarray(velocity_rad_s, dtype=float)
    t_c = p.t0_nm * p.omega_c_rad_s / p.omega_max_rad_s
    c = t_c * (p.omega_max_rad_s + p.omega_c_rad_s)
    concentric = c / (p.omega_c_rad_s + np.maximum(w, 0.0)) - t_c
    w_e = ((p.tmax_nm - p.t0_nm) / (p.k * p.t0_nm)
           * p.omega_max_rad_s * p.omega_c_rad_s / (p.omega_max_rad_s + p.omega_c_rad_s))
    if w_e > 0:
        eccentric = p.tmax_nm - (p.tmax_nm - p.t0_nm) * w_e / (w_e - np.minimum(w, 0.0))
    else:  # T_max = T0: a flat eccentric branch
        eccentric = np.full_like(w, p.t0_nm)
    return np.where(w >= 0, np.maximum(concentric, 0.0), eccentric)


def activation(p: TorqueParameters, velocity_rad_s):
    """Maximum voluntary activation, a sigmoid in angular velocity from a_min up to 1."""
    w = np.asarray(velocity_rad_s, dtype=float)
    with np.errstate(over="ignore"):  # exp overflowing to inf gives the sigmoid's 0, as it should
        rise = 1.0 / (1.0 + np.exp(-(w - p.omega1_rad_s) / p.m_rad_s))
    return p.a_min + (1 - p.a_min) * rise


def angle_factor(p: TorqueParameters, angle_rad):
    """Fraction of the torque available away from the optimum angle (parabolic, never negative)."""
    theta = np.asarray(angle_rad, dtype=float)
    return np.maximum(0.0, 1 - p.q_per_rad2 * (theta - p.theta_opt_rad) ** 2)


def max_voluntary_torque(p: TorqueParameters, angle_rad, velocity_rad_s):
    """Maximum voluntary torque (N m) at a joint angle and angular velocity; arrays broadcast."""
    return tetanic_torque(p, velocity_rad_s) * activation(p, velocity_rad_s) * angle_factor(p, angle_rad)


def movement_key(joint: str, movement: str) -> tuple[str, str]:
    """Normalised (joint, movement) names; accepts hyphens and spaces, e.g. "radial-deviation"."""
    joint_key = joint.strip().lower()
    if joint_key not in MOVEMENTS:
        raise InputError("--joint", f"unknown joint {joint!r}", f"choose one of {', '.join(MOVEMENTS)}")
    movement_key = movement.strip().lower().replace("-", "_").replace(" ", "_")
    if movement_key not in MOVEMENTS[joint_key]:
        raise InputError("--movement", f"{joint_key} has no movement {movement!r}",
                         f"choose one of {', '.join(MOVEMENTS[joint_key])}")
    return joint_key, movement_key


_READ: dict[int, tuple[object, dict]] = {}  # id(preset) -> (preset, its movements)


def load_strength(name_or_path: str | Path | None = None) -> dict[str, dict[str, TorqueParameters]]:
    """All joint movements of a strength preset, ``{joint: {movement: TorqueParameters}}``."""
    preset = load("strength", name_or_path or DEFAULT_PRESET, SCHEMA)
    # A file's preset is one object per content (parameters.load); its movements are read once
    # (about a millisecond, twice in a torque-driven trial).
    read = _READ.get(id(preset))
    if read is None or read[0] is not preset:
        read = _READ[id(preset)] = (preset, _movements(preset))
    return {joint: dict(movements) for joint, movements in read[1].items()}


def _movements(preset) -> dict[str, dict[str, TorqueParameters]]:
    out: dict[str, dict[str, TorqueParameters]] = {}
    for joint, movements in MOVEMENTS.items():
        for movement in movements:
            values = preset.section(f"{joint}.{movement}")
            try:
                out.setdefault(joint, {})[movement] = TorqueParameters(**values).check(f"{joint}.{movement}")
            except InputError as exc:
                raise in_file(exc, preset.origin) from None
    return out


def torque_parameters(joint: str, movement: str, preset: str | Path | None = None) -> TorqueParameters:
    """One joint movement's parameters, e.g. ``torque_parameters("elbow", "supination")``."""
    joint, movement = movement_key(joint, movement)
    return load_strength(preset)[joint][movement]


# ---------------------------------------------------------------------------------------------
# Fitting to isovelocity dynamometer data

# Internal coordinates of the fit: ratios keep T_max >= T0 and w_c < w_max with box bounds.
FIT_NAMES = ("t0_nm", "tmax_ratio", "omega_max_rad_s", "omega_c_ratio", "a_min", "m_rad_s",
             "omega1_rad_s", "q_per_rad2", "theta_opt_rad")


def _default_bounds(angle: np.ndarray, torque: np.ndarray) -> dict[str, tuple[float, float]]:
    """Ranges that hold every set in Tables 4.10-4.12 (several sit on these limits)."""
    peak = float(np.max(torque))
    return {"t0_nm": (0.3 * peak, 3.0 * peak), "tmax_ratio": (1.1, 1.5), "omega_max_rad_s": (20.0, 40.0),
            "omega_c_ratio": (0.1, 0.5), "a_min": (0.5, 0.999), "m_rad_s": (0.01, 3.0),
            "omega1_rad_s": (-3.0, 3.0), "q_per_rad2": (0.0, 1.0),
            "theta_opt_rad": (float(angle.min()) - 0.5, float(angle.max()) + 0.5)}


def _to_parameters(x: dict[str, float], k: float) -> TorqueParameters:
    return TorqueParameters(
        t0_nm=x["t0_nm"], tmax_nm=x["t0_nm"] * x["tmax_ratio"], omega_max_rad_s=x["omega_max_rad_s"],
        omega_c_rad_s=x["omega_max_rad_s"] * x["omega_c_ratio"], a_min=x["a_min"], m_rad_s=x["m_rad_s"],
        omega1_rad_s=x["omega1_rad_s"], q_per_rad2=x["q_per_rad2"], theta_opt_rad=x["theta_opt_rad"], k=k)


@dataclass(frozen=True)
class TorqueFit:
    """Result of :func:`fit_torque_parameters`."""

    parameters: TorqueParameters
    weighted_rmsd_nm: float
    rmsd_nm: float
    fraction_beneath: float  # share of the data on or below the fitted surface
    above_weight: float

    def as_dict(self) -> dict:
        return {"parameters": asdict(self.parameters), "weighted_rmsd_nm": self.weighted_rmsd_nm,
                "rmsd_nm": self.rmsd_nm, "fraction_beneath": self.fraction_beneath,
                "above_weight": self.above_weight}


def fit_torque_parameters(angle_rad, velocity_rad_s, torque_nm, *, above_weight: float = 10.0,
                          fixed: dict[str, float] | None = None,
                          bounds: dict[str, tuple[float, float]] | None = None,
                          starts: int = 8, seed: int = 0, k: float = ECCENTRIC_SLOPE_RATIO) -> TorqueFit:
    """Fit the nine parameters to dynamometer samples (joint angle, angular velocity, torque).

    The score is a weighted RMS difference: a sample above the surface counts ``above_weight``
    times a sample below it, which leaves most of the data beneath the surface when efforts
    were sub-maximal. Parameters may be held at known values through ``fixed`` and their
    ranges changed through ``bounds``, both keyed by :data:`FIT_NAMES` (``tmax_ratio`` is
    T_max/T0 and ``omega_c_ratio`` is w_c/w_max; an independent estimate of w_max is best
    fixed, since dynamometers do not reach it). The best of ``starts`` least-squares runs from
    seeded random starting points is kept.
    """
    angle = np.asarray(angle_rad, dtype=float).ravel()
    velocity = np.asarray(velocity_rad_s, dtype=float).ravel()
    torque = np.asarray(torque_nm, dtype=float).ravel()
    if not angle.size == velocity.size == torque.size:
        raise InputError("torque_nm", "angle, velocity and torque must have one value per sample")
    if angle.size < len(FIT_NAMES):
        raise InputError("torque_nm", f"{angle.size} samples cannot determine nine parameters")
    if not all(np.all(np.isfinite(a)) for a in (angle, velocity, torque)):
        raise InputError("torque_nm", "contains NaN or infinite values")
    if above_weight < 1:
        raise InputError("above_weight", f"must be at least 1, got {above_weight:g}")

    limits = _default_bounds(angle, torque) | (bounds or {})
    fixed = dict(fixed or {})
    for name in (*limits, *fixed):
        if name not in FIT_NAMES:
            raise InputError(name, "not a fit parameter", f"use one of {', '.join(FIT_NAMES)}")
    free = [name for name in FIT_NAMES if name not in fixed]
    low = np.array([limits[n][0] for n in free])
    high = np.array([limits[n][1] for n in free])
    root_weight = math.sqrt(above_weight)

    def unpack(x: np.ndarray) -> TorqueParameters:
        return _to_parameters(fixed | {n: float(v) for n, v in zip(free, x, strict=True)}, k)

    def residuals(x: np.ndarray) -> np.ndarray:
        difference = torque - max_voluntary_torque(unpack(x), angle, velocity)
        return np.where(difference > 0, root_weight * difference, difference)

    from scipy.optimize import least_squares  # here: the command line reads this module at start-up

    rng = np.random.default_rng(seed)
    best = None
    for start in range(starts):
        share = 0.5 if start == 0 else rng.uniform(0.05, 0.95, size=len(free))
        x0 = low + share * (high - low)
        result = least_squares(residuals, x0, bounds=(low, high), x_scale="jac", max_nfev=2000)
        if best is None or result.cost < best.cost:
            best = result
    parameters = unpack(best.x)
    difference = torque - max_voluntary_torque(parameters, angle, velocity)
    weights = np.where(difference > 0, above_weight, 1.0)
    return TorqueFit(parameters, float(np.sqrt(np.mean(weights * difference**2))),
                     float(np.sqrt(np.mean(difference**2))), float(np.mean(difference <= 1e-9)), above_weight)


# ---------------------------------------------------------------------------------------------
# Checking a simulation against the subject's strength (6.2.5)

def torque_limit_violations(time_s, angle_rad, velocity_rad_s, torque_nm, joint: str, movement: str,
                            opposite: str | None = None, preset: str | Path | None = None,
                            margin_nm: float = 0.0):
    """Samples at which a net joint torque exceeds the subject's maximum voluntary torque.

    Inputs are arrays over time for one joint axis: the joint angle, its angular velocity and
    the net joint torque, signed so that positive is the direction of ``movement`` (e.g.
    elbow ``flexion``). Positive torques are checked against ``movement``'s surface; negative
    torques against the ``opposite`` movement's (default: the natural pair, e.g. extension)
    at the same joint angle and the velocity reversed. A sample is flagged when the torque's
    magnitude exceeds the maximum by more than ``margin_nm``.

    Returns a ``pandas.DataFrame`` of the flagged samples with columns ``time_s``,
    ``movement``, ``angle_rad``, ``velocity_rad_s`` (positive = concentric for that movement),
    ``torque_nm`` (magnitude), ``max_torque_nm`` and ``excess_nm``; empty when none is.
    """
    import pandas as pd

    joint, movement = movement_key(joint, movement)
    opposite = OPPOSITE.get(movement) if opposite is None else movement_key(joint, opposite)[1]
    if opposite not in MOVEMENTS[joint]:
        raise InputError("opposite", f"{joint} {movement} has no opposite movement here", "name one")
    arrays = [np.asarray(a, dtype=float).ravel() for a in (time_s, angle_rad, velocity_rad_s, torque_nm)]
    if len({a.size for a in arrays}) != 1:
        raise InputError("torque_nm", "time, angle, velocity and torque must have one value per sample")
    time, angle, velocity, torque = arrays
    strength = load_strength(preset)[joint]

    frames = []
    for name, sign in ((movement, 1.0), (opposite, -1.0)):
        along = sign * torque > 0
        magnitude = sign * torque[along]
        speed = sign * velocity[along]
        limit = max_voluntary_torque(strength[name], angle[along], speed)
        over = magnitude > limit + margin_nm
        frames.append(pd.DataFrame({"time_s": time[along][over], "movement": name,
                                    "angle_rad": angle[along][over], "velocity_rad_s": speed[over],
                                    "torque_nm": magnitude[over], "max_torque_nm": limit[over],
                                    "excess_nm": magnitude[over] - limit[over]}))
    return pd.concat(frames, ignore_index=True).sort_values("time_s", ignore_index=True)


def torque_ratios(angle_rad, velocity_rad_s, torque_nm, joint: str, movement: str, opposite: str | None = None,
                  strength: dict[str, TorqueParameters] | None = None,
                  capacity: dict[str, np.ndarray] | None = None) -> dict[str, dict[str, np.ndarray]]:
    """Per sample, the net torque as a fraction of the maximum voluntary torque, split by direction.

    Same sign convention as :func:`torque_limit_violations`: ``angle_rad``, ``velocity_rad_s`` and
    ``torque_nm`` are positive in the sense of ``movement``. Returns ``{movement_name: {"mask",
    "ratio", "torque_nm", "max_torque_nm", "velocity_rad_s"}}`` for ``movement`` and its opposite;
    ``mask`` marks the samples whose torque acts in that direction, the other arrays hold those
    samples only. Where the subject can produce no torque at all (angle outside the parabola, or
    concentric faster than w_max) and some is demanded, the ratio is ``inf``.
    ``strength``: one joint's movements (default: the bundled preset's). ``capacity``: movement ->
    its maximum voluntary torque at every sample, where that was computed beforehand (the same
    elementwise function, so the same numbers)."""
    joint, movement = movement_key(joint, movement)
    opposite = OPPOSITE.get(movement) if opposite is None else movement_key(joint, opposite)[1]
    strength = strength if strength is not None else load_strength()[joint]
    angle, velocity, torque = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in
                                                    (angle_rad, velocity_rad_s, torque_nm)))
    out = {}
    for name, sign in ((movement, 1.0), (opposite, -1.0)):
        along = sign * torque > 0
        magnitude = sign * torque[along]
        speed = sign * velocity[along]
        limit = (capacity[name][along] if capacity is not None
                 else max_voluntary_torque(strength[name], angle[along], speed))
        with np.errstate(divide="ignore"):
            ratio = np.where(limit > 0, magnitude / np.where(limit > 0, limit, 1.0), np.inf)
        out[name] = {"mask": along, "ratio": ratio, "torque_nm": magnitude, "max_torque_nm": limit,
                     "velocity_rad_s": speed}
    return out


# ---------------------------------------------------------------------------------------------
# Figure 4.16

def plot_torque_surface(p: TorqueParameters, angle_range_rad: tuple[float, float] | None = None,
                        velocity_range_rad_s: tuple[float, float] | None = None, data=None, ax=None,
                        title: str | None = None):
    """3D surface of maximum voluntary torque over angle and angular velocity, optionally with
    the measured samples ``data = (angle, velocity, torque)`` (Figure 4.16). Returns the figure."""
    import matplotlib.pyplot as plt

    if angle_range_rad is None:
        half_width = 1 / math.sqrt(p.q_per_rad2) if p.q_per_rad2 > 0 else 1.5
        angle_range_rad = (p.theta_opt_rad - min(half_width, 1.5), p.theta_opt_rad + min(half_width, 1.5))
    if velocity_range_rad_s is None:
        velocity_range_rad_s = (-10.0, 15.0)
    angles, velocities = np.meshgrid(np.linspace(*angle_range_rad, 41),
                                     np.linspace(*velocity_range_rad_s, 51))
    torques = max_voluntary_torque(p, angles, velocities)
    if ax is None:
        fig = plt.figure(figsize=(7, 5))
        ax = fig.add_subplot(projection="3d")
    ax.plot_surface(angles, velocities, torques, cmap="viridis", alpha=0.75, linewidth=0)
    if data is not None:
        ax.scatter(*(np.asarray(d, dtype=float) for d in data), color="k", s=4, label="measured")
    ax.set_xlabel("joint angle (rad)")
    ax.set_ylabel("angular velocity (rad/s)")
    ax.set_zlabel("maximum torque (N m)")
    if title:
        ax.set_title(title)
    return ax.figure

