"""A wobbling mass: the soft tissue of a limb segment moving on its bone (thesis 3.4.3, 4.4).

The mass is a rigid body with five coordinates relative to the bone (the base frame): three
translations of its proximal end and two rotations (3-2-1 angles about the bone's axes 3 then
2, none about its long axis), as the listing's ``DIRCOS(B,WB,BODY321,Q3,Q5,0)``. Two identical
non-linear spring-dampers (Eq. 3.5, Pain & Challis 2001) tie its ends to the bone's joint
centres::

    F = -k x^3 - c x'

with x the distance between a joint centre and the mass's end (zero at rest). The bone's
joint centres are the base origin and the point ``length`` along the bone's axis 1. The same
component serves the upper arm (listing WB: P1-P3, P2-P4) and the forearm (WC: P2-P6, P5-P7).
"""

from __future__ import annotations

import sympy as sm
import sympy.physics.mechanics as me

from backhand.mechanics.assembly import Assembly


def add_wobbling_mass(asm: Assembly) -> None:
    p = lambda name: asm.param(f"wobbling.{name}")  # noqa: E731
    base = asm.base
    (x, ux), (y, uy), (z, uz) = (asm.coordinate(f"wobbling.end_{a}") for a in "xyz")
    (yaw, _), (pitch, _) = asm.coordinate("wobbling.angle_3"), asm.coordinate("wobbling.angle_2")
    frame = me.ReferenceFrame("W")
    frame.orient_body_fixed(base, (yaw, pitch, 0), "321")
    end = asm.origin.locatenew("wobbling_proximal_end", x * base.x + y * base.y + z * base.z)
    end.set_vel(base, ux * base.x + uy * base.y + uz * base.z)
    asm.carry(end, asm.origin, base, moving=True)
    centre = end.locatenew("wobbling_centre", p("com_from_proximal_m") * frame.x)
    far_end = end.locatenew("wobbling_distal_end", p("length_m") * frame.x)
    for point in (centre, far_end):
        asm.carry(point, end, frame)
        point.v2pt_theory(end, base, frame)  # for the springs' rates
    distal_joint = asm.origin.locatenew("distal_joint", p("length_m") * base.x)
    distal_joint.set_vel(base, 0)
    distal_joint.v1pt_theory(asm.origin, asm.N, base)

    for axis, q in zip("xyz", (x, y, z), strict=True):
        asm.add_output(f"wobbling_end_{axis}_m", q, "m", "the proximal end relative to the joint centre, bone axes")
    asm.add_output("wobbling_angle_3_rad", yaw, "rad")
    asm.add_output("wobbling_angle_2_rad", pitch, "rad")

    mass = p("mass_kg")
    inertia = me.inertia(frame, p("inertia_1_kgm2"), p("inertia_2_kgm2"), p("inertia_3_kgm2"))
    asm.add_body(me.RigidBody("wobbling_mass", centre, frame, mass, (inertia, centre)))
    asm.add_force(centre, mass * asm.gravity)
    spring_moment = 0 * base.x  # of the two springs about the tissue's mass centre
    for name, joint, tissue in (("proximal", asm.origin, end), ("distal", distal_joint, far_end)):
        span = tissue.pos_from(joint)
        length = sm.sqrt(span.dot(span))
        rate = asm.stretch_rate(tissue, joint, span, length)
        force = -p("stiffness_n_m3") * length**3 - p("damping_ns_m") * rate
        pull = force / length * span  # on the tissue; the bone feels the opposite
        asm.add_force(tissue, pull)
        asm.add_force(joint, -pull)  # no work on a prescribed bone; on a free one it does
        spring_moment += tissue.pos_from(centre).cross(pull)
        asm.add_potential(p("stiffness_n_m3") * length**4 / 4)
        asm.add_output(f"wobbling_{name}_spring_n", force, "N", "spring-damper force, negative in tension")
        asm.add_output(f"wobbling_{name}_stretch_m", length, "m")
        for axis, unit in zip("xyz", (base.x, base.y, base.z), strict=True):
            asm.add_output(f"bone_{name}_force_{axis}_n", -pull.dot(unit), "N",
                           "force of the soft tissue on the bone at this joint centre, bone axes")
    # The tissue turns with the bone about its long axis (no third angle): the bone holds it so with
    # a couple, the rate of change of the tissue's angular momentum less the springs' moment. The
    # bone feels the opposite; the joint loads need it (the listing's one Kane system has it inside).
    omega, alpha = frame.ang_vel_in(asm.N), frame.ang_acc_in(asm.N)
    momentum_rate = inertia.dot(alpha) + omega.cross(inertia.dot(omega))
    on_bone = spring_moment - momentum_rate
    for axis, unit in zip("xyz", (base.x, base.y, base.z), strict=True):
        asm.add_output(f"bone_couple_{axis}_nm", on_bone.dot(unit), "N m",
                       "couple of the soft tissue on the bone (it holds the tissue's turn about the long axis)")
