"""The upper-body part of the thesis's Vicon model ``tennisgollum.mod`` (Glynn 2007, Appendix 2).

Markers in, joint centres, segment frames and the chain's 14 inputs out. Ported (Appendix 2 names
in brackets): the ``REPLACE4`` macro for the thorax cluster; the thorax segment (TRX0, UThorax,
LThorax, FThorax, BThorax); the shoulder joint centre (RSJC from RSHO, ``ISHO*{0,0,0.2}`` and
``$LateralShoulderOffset``); the elbow (``ElbowOS``, the temporary RHumerus and
``REJC = CHORD(...)``); the wrist (RWRI from the wrist bar, ``RWJC = RWRI + $WristThickness/2
1(RRadius)``); the hand (``HandOS``, ``RHND = CHORD(...)``); the segments Jono, RHumerus,
RRadius, RHand. Left out: pelvis, legs, feet, head, clavicles and the left side (the chain has
none of them), and the commented-out alternatives of the appendix.

The chain's frames are these segments with their axes relabelled (docs/motion.md, "Angle
conventions"): INTNA is Jono axis for axis; A is Jono's (z, x, y); for the limbs, whose Appendix 2
x axis points from the joint centre to the elbow marker (humerus) or to the thumb-side wrist marker
(radius, hand), the chain's (1, 2, 3) are (z, -x, -y) for the humerus, whose elbow marker sits
behind the elbow (olecranon), and (z, -y, x) for the radius and hand. The joint angles are then
the body-321 angles between consecutive frames, exactly the listing's DIRCOS.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np

from backhand.capture.geometry import chord, missing, segment, to_global, to_local, unit
from backhand.errors import InputError
from backhand.motion import rotations
from backhand.motion.columns import N_SIGNALS

THORAX_CLUSTER = ("C7", "T10", "CLAV", "STRN")
ARM_MARKERS = ("RSHO", "RELB", "RWRA", "RWRB", "RFIN")
REQUIRED = THORAX_CLUSTER + ARM_MARKERS
# Read when present, not needed by the active code of Appendix 2 (RWRI is recomputed from the wrist
# bar, RWRE only feeds a commented-out alternative; RUPA and RFRA are tracking markers).
OPTIONAL = ("RWRI", "RWRE", "RUPA", "RFRA")
SHOULDER_DROP_M = 0.3 * 0.2  # ISHO*{0,0,0.2} with ISHO = 300 mm: RSJC sits 60 mm down the thorax
SHOULDER_OFFSET_M = 0.049  # 4.3.3: the Vicon upper arm is 49 mm longer than the inertia model's


@dataclass(frozen=True)
class SubjectMarkers:
    """Subject parameters of the marker model, metres (Appendix 2 ``$`` names in comments)."""

    marker_diameter_m: float = 0.025  # $MarkerDiameter: 25 mm markers (4.2.2)
    elbow_width_m: float = 0.084  # $ElbowWidth: right elbow perimeter 265 mm / pi (Appendix 5)
    wrist_thickness_m: float = 0.045  # $WristThickness: ellipse with perimeter 171, width 64 mm (App. 5)
    hand_thickness_m: float = 0.025  # $HandThickness: assumed, not in the thesis
    lateral_shoulder_offset_m: float = 0.0  # $LateralShoulderOffset: not given in the thesis
    shoulder_offset_m: float = SHOULDER_OFFSET_M  # 4.3.3

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            if not isinstance(value, int | float) or not math.isfinite(value):
                raise InputError(f"subject.{f.name}", f"must be a finite number, got {value!r}")
            if f.name != "lateral_shoulder_offset_m" and value < 0:
                raise InputError(f"subject.{f.name}", f"must not be negative, got {value:g}")

    @property
    def elbow_offset_m(self) -> float:  # ElbowOS
        return (self.marker_diameter_m + self.elbow_width_m) / 2

    @property
    def hand_offset_m(self) -> float:  # HandOS
        return (self.marker_diameter_m + self.hand_thickness_m) / 2


def load_subject(path: str | Path | None) -> SubjectMarkers:
    """A subject file: TOML with a ``[marker_model]`` table of values in mm (``marker_diameter_mm``,
    ``elbow_width_mm``, ``wrist_thickness_mm``, ``hand_thickness_mm``, ``lateral_shoulder_offset_mm``,
    ``shoulder_offset_mm``); missing keys keep their defaults."""
    if path is None:
        return SubjectMarkers()
    path = Path(path)
    if not path.is_file():
        raise InputError("--subject", f"file {str(path)!r} does not exist")
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise InputError("--subject", f"{path}: not a TOML file ({exc})") from None
    table = data.get("marker_model", {})
    known = {f.name.removesuffix("_m") + "_mm": f.name for f in fields(SubjectMarkers)}
    values = {}
    for key, value in table.items():
        if key not in known:
            raise InputError(f"marker_model.{key}", f"unknown key in {path}", f"use one of {', '.join(known)}")
        if not isinstance(value, int | float):
            raise InputError(f"marker_model.{key}", f"must be a number (mm), got {value!r}")
        values[known[key]] = value / 1000.0
    return SubjectMarkers(**values)


def replace4(p1, p2, p3, p4):
    """Appendix 2's ``REPLACE4``: each of four markers fixed in one segment is rebuilt, where it is
    missing, from its mean position in the frame of the other three (``Average(p1/s234)*s234``)."""
    pts = [np.array(p, dtype=float) for p in (p1, p2, p3, p4)]
    out = [p.copy() for p in pts]
    for i in range(4):
        a, b, c = (pts[(i + k) % 4] for k in (1, 2, 3))  # p2, p3, p4 for p1; p3, p4, p1 for p2; ...
        origin, rotation = b, segment(a - b, b - c, "xyz")  # s234 = [p3, p2-p3, p3-p4]
        local = to_local(pts[i], origin, rotation)
        ok = ~missing(local)
        gap = missing(pts[i])
        if not gap.any():
            continue
        if not ok.any():
            raise InputError("markers", "a four-marker cluster has no frame with all four markers",
                             "label the cluster in at least one frame")
        rebuilt = to_global(local[ok].mean(axis=0), origin, rotation)
        out[i][gap] = rebuilt[gap]
    return tuple(out)


@dataclass(frozen=True)
class ArmModel:
    """Joint centres (n, 3) and chain frames (n, 3, 3, column j = axis j+1 in the lab)."""

    thorax_centre: np.ndarray  # TRX0 = PO
    shoulder: np.ndarray  # RSJC = P1
    elbow: np.ndarray  # REJC = P2
    wrist: np.ndarray  # RWJC = P5
    hand_point: np.ndarray  # RHND
    frames: dict[str, np.ndarray]  # thorax_frame (INTNA), thorax (A), upper_arm, forearm, hand
    filled: dict[str, int]  # frames filled by REPLACE4, per marker


def _require(markers: dict[str, np.ndarray], names, source: str) -> None:
    absent = [n for n in names if n not in markers]
    if absent:
        raise InputError(absent[0], f"required marker missing from {source or 'the marker data'}",
                         f"label it (the model needs {', '.join(names)})")


ELBOW_REFERENCES = ("appendix2", "wrist")


def arm_model(markers: dict[str, np.ndarray], subject: SubjectMarkers | None = None, source: str = "",
              elbow_reference: str = "appendix2") -> ArmModel:
    """Appendix 2, thorax to hand, on markers given in metres, each (n, 3) with NaN gaps.

    ``elbow_reference`` picks the plane of the elbow CHORD. ``"appendix2"`` (the thesis's): through
    RELB, RSJC and the temporary humerus's axis 2, which leans on RSHO and the wrist-bar midpoint;
    it holds the elbow centre only when that plane happens to contain it, and on a backhand the
    thorax's 60 mm shoulder drop and the carrying angle tilt it (docs/motion-capture.md gives the
    size of the error). ``"wrist"``: through RELB, RSJC and the wrist joint centre RWJC (which the
    appendix computes without the elbow), exact whenever the forearm lies in the humerus's
    flexion plane, i.e. with no elbow ab/adduction."""
    if elbow_reference not in ELBOW_REFERENCES:
        raise InputError("elbow_reference", f"unknown choice {elbow_reference!r}",
                         f"use one of {', '.join(ELBOW_REFERENCES)}")
    subject = subject or SubjectMarkers()
    _require(markers, REQUIRED, source)
    m = {k: np.asarray(v, dtype=float) for k, v in markers.items()}
    gaps = {k: int(missing(m[k]).sum()) for k in THORAX_CLUSTER}
    c7, t10, clav, strn = replace4(*(m[k] for k in THORAX_CLUSTER))

    # Thorax segment.
    u_thorax, l_thorax = (c7 + clav) / 2, (t10 + strn) / 2
    f_thorax, b_thorax = (clav + strn) / 2, (c7 + t10) / 2
    trx0 = clav + 0.5 * (c7 - clav)
    thorax = segment(l_thorax - u_thorax, b_thorax - f_thorax, "zyx")
    rsho = m["RSHO"]
    rsjc = rsho + np.einsum("kij,j->ki", thorax, [0.0, subject.lateral_shoulder_offset_m, SHOULDER_DROP_M])

    # Humerus: the temporary segment fixes the plane of the elbow CHORD.
    rwri = (m["RWRA"] + m["RWRB"]) / 2  # the wrist bar replaces RWRI
    relb = m["RELB"]
    elbow_os = subject.elbow_offset_m
    humerus_tmp = segment(rsho - elbow_os * thorax[:, :, 1] - relb, rwri - relb, "zyx")
    # Radius: wrist joint centre half the wrist thickness along the bar from its midpoint (axis 1 of
    # the temporary RRadius is the bar's direction, so the elbow is not needed for it).
    bar = m["RWRA"] - m["RWRB"]
    rwjc = rwri + subject.wrist_thickness_m / 2 * unit(bar)
    reference = relb + 0.5 * humerus_tmp[:, :, 1] if elbow_reference == "appendix2" else rwjc
    rejc = chord(elbow_os, relb, rsjc, reference)

    jono = segment(rsjc - trx0, u_thorax - l_thorax, "zxy")
    humerus = segment(rejc - rsjc, relb - rejc, "zxy")
    radius = segment(rwjc - rejc, bar, "zxy")
    rhnd = chord(subject.hand_offset_m, m["RFIN"], rwjc, rwjc - 0.5 * radius[:, :, 0])
    hand = segment(rhnd - rwjc, bar, "zxy")

    def relabel(r, cols, signs):
        return np.stack([s * r[:, :, c] for c, s in zip(cols, signs, strict=True)], axis=-1)

    frames = {
        "thorax_frame": jono,
        "thorax": relabel(jono, (2, 0, 1), (1, 1, 1)),
        "upper_arm": relabel(humerus, (2, 0, 1), (1, -1, -1)),
        "forearm": relabel(radius, (2, 1, 0), (1, -1, 1)),
        "hand": relabel(hand, (2, 1, 0), (1, -1, 1)),
    }
    return ArmModel(trx0, rsjc, rejc, rwjc, rhnd, frames, gaps)


def relative_angles(parent: np.ndarray, child: np.ndarray) -> np.ndarray:
    """Body-321 angles of ``child`` in ``parent``, unwrapped along time, (n, 3)."""
    q = rotations.angles(np.einsum("kji,kjl->kil", parent, child))
    return _unwrap(q)


def _unwrap(q: np.ndarray) -> np.ndarray:
    ok = np.all(np.isfinite(q), axis=-1)
    out = q.copy()
    if ok.any():
        out[ok] = np.unwrap(q[ok], axis=0)
    return out


def chain_inputs(model: ArmModel) -> np.ndarray:
    """The 14 chain inputs (canonical order, SI) from the model's frames: thorax centre, then
    N -> INTNA, A -> B, B -> C, C -> D body-321 angles (the wrist's third angle is dropped: D1 alone
    fixes the first two, so the hand's roll, which the chain lacks, does not leak into them)."""
    f = model.frames
    n = len(model.thorax_centre)
    values = np.empty((n, N_SIGNALS))
    values[:, 0:3] = model.thorax_centre
    values[:, 3:6] = _unwrap(rotations.angles(f["thorax_frame"]))
    values[:, 6:9] = relative_angles(f["thorax"], f["upper_arm"])
    values[:, 9:12] = relative_angles(f["upper_arm"], f["forearm"])
    d1 = np.einsum("kji,kj->ki", f["forearm"], f["hand"][:, :, 0])
    values[:, 12] = np.arctan2(d1[:, 1], d1[:, 0])
    values[:, 13] = -np.arcsin(np.clip(d1[:, 2], -1.0, 1.0))
    values[:, 12:14] = _unwrap(values[:, 12:14])
    return values


def segment_lengths(model: ArmModel) -> dict[str, float]:
    """Mean joint-centre distances, m: the chain's L4 and L7 as the markers see them."""
    upper = np.linalg.norm(model.elbow - model.shoulder, axis=-1)
    fore = np.linalg.norm(model.wrist - model.elbow, axis=-1)
    return {"upper_arm_length_m": float(np.nanmean(upper)), "forearm_length_m": float(np.nanmean(fore))}


def unit_vectors_ok(r: np.ndarray) -> bool:
    return bool(np.allclose(np.einsum("kji,kjl->kil", r, r), np.eye(3), atol=1e-9))


__all__ = ["SubjectMarkers", "load_subject", "replace4", "ArmModel", "arm_model", "chain_inputs",
           "relative_angles", "segment_lengths", "REQUIRED", "OPTIONAL", "THORAX_CLUSTER", "unit"]
