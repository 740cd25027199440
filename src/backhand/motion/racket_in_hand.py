"""How the racket moves in the hand at impact, from the listing's in-hand speeds (thesis 3.5, 4.5.3).

The listing (Appendix 1) places the handle point PRDO from a point P9 fixed in the hand D by
measure numbers in the handle's own axes E, ``P_P9_PRDO> = Q17*E1> + Q18*E2> + Q19*E3>``, and
turns E in D by ``DIRCOS(D, E, BODY321, Q20, Q21, Q22)``. Its input speeds are plain time
derivatives, ``U17..U22 = Q17'..Q22'``. Because E1..E3 turn with the racket, the handle point's
velocity relative to the hand is not R U alone:

    d/dt|_D (Q_i E_i) = U_i E_i + w_E/D x (Q_i E_i),

so a point fixed in E at ``p`` (E axes) from PRDO moves relative to the hand with

    v = R U + w x R (Q + p)            (hand axes; R = DIRCOS(D, E), w = w_E/D)

with w the sum of the three body-321 rates about their own axes (D3, the intermediate 2, E1).
P9 is the hypothenar spring end at +radius along GRIP1 (the listing's ``P_DO_P9`` with
L10 = the grip radius), so at impact, with E = GRIP, Q = (-radius, 0, half eminence spacing):
the listing's Q17 = -0.025, Q18 = 0, Q19 = 0.03.
"""

from __future__ import annotations

import numpy as np

from backhand.motion import rotations

# The listing's INPUT Q17..Q19 (m): PRDO from P9 in E axes at impact (-L10, 0, L14).
LISTING_HANDLE_FROM_HAND_POINT_M = (-0.025, 0.0, 0.03)


def _vector(value, name: str) -> np.ndarray:
    v = np.asarray(value, dtype=float)
    if v.shape != (3,):
        raise ValueError(f"{name} must be 3 numbers, got shape {v.shape}")
    return v


def _rate_axes(orientation_rad) -> np.ndarray:
    """Columns: the hand-axis directions the three body-321 rates turn about (D3, the
    intermediate 2, E1)."""
    q = _vector(orientation_rad, "orientation_rad")
    r1 = rotations.rot_z(q[0])
    r2 = r1 @ rotations.rot_y(q[1])
    return np.stack([np.array([0.0, 0.0, 1.0]), r1[:, 1], r2[:, 0]], axis=1)


def angular_velocity(orientation_rad, angle_rates_rad_s) -> np.ndarray:
    """The handle's angular velocity relative to the hand, in hand axes, from its body-321 angles
    (q3 about D3, q2 about the new 2, q1 about E1; the listing's Q20..Q22) and their rates."""
    return _rate_axes(orientation_rad) @ _vector(angle_rates_rad_s, "angle_rates_rad_s")


def relative_point_velocity(orientation_rad, handle_velocity_m_s, angle_rates_rad_s, point_from_handle_m, *,
                            handle_from_hand_point_m=LISTING_HANDLE_FROM_HAND_POINT_M) -> np.ndarray:
    """Velocity relative to the hand, in HAND axes, of a point fixed in the handle body E.

    ``orientation_rad``: E's body-321 angles in the hand (Q20..Q22 = a trial's
    ``racket_in_hand.orientation_rad``); ``handle_velocity_m_s``: the listing's U17..U19, rates
    of PRDO's measure numbers from P9 in E axes; ``angle_rates_rad_s``: U20..U22;
    ``point_from_handle_m``: the point from PRDO in E axes (the racket axes at that orientation;
    zeros give PRDO itself); ``handle_from_hand_point_m``: Q17..Q19, PRDO from P9 in E axes
    (default the listing's)."""
    r = rotations.matrix(*_vector(orientation_rad, "orientation_rad"))
    u = _vector(handle_velocity_m_s, "handle_velocity_m_s")
    lever = _vector(handle_from_hand_point_m, "handle_from_hand_point_m") + _vector(point_from_handle_m,
                                                                                     "point_from_handle_m")
    return r @ u + np.cross(angular_velocity(orientation_rad, angle_rates_rad_s), r @ lever)


def listing_speeds(orientation_rad, handle_point_velocity_m_s, angular_velocity_rad_s, *,
                   handle_from_hand_point_m=LISTING_HANDLE_FROM_HAND_POINT_M) -> tuple[np.ndarray, np.ndarray]:
    """The inverse of :func:`relative_point_velocity` at PRDO: from the handle point's velocity and
    the handle's angular velocity relative to the hand (both in hand axes, as a capture measures
    them), the listing's (U17..U19, U20..U22). Singular where the middle angle is +/-90 deg."""
    r = rotations.matrix(*_vector(orientation_rad, "orientation_rad"))
    w = _vector(angular_velocity_rad_s, "angular_velocity_rad_s")
    rates = np.linalg.solve(_rate_axes(orientation_rad), w)
    u = r.T @ (_vector(handle_point_velocity_m_s, "handle_point_velocity_m_s") - np.cross(
        w, r @ _vector(handle_from_hand_point_m, "handle_from_hand_point_m")))
    return u, rates
