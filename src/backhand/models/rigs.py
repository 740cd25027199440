"""The chapter 5 test rigs as assemblies of the same equipment components, and the distal arm alone
on a fixed elbow (the torque-driven joints' own checks: energy, range of motion, backends).

Each factory builds an :class:`~backhand.mechanics.assembly.Assembly`; :func:`model` compiles
it once (cached on disk). The ball can strike any of the nine string particles, selected by the
parameters ``ball.target.R_C``, so a sweep over impact points uses one compiled model.
"""

from __future__ import annotations

from functools import partial

from backhand.components.arm import JOINT_NAMES, add_distal_arm
from backhand.components.ball import add_ball, add_contact, add_stringbed_contact
from backhand.components.frame import add_frame
from backhand.components.stringbed import add_stringbed
from backhand.mechanics.assembly import Assembly
from backhand.mechanics.model import Model, compile_assembly
from backhand.models.backhand import formulation_key


def plate() -> Assembly:
    """A ball fired along -x at a rigid force plate at the origin (5.5.2)."""
    asm = Assembly("plate")
    ball = add_ball(asm)
    surface = asm.origin.locatenew("plate", 0)
    surface.set_vel(asm.N, 0)
    add_contact(asm, ball, surface, asm.base.x)
    asm.add_invariants()
    return asm


def _ball_on_strings(asm: Assembly, frame, strings) -> None:
    ball = add_ball(asm)
    add_stringbed_contact(asm, ball, strings, asm.param("ball.face") * frame.F.y,
                          carrier=frame.F if frame.F is not asm.base else None)


def clamped_racket(hold: str = "clamped", formulation: str = "lean") -> Assembly:
    """The racket clamped in the rig (5.6.2): strings and ball; with ``hold='handle'`` the head
    also bends on its pin."""
    asm = Assembly(formulation_key(f"racket-{hold}", formulation), formulation=formulation)
    frame = add_frame(asm, hold=hold)
    strings = add_stringbed(asm, frame.F, frame.pin)
    _ball_on_strings(asm, frame, strings)
    asm.add_invariants()
    return asm


def free_racket(with_ball: bool = True, formulation: str = "lean") -> Assembly:
    """A freely floating racket (no grip): for conservation checks."""
    key = "racket-free" + ("-ball" if with_ball else "")
    asm = Assembly(formulation_key(key, formulation), formulation=formulation)
    frame = add_frame(asm, hold="free")
    strings = add_stringbed(asm, frame.F, frame.pin)
    if with_ball:
        _ball_on_strings(asm, frame, strings)
    asm.add_invariants()
    return asm


def suspended_frame() -> Assembly:
    """The unstrung two-part frame hanging free, struck by an impact hammer at the handle point
    (5.4.2). The hammer force is the input ``hammer.force_n`` along the unit vector
    ``hammer.direction_[123]`` fixed in the handle."""
    asm = Assembly("frame-suspended")
    frame = add_frame(asm, hold="free")
    E = frame.E
    direction = sum((asm.param(f"hammer.direction_{i}") * axis for i, axis in zip((1, 2, 3), (E.x, E.y, E.z),
                                                                                   strict=True)), 0 * E.x)
    asm.add_force(frame.handle_point, asm.input("hammer.force_n") * direction)
    acc = frame.handle_point.acc(asm.N)
    for i, axis in zip((1, 2, 3), (E.x, E.y, E.z), strict=True):
        asm.add_output(f"handle_acceleration_{i}_m_s2", acc.dot(axis), "m/s^2")
    asm.add_invariants()
    return asm


def arm_on_fixed_elbow() -> Assembly:
    """Forearm and hand with the three torque-driven joints, the elbow fixed in the laboratory (the
    base at rest: no racket, no tissue)."""
    asm = Assembly("arm-fixed-elbow")
    add_distal_arm(asm, JOINT_NAMES)
    asm.add_invariants()
    return asm


FACTORIES = {
    "plate": plate,
    "racket-clamped": clamped_racket,
    "racket-handle": partial(clamped_racket, "handle"),
    "racket-free-ball": free_racket,
    "racket-free": partial(free_racket, False),
    "frame-suspended": suspended_frame,
    "arm-fixed-elbow": arm_on_fixed_elbow,
}
# The rigs with strings, also in the reference formulation (the others have no load it changes).
FACTORIES |= {formulation_key(key, "reference"): partial(FACTORIES[key], formulation="reference")
              for key in ("racket-clamped", "racket-handle", "racket-free-ball", "racket-free")}


def model(key: str) -> Model:
    return compile_assembly(key, FACTORIES[key])
