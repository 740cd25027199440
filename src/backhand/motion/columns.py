"""The fourteen prescribed inputs of the angle-driven chain, in one canonical order.

Every array of joint inputs in this package (CSV columns, spline values, chain inputs) uses
the order of :data:`SIGNALS`: thorax centre position, then for each joint the body-321 angles
in the order the rotations are applied (the order of the DIRCOS arguments in the listing).

Angles follow the listing exactly: each is a right-handed rotation about the stated axis. The
anatomical reading of the axes (which way is "flexion") is documented in docs/motion.md.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Signal:
    """One prescribed input: a readable base name, its kind, and the listing's name."""

    name: str
    kind: str  # "length" or "angle"
    listing: str
    description: str


SIGNALS: tuple[Signal, ...] = (
    Signal("thorax_x", "length", "FIXX", "thorax centre PO along N1"),
    Signal("thorax_y", "length", "FIXY", "thorax centre PO along N2"),
    Signal("thorax_z", "length", "FIXZ", "thorax centre PO along N3 (up)"),
    Signal("thorax_yaw", "angle", "ANA3", "INTNA: 1st body-321 rotation, about N3"),
    Signal("thorax_pitch", "angle", "ANA2", "INTNA: 2nd rotation, about the once-rotated axis 2"),
    Signal("thorax_roll", "angle", "ANA1", "INTNA: 3rd rotation, about INTNA1"),
    Signal("shoulder_flexion", "angle", "AAB3", "upper arm B in thorax A: 1st rotation, about A3"),
    Signal("shoulder_horizontal_adduction", "angle", "AAB2", "2nd rotation, about the once-rotated axis 2"),
    Signal("shoulder_external_rotation", "angle", "AAB1", "3rd rotation, about the humeral long axis B1"),
    Signal("elbow_flexion", "angle", "ABC3", "forearm C in B: 1st rotation, about B3 (the lateral axis)"),
    Signal("elbow_adduction", "angle", "ABC2", "2nd rotation, about the rotated axis 2 (carrying angle)"),
    Signal("forearm_supination", "angle", "ABC1", "3rd rotation, about the forearm long axis C1"),
    Signal("wrist_flexion", "angle", "ACD3", "hand D in C: 1st rotation, about C3 (the radial axis)"),
    Signal("wrist_ulnar_deviation", "angle", "ACD2", "2nd rotation, about the rotated axis 2 (= D2)"),
)

SIGNAL_NAMES: tuple[str, ...] = tuple(s.name for s in SIGNALS)
N_SIGNALS = len(SIGNALS)
INDEX = {s.name: i for i, s in enumerate(SIGNALS)}

# Slices into the canonical order, one per joint.
THORAX_POSITION = slice(0, 3)
THORAX_ANGLES = slice(3, 6)
SHOULDER = slice(6, 9)
ELBOW = slice(9, 12)
WRIST = slice(12, 14)

# Accepted unit suffixes and the factor that converts each to SI.
UNITS: dict[str, dict[str, float]] = {
    "length": {"m": 1.0, "mm": 1e-3},
    "angle": {"rad": 1.0, "deg": 3.141592653589793 / 180.0},
    "time": {"s": 1.0, "ms": 1e-3},
}
