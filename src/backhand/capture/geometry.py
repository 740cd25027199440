"""The BodyLanguage building blocks Appendix 2 is written in, vectorised over frames.

Vicon's BodyLanguage is not available as a library, so its three primitives are written here:
a segment from an origin and two directions (``[O, A, B, zyx]``), the ``CHORD`` joint-centre
construction and the ``Average(p/s)*s`` local-coordinate fill. Every array is (n, 3) for points
or (n, 3, 3) for frames (column j is the segment's axis j in the lab); missing samples are NaN.
"""

from __future__ import annotations

import numpy as np

_AXES = {"x": 0, "y": 1, "z": 2}


def unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        return v / n


def segment(first: np.ndarray, second: np.ndarray, order: str) -> np.ndarray:
    """Rotation of BodyLanguage's ``[O, first, second, order]``: the axis ``order[0]`` along
    ``first``, ``order[1]`` along the part of ``second`` perpendicular to it, the third completing
    a right-handed frame."""
    i, j, k = (_AXES[c] for c in order)
    a = unit(first)
    b = unit(second - np.sum(second * a, axis=-1, keepdims=True) * a)
    even = (i, j, k) in ((0, 1, 2), (1, 2, 0), (2, 0, 1))
    c = np.cross(a, b) if even else np.cross(b, a)
    r = np.empty(a.shape[:-1] + (3, 3))
    r[..., :, i], r[..., :, j], r[..., :, k] = a, b, c
    return r


def chord(offset, p: np.ndarray, q: np.ndarray, r: np.ndarray) -> np.ndarray:
    """BodyLanguage ``CHORD(offset, P, Q, R)``: the joint centre J at ``offset`` from marker P, in
    the plane P, Q, R on R's side of the line PQ, with the angle P-J-Q a right angle (Q is the
    joint at the segment's other end). J lies on the circle with diameter PQ, so it is found
    directly: ``J = P + (d^2/L) e + d sqrt(1 - d^2/L^2) n``."""
    d = np.asarray(offset, dtype=float)[..., None] if np.ndim(offset) else float(offset)
    pq = q - p
    length = np.linalg.norm(pq, axis=-1, keepdims=True)
    e = pq / length
    pr = r - p
    n = unit(pr - np.sum(pr * e, axis=-1, keepdims=True) * e)
    along = d * d / length
    across = d * np.sqrt(np.clip(1.0 - (d / length) ** 2, 0.0, None))
    return p + along * e + across * n


def to_local(point: np.ndarray, origin: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    return np.einsum("kji,kj->ki", rotation, point - origin)


def to_global(local: np.ndarray, origin: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    return origin + np.einsum("kij,kj->ki", rotation, np.broadcast_to(local, origin.shape))


def missing(point: np.ndarray) -> np.ndarray:
    return ~np.all(np.isfinite(point), axis=-1)
