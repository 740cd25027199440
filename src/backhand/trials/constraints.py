"""What the thesis says about its trials' motion, as weighted constraints on a reconstruction.

The reconstruction (:mod:`backhand.trials.reconstruct`) meets the impact conditions exactly and
is otherwise drawn towards literature priors. These are the statements about posture and
capability it must respect as well; each one is a one-sided penalty: zero when the statement
holds, growing by one unit per ``tolerance`` beyond its limit (the least-squares weight is
1 / tolerance). None of them looks at the thesis's output tables (6.1, 6.4 to 6.13).

=========================  ===========================================  =========================
constraint                 statement                                    source
=========================  ===========================================  =========================
racket_forearm_in_line     long axes of racket and forearm within       6.3.4; the time of the
                           ``in_line_max_rad`` at ``in_line_time_s``    peak torques, 6.2.5
within_capability          swing torques (racket held rigidly, no      6.2.5 (Tables 4.10-4.12)
                           ball) at most the subject's maximum
                           voluntary torques over -10..+50 ms
low_before_impact          swing torques at most ``low_ratio_max`` of   6.2.5 ("net joint torques
                           the maximum over the 10 ms before impact     were low just prior")
wrist_extending            wrist flexion rate <= 0 over the 30 ms       2.2.7 (Knudson 2004;
                           before impact                                Blackwell & Cole 1994)
wrist_flexes_after         wrist more flexed 20 ms after impact than    2.2.7 (Knudson 2004)
                           at impact
range_of_motion            wrist and elbow angles within typical        assumed anatomical limits
                           active ranges over the whole history
=========================  ===========================================  =========================
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from backhand.motion.columns import INDEX

DEG = math.pi / 180.0


@dataclass(frozen=True)
class Constraints:
    """Limits and tolerances of the statements (angles in rad, times in s)."""

    in_line_max_rad: float = 25 * DEG  # "almost in line": our reading, a quarter of the 90 deg of a cocked wrist
    in_line_time_s: float = 0.007  # 6.2.5: the torques peak about 7 ms after impact
    in_line_tolerance_rad: float = 1 * DEG
    capability_ratio_max: float = 1.0
    capability_window_s: tuple[float, float] = (-0.010, 0.050)
    capability_tolerance: float = 0.05
    low_ratio_max: float = 0.5  # "low": our reading, half the maximum
    low_window_s: tuple[float, float] = (-0.010, 0.0)
    low_tolerance: float = 0.1
    wrist_extending_window_s: tuple[float, float] = (-0.030, 0.0)
    wrist_extending_tolerance_rad_s: float = 0.5
    wrist_flexes_after_s: float = 0.020
    wrist_flexes_tolerance_rad: float = 1 * DEG
    # Typical active ranges of motion (assumed): (lowest, highest) of each chain angle.
    range_of_motion_rad: tuple[tuple[str, float, float], ...] = (
        ("wrist_flexion", -70 * DEG, 80 * DEG),
        ("wrist_ulnar_deviation", -25 * DEG, 35 * DEG),
        ("elbow_flexion", -5 * DEG, 145 * DEG),
    )
    range_of_motion_tolerance_rad: float = 1 * DEG
    sample_s: float = 0.002  # constraint samples, the motion files' 500 Hz

    def grid(self) -> np.ndarray:
        """The times at which the constraints are evaluated: the capability window and the 30 ms
        before impact, every ``sample_s``, then every 20 ms out to +-0.1 s for the ranges of motion."""
        lo = min(self.capability_window_s[0], self.wrist_extending_window_s[0])
        hi = max(self.capability_window_s[1], self.wrist_flexes_after_s)
        fine = np.arange(round(lo / self.sample_s), round(hi / self.sample_s) + 1) * self.sample_s
        coarse = np.arange(-5, 6) * 0.02
        return np.unique(np.round(np.concatenate([fine, coarse, [self.in_line_time_s]]), 9))


def _excess(value, limit, tolerance):
    return np.maximum(np.asarray(value, dtype=float) - limit, 0.0) / tolerance


def in_line_angle(state, grip: np.ndarray) -> np.ndarray:
    """Angle between the racket's long axis (E3, rigid in the hand) and the forearm's (C1), (m,)."""
    racket_axis = np.einsum("kij,j->ki", state.bodies["hand"].rotation, grip[:, 2])
    forearm_axis = state.bodies["forearm"].rotation[:, :, 0]
    return np.arccos(np.clip(np.einsum("ki,ki->k", racket_axis, forearm_axis), -1.0, 1.0))


@dataclass(frozen=True)
class Evaluation:
    """The statements on one candidate motion: penalties (one-sided, in tolerances) and the
    measured quantities behind them."""

    penalties: dict[str, np.ndarray]
    measured: dict[str, float]

    def vector(self) -> np.ndarray:
        return np.concatenate([np.ravel(v) for v in self.penalties.values()])

    def worst(self) -> dict[str, float]:
        """Per constraint, the largest excess beyond its limit, in tolerances (0 when it holds)."""
        return {name: float(np.max(v, initial=0.0)) for name, v in self.penalties.items()}


def evaluate(c: Constraints, time_s, values, rates, in_line_rad, ratios: dict[str, np.ndarray],
             ratio_time_s) -> Evaluation:
    """The statements on a motion sampled at ``time_s``: values and rates (m, 14), the racket-forearm
    angle (m,) (:func:`in_line_angle`) and the swing's strength ratios per torque column at
    ``ratio_time_s``."""
    t = np.asarray(time_s)
    angle = float(in_line_rad[int(np.argmin(np.abs(t - c.in_line_time_s)))])
    rt = np.asarray(ratio_time_s)
    all_ratios = np.array(list(ratios.values()))
    ratio = all_ratios.max(axis=0)  # worst axis at each sample
    capable = (rt >= c.capability_window_s[0] - 1e-12) & (rt <= c.capability_window_s[1] + 1e-12)
    low = (rt >= c.low_window_s[0] - 1e-12) & (rt <= c.low_window_s[1] + 1e-12)
    k = INDEX["wrist_flexion"]
    extending = (t >= c.wrist_extending_window_s[0] - 1e-12) & (t < c.wrist_extending_window_s[1] - 1e-12)
    impact, after = int(np.argmin(np.abs(t))), int(np.argmin(np.abs(t - c.wrist_flexes_after_s)))
    flexed = values[after, k] - values[impact, k]
    rom = []
    for name, lowest, highest in c.range_of_motion_rad:
        q = values[:, INDEX[name]]
        rom += [_excess(lowest - q, 0.0, c.range_of_motion_tolerance_rad),
                _excess(q - highest, 0.0, c.range_of_motion_tolerance_rad)]
    penalties = {
        "racket_forearm_in_line": _excess([angle], c.in_line_max_rad, c.in_line_tolerance_rad),
        "within_capability": _excess(all_ratios[:, capable].ravel(), c.capability_ratio_max, c.capability_tolerance),
        "low_before_impact": _excess(all_ratios[:, low].ravel(), c.low_ratio_max, c.low_tolerance),
        "wrist_extending": _excess(rates[extending, k], 0.0, c.wrist_extending_tolerance_rad_s),
        "wrist_flexes_after": _excess([-flexed], 0.0, c.wrist_flexes_tolerance_rad),
        "range_of_motion": np.concatenate(rom),
    }
    measured = {
        "racket_forearm_angle_deg": angle / DEG,
        "swing_strength_ratio_max": float(ratio[capable].max()),
        "swing_strength_ratio_before_impact_max": float(ratio[low].max()),
        "wrist_flexion_rate_before_impact_max_rad_s": float(rates[extending, k].max()),
        "wrist_flexion_after_impact_deg": float(flexed / DEG),
    }
    return Evaluation(penalties, measured)
