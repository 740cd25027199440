"""Body-fixed 3-2-1 rotations, vectorised over time.

Convention (the listing's ``DIRCOS(P, C, BODY321, q1, q2, q3)``): frame C is obtained from P by
a rotation ``q1`` about P3, then ``q2`` about the new axis 2, then ``q3`` about the new axis 1.
``matrix(q1, q2, q3)`` returns R with ``R[..., :, j]`` = the components in P of C's axis j, so
``v_P = R @ v_C``.
"""

from __future__ import annotations

import numpy as np


def _axis_rotation(a: np.ndarray, first: int, second: int) -> np.ndarray:
    """Rotation by ``a`` that turns axis ``first`` towards axis ``second`` (about the third axis)."""
    a = np.asarray(a, dtype=float)
    c, s = np.cos(a), np.sin(a)
    out = np.zeros(a.shape + (3, 3))
    out[..., 3 - first - second, 3 - first - second] = 1.0
    out[..., first, first], out[..., second, second] = c, c
    out[..., first, second], out[..., second, first] = -s, s
    return out


def rot_x(a: np.ndarray) -> np.ndarray:
    return _axis_rotation(a, 1, 2)


def rot_y(a: np.ndarray) -> np.ndarray:
    return _axis_rotation(a, 2, 0)


def rot_z(a: np.ndarray) -> np.ndarray:
    return _axis_rotation(a, 0, 1)


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``np.cross`` of (..., 3) arrays, by the same products and differences (so the same numbers),
    without its axis handling, which costs ten times the arithmetic on a trial's arrays."""
    a, b = np.broadcast_arrays(np.asarray(a, dtype=float), np.asarray(b, dtype=float))
    out = np.empty(a.shape)
    out[..., 0] = a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1]
    out[..., 1] = a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2]
    out[..., 2] = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return out


def _turned(parent: np.ndarray, a: np.ndarray, first: int, second: int) -> np.ndarray:
    """``parent @ _axis_rotation(a, first, second)``, column by column: two columns mix, the third
    stays (a batched 3 x 3 product in numpy costs four times as much)."""
    c, s = np.cos(a)[..., None], np.sin(a)[..., None]
    out = parent.copy()
    out[..., first] = c * parent[..., first] + s * parent[..., second]
    out[..., second] = c * parent[..., second] - s * parent[..., first]
    return out


def matrix(q1, q2, q3) -> np.ndarray:
    """Body-321 rotation matrix, shape (..., 3, 3)."""
    q1, q2, q3 = np.broadcast_arrays(*(np.asarray(q, dtype=float) for q in (q1, q2, q3)))
    return _turned(_turned(rot_z(q1), q2, 2, 0), q3, 1, 2)


def angles(r: np.ndarray) -> np.ndarray:
    """Inverse of :func:`matrix`: the (q1, q2, q3) of a rotation, shape (..., 3); q2 in [-pi/2, pi/2]."""
    r = np.asarray(r, dtype=float)
    q2 = -np.arcsin(np.clip(r[..., 2, 0], -1.0, 1.0))
    q1 = np.arctan2(r[..., 1, 0], r[..., 0, 0])
    q3 = np.arctan2(r[..., 2, 1], r[..., 2, 2])
    return np.stack([q1, q2, q3], -1)


def axis_angle(axis, angle) -> np.ndarray:
    """Rotation matrix of a right-handed rotation by ``angle`` about the unit vector ``axis``."""
    k = np.asarray(axis, dtype=float)
    k = k / np.linalg.norm(k)
    kx = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + np.sin(angle) * kx + (1.0 - np.cos(angle)) * (kx @ kx)


def compose(parent_rotation, parent_omega, parent_alpha, q, qd, qdd):
    """Orientation, angular velocity and angular acceleration of a child frame, all in N.

    ``parent_rotation`` (m,3,3) maps parent to N components; ``parent_omega`` and
    ``parent_alpha`` (m,3) are the parent's angular velocity and acceleration in N; ``q``,
    ``qd``, ``qdd`` (m,3) are the child's body-321 angles relative to the parent and their
    first two time derivatives.

    The relative angular velocity is the sum of the three rates about their own axes (the parent's
    axis 3, the intermediate axis 2, the child's axis 1). Each axis is fixed in the frame that
    precedes its rotation, so its time derivative in N is that frame's angular velocity crossed
    with the axis; differentiating the sum term by term gives the angular acceleration.
    """
    r1 = _turned(parent_rotation, q[:, 0], 0, 1)  # parent @ rot_z
    r2 = _turned(r1, q[:, 1], 2, 0)  # r1 @ rot_y
    child = _turned(r2, q[:, 2], 1, 2)  # r2 @ rot_x
    k1, k2, k3 = parent_rotation[:, :, 2], r1[:, :, 1], r2[:, :, 0]
    w1 = parent_omega + qd[:, :1] * k1
    w2 = w1 + qd[:, 1:2] * k2
    omega = w2 + qd[:, 2:3] * k3
    alpha = (
        parent_alpha
        + qdd[:, :1] * k1 + qd[:, :1] * cross(parent_omega, k1)
        + qdd[:, 1:2] * k2 + qd[:, 1:2] * cross(w1, k2)
        + qdd[:, 2:3] * k3 + qd[:, 2:3] * cross(w2, k3)
    )
    return child, omega, alpha
