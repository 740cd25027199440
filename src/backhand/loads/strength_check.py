"""The strength check of section 6.2.5: net joint torques against the subject's maximum voluntary
torques (the nine-parameter functions of 4.6, Tables 4.10-4.12).

Sign mapping (docs/motion.md, "Strength check"): the chain's angles and torque columns are
positive in the sense their names say (``elbow_flexion``, ``forearm_supination``,
``wrist_ulnar_deviation``, ...); the strength functions take the joint angle of section 3.4.2,
where flexion, abduction, internal rotation, pronation and radial deviation are positive
(an increase in joint angle), so supination, ulnar deviation, horizontal adduction and external
rotation change sign. Each torque column is paired with the angle whose rotation axis it lies
on when the joint's angles are zero, as the listing reports them (TORB1..3, TORC1, TORC3,
TORD2, TORD3). The shoulder's dynamometer angle origin is not given by the thesis and the
chain's (arm along the thorax-shoulder line, abducted) is not anatomical: shoulder torques are
therefore compared with the strength at the optimum angle, which makes their ratios lower bounds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from backhand.player.strength import TorqueParameters, load_strength, max_voluntary_torque, torque_ratios


@dataclass(frozen=True)
class CheckedAxis:
    """One joint axis of the chain and its strength pair."""

    joint: str
    angle: str  # chain angle (backhand.motion.columns)
    torque: str  # joint-load column
    sign: float  # chain sense -> 3.4.2 positive sense
    positive: str  # the 3.4.2 positive movement (strength preset name)
    negative: str
    at_optimum_angle: bool = False


AXES: tuple[CheckedAxis, ...] = (
    CheckedAxis("elbow", "elbow_flexion", "elbow_torque_flexion_nm", 1.0, "flexion", "extension"),
    CheckedAxis("elbow", "forearm_supination", "elbow_torque_supination_nm", -1.0, "pronation", "supination"),
    CheckedAxis("wrist", "wrist_flexion", "wrist_torque_flexion_nm", 1.0, "flexion", "extension"),
    CheckedAxis("wrist", "wrist_ulnar_deviation", "wrist_torque_ulnar_deviation_nm", -1.0, "radial_deviation",
                "ulnar_deviation"),
    CheckedAxis("shoulder", "shoulder_flexion", "shoulder_torque_flexion_nm", 1.0, "flexion", "extension", True),
    CheckedAxis("shoulder", "shoulder_horizontal_adduction", "shoulder_torque_horizontal_adduction_nm", -1.0,
                "horizontal_abduction", "horizontal_adduction", True),
    CheckedAxis("shoulder", "shoulder_external_rotation", "shoulder_torque_external_rotation_nm", -1.0,
                "internal_rotation", "external_rotation", True),
)


def _finite(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


Capacity = dict[tuple[str, str], np.ndarray]  # (angle, movement) -> maximum voluntary torque per sample


def _axis_motion(axis: CheckedAxis, angles: dict[str, np.ndarray], rates: dict[str, np.ndarray]
                 ) -> tuple[np.ndarray, np.ndarray]:
    """The axis's angle and velocity in 3.4.2's positive sense."""
    return (axis.sign * np.asarray(angles[axis.angle], dtype=float),
            axis.sign * np.asarray(rates[axis.angle], dtype=float))


def _used_angle(axis: CheckedAxis, p: TorqueParameters, angle: np.ndarray) -> np.ndarray:
    return np.full_like(angle, p.theta_opt_rad) if axis.at_optimum_angle else angle


def strength_capacity(angles: dict[str, np.ndarray], rates: dict[str, np.ndarray],
                      strength: dict[str, dict[str, TorqueParameters]],
                      axes: tuple[CheckedAxis, ...] = AXES) -> Capacity:
    """Each checked movement's maximum voluntary torque at every sample, in the sense the movement
    acts (concentric velocity positive); ``strength`` as :func:`load_strength` gives it. It needs the
    motion alone, so a run computes it for the joints it prescribes while its racket is integrated."""
    out = {}
    for axis in axes:
        angle, velocity = _axis_motion(axis, angles, rates)
        for movement, sense in ((axis.positive, 1.0), (axis.negative, -1.0)):
            p = strength[axis.joint][movement]
            out[axis.angle, movement] = max_voluntary_torque(p, _used_angle(axis, p, angle), sense * velocity)
    return out


def strength_check(time_s, angles: dict[str, np.ndarray], rates: dict[str, np.ndarray], loads,
                   preset: str | None = None, capacity: Capacity | None = None) -> tuple[list[dict], list[str]]:
    """Per joint movement, the peak ratio of net torque to maximum voluntary torque.

    ``angles``, ``rates``: chain angle name -> (m,) values (rad, rad/s); ``loads``: a mapping or
    DataFrame with the torque columns, (m,) each. Returns the entries ``{joint, movement,
    peak_ratio, time_ms, torque_nm, max_torque_nm, angle_rad, velocity_rad_s, exceeds,
    angle_basis}`` (the joint angle in 3.4.2's sense, the one the strength tables use; the velocity
    positive when concentric for that movement; ``peak_ratio`` 0 and
    ``time_ms`` null when the torque never acts that way, null when torque is demanded where the
    subject has none) and warnings. ``capacity``: :func:`strength_capacity` of the same motion and
    preset, for some or all of the axes, where it was computed beforehand."""
    time = np.asarray(time_s, dtype=float)
    strength = load_strength(preset)
    given = capacity or {}
    missing = tuple(axis for axis in AXES if (axis.angle, axis.positive) not in given)
    capacity = given | strength_capacity(angles, rates, strength, missing)
    entries, warnings = [], []
    for axis in AXES:
        angle, velocity = _axis_motion(axis, angles, rates)
        torque = axis.sign * np.asarray(loads[axis.torque], dtype=float)
        joint_strength = strength[axis.joint]
        both = torque_ratios(angle, velocity, torque, axis.joint, axis.positive, axis.negative, joint_strength,
                             {m: capacity[axis.angle, m] for m in (axis.positive, axis.negative)})
        for movement in (axis.positive, axis.negative):
            used_angle = _used_angle(axis, joint_strength[movement], angle)
            parts = both[movement]
            entry = {"joint": axis.joint, "movement": movement, "peak_ratio": 0.0, "time_ms": None,
                     "torque_nm": 0.0, "max_torque_nm": None, "angle_rad": None, "velocity_rad_s": None,
                     "exceeds": False,
                     "angle_basis": "optimum angle (shoulder angle origin unknown): ratio is a lower bound"
                     if axis.at_optimum_angle else "joint angle"}
            if parts["ratio"].size:
                k = int(np.argmax(parts["ratio"]))
                at = np.flatnonzero(parts["mask"])[k]
                ratio = float(parts["ratio"][k])
                entry.update({"peak_ratio": _finite(ratio), "time_ms": float(time[at] * 1e3),
                              "torque_nm": float(parts["torque_nm"][k]),
                              "max_torque_nm": float(parts["max_torque_nm"][k]),
                              "angle_rad": float(used_angle[at]),
                              "velocity_rad_s": float(parts["velocity_rad_s"][k]), "exceeds": ratio > 1.0})
                if not math.isfinite(ratio):
                    warnings.append(f"{axis.joint} {movement.replace('_', ' ')}: torque demanded at "
                                    f"{entry['time_ms']:.1f} ms where the strength function gives none "
                                    "(angle outside its range or faster than w_max): peak_ratio is null")
            entries.append(entry)
    return entries, warnings


def demand_ratios(angles: dict[str, np.ndarray], rates: dict[str, np.ndarray], loads,
                  strength: dict[str, dict[str, TorqueParameters]], floor_nm: float = 1.0,
                  cap: float = 10.0) -> dict[str, np.ndarray]:
    """Per axis of :data:`AXES` (keyed by torque column), the net torque at each sample as a
    fraction of the maximum voluntary torque in the direction it acts: a smooth, finite measure
    for optimisers. The maximum is floored at ``floor_nm`` (where the subject has none the
    ratio is large, not infinite) and the ratio capped at ``cap``."""
    capacity, out = strength_capacity(angles, rates, strength), {}
    for axis in AXES:
        torque = axis.sign * np.asarray(loads[axis.torque], dtype=float)
        limit = np.where(torque >= 0, capacity[axis.angle, axis.positive], capacity[axis.angle, axis.negative])
        out[axis.torque] = np.minimum(np.abs(torque) / np.maximum(limit, floor_nm), cap)
    return out
