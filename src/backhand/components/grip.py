"""The hand-racket interface (thesis 3.4.4, 4.5; listing R9H..R20T, TORE3).

A cylinder fixed in the hand (frame GRIP, oriented in the hand by the listing's CONST20..22)
encases the handle. At the hypothenar and the thenar eminence six points (four round the
circumference, two along the axis, a radius from the centre) each pull on one point of the
handle (the listing's P26 and P27) through a linear spring-damper of natural length L0::

    R = k (L0 - L) + R0 - c L' |L0 - L| + R_init * ramp(t)        (listing form)
    R = k (L0 - L) + R0 - c L' (L - L0) + R_init * ramp(t)        (Eq. 3.7 as printed)

R > 0 pushes the handle point away from the hand point. ``R_init`` (initial forces on three of
the six springs at each eminence, one per grip axis) is ramped out by a quintic over 10 ms, so
that the racket starts with the acceleration it had at impact. The handle also resists turning
about its long axis::

    T = -k_E (theta - theta0) - c_E theta' |theta - theta0| + T_init * ramp(t)

with theta the first 3-2-1 angle of the handle in the hand (the listing's Q20). Eq. 3.7 as
printed damps with (L - L0), which opposes the motion only in tension; the listing's |L0 - L|
always opposes it, and is the default (parameter ``grip.damping_as_printed`` = 0).
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sm
import sympy.physics.mechanics as me

from backhand.mechanics.assembly import Assembly

# Six spring ends at each eminence, as multiples of the radius along the grip axes from the
# eminence centre: the listing's P9..P14 (hypothenar) and P15..P20 (thenar). The first of each
# axis pair carries that axis's initial force (R9H0, R11H0, R13H0; R15T0, R17T0, R19T0).
SPRING_ENDS = ((1, 0, 0), (-1, 0, 0), (0, -1, 0), (0, 1, 0), (0, 0, -1), (0, 0, 1))
INITIAL_FORCE_SPRINGS = (0, 2, 4)
EMINENCES = ("hypothenar", "thenar")


@dataclass
class GripHandle:
    grip_frame: me.ReferenceFrame
    force_on_racket: dict[str, me.Vector]  # per eminence, on the handle point
    torsion: sm.Expr


def add_grip(asm: Assembly, E: me.ReferenceFrame, handle_point: me.Point, twist: sm.Expr, twist_rate: sm.Expr,
             hand_point: me.Point) -> GripHandle:
    """The grip between the base (the hand) and handle part E. ``hand_point`` is the point of
    the hand the grip cylinder is placed from (the listing's DO); ``twist`` the handle angle."""
    p = lambda name: asm.param(f"grip.{name}")  # noqa: E731
    grip = me.ReferenceFrame("GRIP")
    grip.orient_body_fixed(asm.base, (p("frame_angle_3_rad"), p("frame_angle_2_rad"), p("frame_angle_1_rad")),
                           "321")
    radius = p("radius_m")
    half_spacing = p("half_eminence_spacing_m")
    centre_h = hand_point.locatenew("hypothenar_centre", p("hypothenar_offset_2_m") * grip.y
                                    + p("hypothenar_offset_3_m") * grip.z)
    centre_t = centre_h.locatenew("thenar_centre", 2 * half_spacing * grip.z)
    on_racket = {
        "hypothenar": handle_point.locatenew("handle_hypothenar", -half_spacing * E.z),
        "thenar": handle_point.locatenew("handle_thenar", half_spacing * E.z),
    }
    for point in on_racket.values():
        asm.carry(point, handle_point, E)
        point.v2pt_theory(handle_point, asm.base, E)  # for the springs' rates
    initial_ramp = asm.input("ramp.grip_initial")
    as_printed = p("damping_as_printed")
    forces = {}
    reaction_force, reaction_moment = 0 * E.x, 0 * E.x  # on the hand, moment about the base origin
    for eminence, centre in (("hypothenar", centre_h), ("thenar", centre_t)):
        centre.set_vel(asm.base, 0)
        centre.v1pt_theory(asm.origin, asm.N, asm.base)
        k, c = p(f"{eminence}_stiffness_n_m"), p(f"{eminence}_damping_ns_m2")
        preload, rest = p(f"{eminence}_preload_n"), p("natural_length_m")
        # The handle point from the eminence centre in grip axes, the frame the six spring ends
        # are placed in: each span then differs from it in one component.
        reach = on_racket[eminence].pos_from(centre).express(grip)
        total, couple = 0 * grip.x, 0 * grip.x  # on the handle; the springs' moment on the hand about the centre
        for index, (a, b, cz) in enumerate(SPRING_ENDS):
            spoke = radius * (a * grip.x + b * grip.y + cz * grip.z)
            end = centre.locatenew(f"{eminence}_{index}", spoke)
            end.set_vel(asm.base, 0)
            end.v1pt_theory(asm.origin, asm.N, asm.base)
            span = reach - spoke
            length = sm.sqrt(span.dot(span))
            rate = asm.stretch_rate(on_racket[eminence], end, span, length, frame=grip)
            stretch = rest - length
            damping = c * rate * ((1 - as_printed) * sm.Abs(stretch) - as_printed * stretch)
            push = k * stretch + preload - damping
            if index in INITIAL_FORCE_SPRINGS:
                push += p(f"{eminence}_initial_force_{INITIAL_FORCE_SPRINGS.index(index) + 1}_n") * initial_ramp
            force = push / length * span
            total += force
            # The hand feels the opposite at the spring's hand end. On a prescribed hand this does
            # no work in the free coordinates; on a free hand (the torque-driven arm) it moves it.
            if asm.formulation == "reference":
                asm.add_force(end, -force)
            couple -= spoke.cross(force)
            reaction_force -= force
            reaction_moment -= end.pos_from(asm.origin).cross(force)
            asm.add_output(f"grip_{eminence}_spring_{index + 1}_n", push, "N")
        if asm.formulation == "lean":
            # The six reactions as one force at the eminence centre and a couple: the same work
            # on the hand, with two loads to project instead of six.
            asm.add_force(centre, -total)
            asm.add_torque(asm.base, couple)
        asm.add_force(on_racket[eminence], total)
        forces[eminence] = total
        for axis, unit in zip("xyz", (grip.x, grip.y, grip.z), strict=True):
            asm.add_output(f"grip_{eminence}_force_{axis}_n", total.dot(unit), "N",
                           f"net spring force on the handle, grip axis {axis}")
        asm.add_output(f"grip_{eminence}_force_n", sm.sqrt(total.dot(total)), "N")

    offset = twist - p("handle_twist_rest_rad")
    torsion = (-p("torsion_stiffness_nm_rad") * offset - p("torsion_damping_nms_rad") * twist_rate * sm.Abs(offset)
               + p("torsion_initial_nm") * asm.input("ramp.grip_torque"))
    asm.add_torque(E, torsion * E.z)
    asm.add_torque(asm.base, -torsion * E.z)
    asm.add_output("grip_torsion_nm", torsion, "N m")
    # What the racket does to the hand, for the joint loads: the springs' reactions at their
    # hand ends and the reaction of the handle torsion.
    reaction_moment -= torsion * E.z
    for axis, unit in zip("xyz", (asm.base.x, asm.base.y, asm.base.z), strict=True):
        asm.add_output(f"hand_reaction_force_{axis}_n", reaction_force.dot(unit), "N")
        asm.add_output(f"hand_reaction_moment_{axis}_nm", reaction_moment.dot(unit), "N m")
    return GripHandle(grip, forces, torsion)
