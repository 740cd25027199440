"""The free parts of the full backhand, as assemblies on the prescribed arm.

Because the arm is angle-driven, the free bodies fall into groups that touch only the
prescribed bones: the racket (handle, head, strings, ball) held by the grip in the hand, and
each wobbling mass on its bone. Each group is its own small system on a moving base (the hand,
or the bone), whose motion enters as inputs; the joint loads follow from the forces the groups
put on the bones (``backhand.simulation.trial``).
"""

from __future__ import annotations

from backhand.components.ball import add_ball, add_stringbed_contact
from backhand.components.frame import add_frame
from backhand.components.grip import add_grip
from backhand.components.stringbed import add_stringbed
from backhand.components.wobbling_mass import add_wobbling_mass
from backhand.mechanics.assembly import Assembly
from backhand.mechanics.model import Model, compile_assembly


def racket_in_hand() -> Assembly:
    """Racket, strings and ball on the hand (the base; its origin the hand's centre of mass, the
    listing's DO), held by the grip."""
    asm = Assembly("backhand-racket", moving_base=True)
    frame = add_frame(asm, hold="free")
    strings = add_stringbed(asm, frame.F, frame.pin)
    ball = add_ball(asm)
    add_stringbed_contact(asm, ball, strings, asm.param("ball.face") * frame.F.y, carrier=frame.F)
    twist, twist_rate = asm.coordinate_symbol("racket.handle_angle_3")
    add_grip(asm, frame.E, frame.handle_point, twist, twist_rate, asm.origin)
    head_point = frame.pin.locatenew("frame_accelerometer", asm.param("racket.frame.accelerometer_from_pin_m")
                                     * frame.F.z)
    head_point.v2pt_theory(frame.pin, asm.N, frame.F)
    acceleration = head_point.acc(asm.N)
    for i, axis in zip((1, 2, 3), (frame.F.x, frame.F.y, frame.F.z), strict=True):
        asm.add_output(f"frame_acceleration_{i}_m_s2", acceleration.dot(axis), "m/s^2",
                       "acceleration of a point on the head (listing RO), head axes")
    for i, axis in zip((1, 2, 3), (asm.base.x, asm.base.y, asm.base.z), strict=True):
        asm.add_output(f"handle_point_{i}_m", frame.handle_point.pos_from(asm.origin).dot(axis), "m")
    for i in (3, 2, 1):  # the handle's body-321 orientation in the hand: for drawing and for S_GRIP
        angle, _ = asm.coordinate_symbol(f"racket.handle_angle_{i}")
        asm.add_output(f"racket_handle_angle_{i}_rad", angle, "rad")
    return asm


def wobbling_mass() -> Assembly:
    asm = Assembly("backhand-wobbling-mass", moving_base=True)
    add_wobbling_mass(asm)
    return asm


FACTORIES = {"backhand-racket": racket_in_hand, "backhand-wobbling-mass": wobbling_mass}


def model(key: str) -> Model:
    return compile_assembly(key, FACTORIES[key])
