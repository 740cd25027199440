"""The two-part flexible racket frame (thesis 3.3.2, 5.3, 5.4).

Handle part E and head part F are rigid bodies joined by a frictionless pin at the antinode of
the fundamental modes. F turns relative to E through body-fixed 3-2-1 angles (0, in-plane,
out-of-plane), as the listing's ``DIRCOS(E,F,BODY321,0,Q23,Q24)``, against two torsional
spring-dampers (Eq. 3.1)::

    T_out = -k_out * theta_out - c_out * theta_out',  about F1
    T_in  = -k_in  * theta_in  - c_in  * theta_in',   about F2

Axes, for both parts: 1 lateral in the plane of the face, 2 normal to the face, 3 along the
racket from butt to tip. Points of E are placed from the butt along E3; points of F from the
pin along F3 (the listing's P25 and P28).

How the frame is held:
- ``free``: E has six coordinates in the base frame (position of the handle reference point and
  3-2-1 angles), held only by whatever else the assembly adds (the grip);
- ``handle``: E is fixed in the base, F bends;
- ``clamped``: both parts fixed (the clamped racket of the stringbed tests).
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sm
import sympy.physics.mechanics as me

from backhand.mechanics.assembly import Assembly

HOLDS = ("free", "handle", "clamped")


@dataclass
class FrameHandle:
    E: me.ReferenceFrame
    F: me.ReferenceFrame
    butt: me.Point
    handle_point: me.Point  # the listing's PRDO, where the grip acts
    pin: me.Point
    head_com: me.Point
    handle_com: me.Point


def _p(asm: Assembly, name: str) -> sm.Symbol:
    return asm.param(f"racket.frame.{name}")


def add_frame(asm: Assembly, hold: str = "free", orientation: tuple = (0, 0, 0)) -> FrameHandle:
    """Add the frame. ``orientation`` gives E's fixed 3-2-1 angles in the base when E is not free."""
    if hold not in HOLDS:
        raise ValueError(f"hold must be one of {HOLDS}")
    E = me.ReferenceFrame("E")
    handle_point = me.Point("handle_point")
    if hold == "free":
        (x, ux), (y, uy), (z, uz) = (asm.coordinate(f"racket.handle_{a}") for a in "xyz")
        angles = [asm.coordinate(f"racket.handle_angle_{i}") for i in (3, 2, 1)]
        E.orient_body_fixed(asm.base, [q for q, _ in angles], "321")
        handle_point.set_pos(asm.origin, x * asm.base.x + y * asm.base.y + z * asm.base.z)
        handle_point.set_vel(asm.base, ux * asm.base.x + uy * asm.base.y + uz * asm.base.z)
    else:
        E.orient_body_fixed(asm.base, orientation, "321")
        handle_point.set_pos(asm.origin, 0)
        handle_point.set_vel(asm.base, 0)
    if asm.moving_base:
        asm.carry(handle_point, asm.origin, asm.base, moving=True)
    else:
        handle_point.set_vel(asm.N, handle_point.vel(asm.base))

    butt = handle_point.locatenew("butt", -_p(asm, "handle_point_from_butt_m") * E.z)
    handle_com = butt.locatenew("handle_com", _p(asm, "handle_com_from_butt_m") * E.z)
    pin = butt.locatenew("pin", _p(asm, "pin_from_butt_m") * E.z)
    for point in (butt, handle_com, pin):
        asm.carry(point, handle_point, E)

    F = me.ReferenceFrame("F")
    if hold == "clamped":
        F.orient_axis(E, E.z, 0)
        bend_in = bend_out = sm.S.Zero
        rate_in = rate_out = sm.S.Zero
    else:
        bend_in, rate_in = asm.coordinate("racket.bend_in_plane")
        bend_out, rate_out = asm.coordinate("racket.bend_out_of_plane")
        F.orient_body_fixed(E, (0, bend_in, bend_out), "321")
    head_com = pin.locatenew("head_com", _p(asm, "head_com_from_pin_m") * F.z)
    asm.carry(head_com, pin, F)

    inertia_e = me.inertia(E, _p(asm, "handle_inertia_transverse_kgm2"), _p(asm, "handle_inertia_frontal_kgm2"),
                           _p(asm, "handle_inertia_longitudinal_kgm2"))
    inertia_f = me.inertia(F, _p(asm, "head_inertia_transverse_kgm2"), _p(asm, "head_inertia_frontal_kgm2"),
                           _p(asm, "head_inertia_longitudinal_kgm2"))
    if hold == "free":
        body_e = me.RigidBody("handle", handle_com, E, _p(asm, "handle_mass_kg"), (inertia_e, handle_com))
        asm.add_body(body_e)
        asm.add_force(handle_com, _p(asm, "handle_mass_kg") * asm.gravity)
    if hold != "clamped":
        body_f = me.RigidBody("head", head_com, F, _p(asm, "head_mass_kg"), (inertia_f, head_com))
        asm.add_body(body_f)
        asm.add_force(head_com, _p(asm, "head_mass_kg") * asm.gravity)
        torque_out = -_p(asm, "out_of_plane_stiffness_nm_rad") * bend_out - _p(
            asm, "out_of_plane_damping_nms_rad") * rate_out
        torque_in = -_p(asm, "in_plane_stiffness_nm_rad") * bend_in - _p(asm, "in_plane_damping_nms_rad") * rate_in
        # The listing's TORQUE(E/F, TOREF1*F1> + TOREF2*F2>): on F, and its reaction on E.
        # F2 is not the axis the in-plane angle turns about (that is E2), so the listing's
        # spring does work cos(theta_out) times the potential's: not quite conservative when
        # the frame bends both ways at once. racket.frame.conservative_torque_axes = 1 puts the
        # in-plane torque on E2, the joint axis; 0 (the default) is the listing.
        joint = _p(asm, "conservative_torque_axes")
        torque = torque_out * F.x + torque_in * ((1 - joint) * F.y + joint * E.y)
        asm.add_torque(F, torque)
        if hold == "free":
            asm.add_torque(E, -torque)
        asm.add_potential((_p(asm, "out_of_plane_stiffness_nm_rad") * bend_out**2
                           + _p(asm, "in_plane_stiffness_nm_rad") * bend_in**2) / 2)
        asm.add_output("frame_bend_out_of_plane_rad", bend_out, "rad")
        asm.add_output("frame_bend_in_plane_rad", bend_in, "rad")
        asm.add_output("frame_torque_out_of_plane_nm", torque_out, "N m")
        asm.add_output("frame_torque_in_plane_nm", torque_in, "N m")
    return FrameHandle(E, F, butt, handle_point, pin, head_com, handle_com)


def frame_parameters(racket) -> dict[str, float]:
    """Run-time parameters of the frame from a racket preset."""
    names = ("handle_point_from_butt_m", "handle_com_from_butt_m", "pin_from_butt_m", "head_com_from_pin_m",
             "handle_mass_kg", "head_mass_kg",
             "handle_inertia_transverse_kgm2", "handle_inertia_frontal_kgm2", "handle_inertia_longitudinal_kgm2",
             "head_inertia_transverse_kgm2", "head_inertia_frontal_kgm2", "head_inertia_longitudinal_kgm2",
             "out_of_plane_stiffness_nm_rad", "out_of_plane_damping_nms_rad",
             "in_plane_stiffness_nm_rad", "in_plane_damping_nms_rad")
    values = {f"racket.frame.{n}": racket[f"frame.{n}"] for n in names}
    values["racket.frame.conservative_torque_axes"] = 1.0 if racket["frame.torque_axes"] == "joint" else 0.0
    return values
