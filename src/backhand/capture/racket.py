"""The racket from six frame markers: its frame, its orientation in the hand, the grip point and,
with a ball marker, the impact point on the stringbed (Appendix 2's "Tennis Racket" segment).

Marker placement (docs/motion-capture.md, figure): four on the head, symmetric about the
geometric stringbed centre, seen from the face that meets the ball with the tip up,
RKT1 at 11 o'clock, RKT2 at 1, RKT3 at 5, RKT4 at 7 (Appendix 2's TRHDA..TRHDD); two on the
handle's axis, RKT5 where the handle meets the throat and RKT6 on the butt (TRHNA, TRHNB).
"""

from __future__ import annotations

import numpy as np

from backhand.capture.geometry import segment, unit
from backhand.capture.marker_model import replace4
from backhand.components.face import LISTING_PARTICLE, layout
from backhand.errors import InputError
from backhand.motion import rotations
from backhand.presets.racket import load_racket

RACKET_MARKERS = ("RKT1", "RKT2", "RKT3", "RKT4", "RKT5", "RKT6")
APPENDIX_NAMES = dict(zip(("TRHDA", "TRHDB", "TRHDC", "TRHDD", "TRHNA", "TRHNB"), RACKET_MARKERS, strict=True))
BALL_MARKERS = ("BALL", "Ball", "ball")


def canonical(positions: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Accept Appendix 2's racket names as aliases of RKT1..RKT6."""
    out = dict(positions)
    for old, new in APPENDIX_NAMES.items():
        if old in out and new not in out:
            out[new] = out.pop(old)
    return out


def has_racket(positions) -> bool:
    return all(k in positions for k in RACKET_MARKERS)


def racket_frame(positions: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """(stringbed centre MidHead (n, 3), rotation (n, 3, 3)) with the listing's handle axes: E1 across
    the face from the RKT2/RKT3 side to the RKT1/RKT4 side, E2 the face normal, E3 butt to tip."""
    absent = [k for k in RACKET_MARKERS if k not in positions]
    if absent:
        raise InputError(absent[0], "racket marker missing",
                         f"label the six racket markers {', '.join(RACKET_MARKERS)}")
    a, b, c, d = replace4(*(positions[k] for k in RACKET_MARKERS[:4]))
    mid1, mid2 = (b + c) / 2, (a + d) / 2
    centre = (mid1 + mid2) / 2
    tennis = segment(mid1 - mid2, mid1 - a, "yxz")  # TennisRacket = [MidHead, Mid1-Mid2, Mid1-TRHDA, yxz]
    # x runs tip to throat, y from the RKT1/RKT4 side to the RKT2/RKT3 side, z the face normal.
    e = np.stack([-tennis[:, :, 1], tennis[:, :, 2], -tennis[:, :, 0]], axis=-1)
    return centre, e


def orientation_in_hand(hand: np.ndarray, racket: np.ndarray, frames=None) -> np.ndarray:
    """Mean body-321 angles (rad) from hand D to the racket's handle frame: the listing's
    CONST20..22 (racket_in_hand.orientation_rad of a trial file)."""
    rel = np.einsum("kji,kjl->kil", hand, racket)
    if frames is not None:
        rel = rel[frames]
    rel = rel[np.all(np.isfinite(rel), axis=(1, 2))]
    if not len(rel):
        raise InputError("RKT1", "no frame has both the hand and the racket", "check the racket markers")
    u, _, vt = np.linalg.svd(rel.mean(axis=0))  # the rotation nearest the mean
    return rotations.angles(u @ np.diag([1, 1, np.linalg.det(u @ vt)]) @ vt)


def grip_point(positions: dict[str, np.ndarray], hand_point: np.ndarray) -> np.ndarray:
    """Distance (m) from the butt RKT6 along the handle axis to the foot of the hand point RHND:
    where the hand holds the racket (the handle point of the grip springs)."""
    axis = unit(positions["RKT5"] - positions["RKT6"])
    return np.sum((hand_point - positions["RKT6"]) * axis, axis=-1)


def impact_offset(centre: np.ndarray, racket: np.ndarray, ball: np.ndarray) -> np.ndarray:
    """The ball centre in the racket frame from the stringbed centre, (n, 3): E1 across, E2 along
    the normal, E3 along the racket."""
    return np.einsum("kji,kj->ki", racket, ball - centre)


def nearest_node(offset_m, racket_name: str) -> str:
    """The string node 'R,C' nearest the ball's (across, along) offset from the stringbed centre."""
    geometry = {k.removeprefix("stringbed.geometry."): v for k, v in load_racket(racket_name).values.items()
                if k.startswith("stringbed.geometry.")}
    pos = layout(geometry)
    cx, cz = pos[LISTING_PARTICLE[(0, 0)]]
    across, along = float(offset_m[0]), float(offset_m[2])
    best = min(LISTING_PARTICLE.items(),
               key=lambda kv: (pos[kv[1]][0] - cx - across) ** 2 + (pos[kv[1]][1] - cz - along) ** 2)
    return f"{best[0][0]},{best[0][1]}"


# s before impact over which the in-hand speeds are fitted: at 500 Hz and 0.5 mm marker noise a
# 10 ms fit leaves about 2.6 rad/s of noise in the angle rates, 30 ms well under 1 rad/s.
IN_HAND_FIT_S = 0.030


def listing_speeds(time_s: np.ndarray, index: int, hand: np.ndarray, hand_point: np.ndarray,
                   positions: dict[str, np.ndarray], racket: np.ndarray, before_s: float = IN_HAND_FIT_S):
    """The racket's speeds in the hand just before impact, as the listing's U17..U22 (a trial file's
    ``racket_in_hand`` speeds, backhand.motion.racket_in_hand): the rates of the handle point's
    measure numbers from the hand point in handle axes, and of the handle's body-321 angles in the
    hand, each the slope of a straight line through the frames of the last ``before_s`` up to the
    impact frame. The hand point is the marker model's RHND and the handle point the foot of it on
    the handle axis (the listing's P9 and PRDO are points of the same two bodies; the estimate takes
    the racket's turning about a point a few centimetres away as a slip). None when fewer than two
    frames are usable."""
    frames = np.flatnonzero((time_s >= time_s[index] - before_s - 1e-9) & (np.arange(len(time_s)) <= index))
    axis = unit(positions["RKT5"] - positions["RKT6"])
    distance = grip_point(positions, hand_point)
    rel = np.einsum("kji,kjl->kil", hand, racket)
    ok = [k for k in frames
          if np.isfinite(rel[k]).all() and np.isfinite(distance[k]) and np.isfinite(hand_point[k]).all()]
    if len(ok) < 2:
        return None
    ok = np.array(ok)
    handle = positions["RKT6"][ok] + float(np.median(distance[ok])) * axis[ok]
    measure = np.einsum("kji,kj->ki", racket[ok], handle - hand_point[ok])
    angles = np.unwrap(rotations.angles(rel[ok]), axis=0)
    t = time_s[ok] - time_s[index]
    slope = lambda y: np.polyfit(t, y, 1)[0]  # noqa: E731
    return ([round(float(slope(measure[:, i])), 4) for i in range(3)],
            [round(float(slope(angles[:, i])), 4) for i in range(3)])
