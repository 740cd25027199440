"""A trial's swing with a changed technique: quintic perturbations of chosen joints that meet a
given angle and rate at impact, the racket's state at impact kept by the other joints, and the
swing's strength just before impact checked against the player's.

Each perturbed joint gets ``delta(t)``: a quintic on ``[-T, 0]`` rising from rest (value, rate and
acceleration zero) to the change ``(angle, rate)`` at impact with zero acceleration, and its mirror
on ``[0, T]`` back to rest; so the perturbed motion keeps the swing's value, rate and acceleration
continuous, and the trial's own motion outside ``|t| < T``. The racket's state at impact (the
hand's orientation, the impact point's velocity and the hand's angular velocity: the racket is
rigid in the hand then; not where in space it is, which the impact, computed in the racket's
frame, does not see) is kept by changing the other joints' angles and rates at impact the least
(a Newton solve on the chain's kinematics), each through the same quintic, so that the ball meets
the same racket moving the same way: what changes is how the arm holds and moves it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from backhand.errors import InputError
from backhand.motion.chain import ChainParameters, chain_state
from backhand.motion.columns import INDEX, SIGNAL_NAMES

BLEND_S = 0.1  # T: the perturbation's reach either side of impact, at most (the bundled motions span 0.1 s)
# The joints that keep the racket's state: every angle but the thorax's position and the elbow's
# carrying angle (a bony limit, not a movement).
KEEPERS = tuple(name for name in SIGNAL_NAMES if name not in ("thorax_x", "thorax_y", "thorax_z", "elbow_adduction"))
TOLERANCES = {"orientation_rad": 1e-4, "velocity_m_s": 1e-3, "angular_velocity_rad_s": 1e-3}


def quintic(t, reach_s: float, angle: float, rate: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The perturbation, its rate and acceleration at ``t``: ``(angle, rate, 0)`` at 0, rest at
    ``|t| >= reach_s``."""
    t = np.asarray(t, dtype=float)
    s = np.clip(np.abs(t) / reach_s, 0.0, 1.0)  # 0 at impact, 1 at rest
    side = np.where(t < 0, -1.0, 1.0)  # the mirror flips the rate's contribution
    # Basis on s in [0, 1] with value/slope/curvature (1,0,0) or (0,1,0) at 0 and (0,0,0) at 1.
    h0 = 1 - 10 * s ** 3 + 15 * s ** 4 - 6 * s ** 5
    h1 = s - 6 * s ** 3 + 8 * s ** 4 - 3 * s ** 5
    d_h0 = (-30 * s ** 2 + 60 * s ** 3 - 30 * s ** 4) / reach_s
    d_h1 = (1 - 18 * s ** 2 + 32 * s ** 3 - 15 * s ** 4) / reach_s
    dd_h0 = (-60 * s + 180 * s ** 2 - 120 * s ** 3) / reach_s ** 2
    dd_h1 = (-36 * s + 96 * s ** 2 - 60 * s ** 3) / reach_s ** 2
    # In t: s = |t| / T, so d/dt = side d/ds / T; the rate term's basis is h1 scaled by T, its sign
    # by side so that the slope at 0 is ``rate`` from either side.
    value = angle * h0 + rate * reach_s * side * h1
    slope = side * (angle * d_h0 + rate * reach_s * side * d_h1)
    curve = angle * dd_h0 + rate * reach_s * side * dd_h1
    return value, slope, curve


@dataclass(frozen=True)
class PerturbedMotion:
    """A joint-angle history plus per-signal quintic changes ``{signal: (angle, rate)}`` at impact;
    otherwise the base history, read through (``time_s``, ``metadata``, ...)."""

    base: object
    changes: dict = field(default_factory=dict)
    reach_s: float = BLEND_S

    def __getattr__(self, name):
        return getattr(self.base, name)

    def evaluate(self, t):
        values, rates, accelerations = (x.copy() for x in self.base.evaluate(t))
        tt = np.atleast_1d(np.asarray(t, dtype=float))
        for name, (angle, rate) in self.changes.items():
            dv, dr, da = quintic(tt, self.reach_s, angle, rate)
            j = INDEX[name]
            values[:, j] += dv
            rates[:, j] += dr
            accelerations[:, j] += da
        return values, rates, accelerations

    def evaluate_named(self, t):
        v, d1, d2 = self.evaluate(t)
        return {name: (v[:, j], d1[:, j], d2[:, j]) for j, name in enumerate(SIGNAL_NAMES)}


def reach_s(motion) -> float:
    """The perturbation's reach in this motion: :data:`BLEND_S`, or less where the data end sooner."""
    lo, hi = motion.time_range
    return min(BLEND_S, -lo, hi)


def racket_state(values: np.ndarray, rates: np.ndarray, params: ChainParameters, offset: np.ndarray) -> np.ndarray:
    """Rows of (hand rotation as 9, impact point position 3, its velocity 3, hand angular velocity 3)."""
    n = len(values)
    state = chain_state(np.zeros(n), values, rates, np.zeros_like(values), params)
    hand = state.bodies["hand"]
    point = hand.point(offset)
    return np.concatenate([hand.rotation.reshape(n, 9), point.position, point.velocity, hand.angular_velocity],
                          axis=1)


def _residual(state: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Orientation (the rotation vector of target^T R, 3), position, velocity, angular velocity."""
    r, r0 = state[:, :9].reshape(-1, 3, 3), target[:9].reshape(3, 3)
    relative = np.einsum("ji,njk->nik", r0, r)
    skew = 0.5 * np.stack([relative[:, 2, 1] - relative[:, 1, 2], relative[:, 0, 2] - relative[:, 2, 0],
                           relative[:, 1, 0] - relative[:, 0, 1]], axis=1)
    return np.concatenate([skew, state[:, 9:] - target[9:]], axis=1)


def keep_racket(values: np.ndarray, rates: np.ndarray, fixed: set[str], params: ChainParameters,
                offset: np.ndarray, target: np.ndarray, iterations: int = 8) -> tuple[np.ndarray, np.ndarray, dict]:
    """The angles and rates at impact, changed the least on the joints not ``fixed``, whose racket
    state is ``target``. Angles first (the orientation, 3 equations: where in space the racket meets
    the ball does not matter to the impact, which is computed in the racket's frame), then rates
    (the impact point's velocity and the hand's angular velocity, 6 equations, linear in the rates)."""
    free = [INDEX[n] for n in KEEPERS if n not in fixed]
    values, rates = values.copy(), rates.copy()
    h = 1e-6
    for part, unknown in (("pose", values), ("speed", rates)):
        rows = slice(0, 3) if part == "pose" else slice(6, 12)
        for _ in range(iterations):
            trial_values = np.repeat(values[None], len(free) + 1, axis=0)
            trial_rates = np.repeat(rates[None], len(free) + 1, axis=0)
            moved = trial_values if part == "pose" else trial_rates
            for k, j in enumerate(free):
                moved[k + 1, j] += h
            residual = _residual(racket_state(trial_values, trial_rates, params, offset), target)[:, rows]
            if np.abs(residual[0]).max() < 1e-10:
                break
            jacobian = (residual[1:] - residual[0]).T / h
            step = np.linalg.lstsq(jacobian, -residual[0], rcond=None)[0]  # the least-norm change
            unknown[free] += step
    final = _residual(racket_state(values[None], rates[None], params, offset), target)[0]
    misses = {"orientation_rad": float(np.abs(final[:3]).max()), "moved_m": float(np.abs(final[3:6]).max()),
              "velocity_m_s": float(np.abs(final[6:9]).max()),
              "angular_velocity_rad_s": float(np.abs(final[9:12]).max())}
    return values, rates, misses


def compensated_changes(motion, changes: dict[str, tuple[float, float]], params: ChainParameters,
                        offset: np.ndarray, keep: bool = True) -> tuple[dict[str, tuple[float, float]], dict]:
    """The joints' changes at impact: the asked ones, and (with ``keep``) the others' that keep the
    racket's state; with what the kept state misses by."""
    values, rates, _ = motion.evaluate([0.0])
    values, rates = values[0], rates[0]
    target = racket_state(values[None], rates[None], params, offset)[0]
    asked_values, asked_rates = values.copy(), rates.copy()
    for name, (angle, rate) in changes.items():
        asked_values[INDEX[name]] += angle
        asked_rates[INDEX[name]] += rate
    if not keep or not changes:
        return dict(changes), {}
    kept_values, kept_rates, misses = keep_racket(asked_values, asked_rates, set(changes), params, offset, target)
    for key, tolerance in TOLERANCES.items():
        if misses[key] > tolerance:
            raise InputError("technique", f"the racket's state at impact cannot be kept ({key} off by "
                             f"{misses[key]:.3g}, more than {tolerance:g})", "give a smaller change")
    out = {}
    for j, name in enumerate(SIGNAL_NAMES):
        d_angle, d_rate = kept_values[j] - values[j], kept_rates[j] - rates[j]
        if abs(d_angle) > 0 or abs(d_rate) > 0:
            out[name] = (float(d_angle), float(d_rate))
    return out, misses


def pre_impact_margins(motion, params: ChainParameters, racket: str, strength_preset=None) -> dict[str, float]:
    """Per joint torque, the largest fraction of the player's maximum voluntary torque the swing
    asks just before impact (the racket held rigidly: :mod:`backhand.loads.held_racket`), over the
    part of the capability window before impact in which the reconstruction holds every bundled
    swing to the player's strength (:class:`backhand.trials.constraints.Constraints`, -10 to 0 ms;
    earlier, the reconstructed swings themselves ask up to four times it), every 0.5 ms."""
    from backhand.loads.chain_loads import joint_loads
    from backhand.loads.held_racket import held_racket_loads, rigid_racket
    from backhand.loads.strength_check import AXES, demand_ratios
    from backhand.player.strength import load_strength
    from backhand.trials.constraints import Constraints
    from backhand.trials.reconstruct import GRIP_ORIENTATION_RAD, racket_geometry

    lo = max(Constraints().capability_window_s[0], motion.time_range[0])
    grid = np.linspace(lo, 0.0, int(round(-lo / 0.0005)) + 1)
    values, rates, accelerations = motion.evaluate(grid)
    state = chain_state(grid, values, rates, accelerations, params)
    held = rigid_racket(racket, racket_geometry(racket).handle_to_centre_m)
    loads = joint_loads(state, params, held_racket_loads(state, held, GRIP_ORIENTATION_RAD, params))
    ratios = demand_ratios({n: values[:, i] for n, i in INDEX.items()}, {n: rates[:, i] for n, i in INDEX.items()},
                           {a.torque: loads[a.torque].to_numpy() for a in AXES}, load_strength(strength_preset),
                           cap=math.inf)
    return {column: float(np.max(r)) for column, r in ratios.items()}


def check_strength(margins: dict[str, float], baseline: dict[str, float], tolerance: float = 1e-6) -> None:
    """Refuse a swing that asks more than the player's strength before impact at a joint where the
    trial's own swing did not: the joint and by how much."""
    for column, ratio in margins.items():
        limit = max(1.0, baseline.get(column, 0.0))
        if ratio > limit + tolerance:
            raise InputError("technique", f"the swing before impact needs {ratio:.2f} of the player's strength in "
                             f"{column.removesuffix('_nm').replace('_', ' ')} (at most {limit:.2f})",
                             "give a smaller change, or a stronger player (--subject)")

