"""The free parts of the full backhand, as assemblies on the prescribed arm.

Because the arm is angle-driven, the free bodies fall into groups that touch only the
prescribed bones: the racket (handle, head, strings, ball) held by the grip in the hand, and
each wobbling mass on its bone. Each group is its own small system on a moving base (the hand,
or the bone), whose motion enters as inputs; the joint loads follow from the forces the groups
put on the bones (``backhand.simulation.trial``).

With the torque-driven arm (``options.arm``) the forearm's long-axis rotation and the wrist are
free from impact on: the distal arm, its soft tissue and the racket group are one system on the
forearm's prescribed base (``distal_arm``), one compiled model per choice of free joints.

Each model with the racket exists in both formulations (``mechanics.assembly.FORMULATIONS``): the
key names the lean one, the key with :data:`REFERENCE` appended the reference one
(:func:`formulation_key`).
"""

from __future__ import annotations

from functools import partial
from itertools import combinations

from backhand.components.arm import JOINT_NAMES, add_distal_arm
from backhand.components.ball import add_ball, add_stringbed_contact
from backhand.components.frame import add_frame
from backhand.components.grip import add_grip
from backhand.components.stringbed import add_stringbed
from backhand.components.wobbling_mass import add_wobbling_mass
from backhand.mechanics.assembly import Assembly
from backhand.mechanics.model import Model, compile_assembly

REFERENCE = "-reference"  # the key suffix of a model in the reference formulation


def formulation_key(key: str, formulation: str) -> str:
    """The model ``key`` in this formulation (``options.formulation``)."""
    return key + REFERENCE if formulation == "reference" else key


def racket_in_hand(formulation: str = "lean") -> Assembly:
    """Racket, strings and ball on the hand (the base; its origin the hand's centre of mass, the
    listing's DO), held by the grip."""
    asm = Assembly(formulation_key("backhand-racket", formulation), moving_base=True, formulation=formulation)
    add_racket_in_hand(asm)
    return asm


def add_racket_in_hand(asm: Assembly) -> None:
    """The racket group on ``asm.base`` (the hand) from ``asm.origin`` (the hand's centre of mass)."""
    frame = add_frame(asm, hold="free")
    strings = add_stringbed(asm, frame.F, frame.pin)
    ball = add_ball(asm)
    add_stringbed_contact(asm, ball, strings, asm.param("ball.face") * frame.F.y, carrier=frame.F)
    twist, twist_rate = asm.coordinate_symbol("racket.handle_angle_3")
    add_grip(asm, frame.E, frame.handle_point, twist, twist_rate, asm.origin)
    head_point = frame.pin.locatenew("frame_accelerometer", asm.param("racket.frame.accelerometer_from_pin_m")
                                     * frame.F.z)
    asm.carry(head_point, frame.pin, frame.F)
    acceleration = head_point.acc(asm.N)
    for i, axis in zip((1, 2, 3), (frame.F.x, frame.F.y, frame.F.z), strict=True):
        asm.add_output(f"frame_acceleration_{i}_m_s2", acceleration.dot(axis), "m/s^2",
                       "acceleration of a point on the head (listing RO), head axes")
    for i, axis in zip((1, 2, 3), (asm.base.x, asm.base.y, asm.base.z), strict=True):
        asm.add_output(f"handle_point_{i}_m", frame.handle_point.pos_from(asm.origin).dot(axis), "m")
    for i in (3, 2, 1):  # the handle's body-321 orientation in the hand: for drawing and for S_GRIP
        angle, _ = asm.coordinate_symbol(f"racket.handle_angle_{i}")
        asm.add_output(f"racket_handle_angle_{i}_rad", angle, "rad")


def wobbling_mass() -> Assembly:
    asm = Assembly("backhand-wobbling-mass", moving_base=True)
    add_wobbling_mass(asm)
    return asm


def distal_arm_key(free: tuple[str, ...]) -> str:
    """The model of the distal arm with these torque-driven joints (in :data:`JOINT_NAMES` order)."""
    ordered = [j for j in JOINT_NAMES if j in free]
    if ordered == list(JOINT_NAMES):
        return "backhand-distal-arm"
    return "backhand-distal-arm-" + "-".join(j.replace("_", "-") for j in ordered)


def distal_arm(free: tuple[str, ...] = JOINT_NAMES, formulation: str = "lean") -> Assembly:
    """Forearm (about its long axis), hand, forearm soft tissue and the racket group on the forearm's
    prescribed base (the forearm before its long-axis rotation; origin the elbow P2)."""
    asm = Assembly(formulation_key(distal_arm_key(free), formulation), moving_base=True, formulation=formulation)
    arm = add_distal_arm(asm, free)
    with asm.carried_by(arm.forearm, asm.origin):  # the tissue hangs from the elbow and the wrist
        add_wobbling_mass(asm)
    with asm.carried_by(arm.hand, arm.hand_com):
        add_racket_in_hand(asm)
    return asm


FACTORIES = {"backhand-racket": racket_in_hand, "backhand-wobbling-mass": wobbling_mass}
FACTORIES |= {distal_arm_key(free): partial(distal_arm, free)
              for n in (1, 2, 3) for free in combinations(JOINT_NAMES, n)}
FACTORIES |= {formulation_key(key, "reference"): partial(factory, formulation="reference")
              for key, factory in list(FACTORIES.items()) if key != "backhand-wobbling-mass"}

# The models shipped as generated source (``backhand regenerate-shipped``). The distal arm comes
# first: it takes longest to derive (about four minutes).
SHIPPED = ("backhand-distal-arm", "backhand-racket", "backhand-wobbling-mass")


def model(key: str) -> Model:
    return compile_assembly(key, FACTORIES[key])
