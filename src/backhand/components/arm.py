"""The distal arm: forearm about its long axis and the hand, free or angle-driven per joint.

The base is the forearm before its long-axis rotation (the chain's B -> C rotation without its
third angle, ABC1), moving as the trial prescribes; its origin is the elbow P2. From there, as the
listing's chain (``backhand.motion.chain``)::

    base -> C    rotation ABC1 about C1               forearm pronation-supination
    C -> D       BODY321(ACD3, ACD2, 0)               wrist flexion-extension, radial-ulnar deviation
    CO = P2 + L6 C1,  P5 = P2 + L7 C1,  DO = P5 + L9 D1 + L35 D2

Each of the three joints is either a free coordinate or prescribed (an input, as the trial's
motion gives it). A free joint is driven by the subject's torque generators (thesis 4.6), an
agonist and an antagonist each times its activation (inputs ``activation.<joint>.<movement>``),
plus a passive torque beyond the range of motion and a joint damping, all in the chain's sense
of the angle (docs/arm.md)::

    T = s [a_P T_P(s q, s q') - a_N T_N(s q, -s q')]
        - k_p (exp(e_p max(q - q_hi, 0)) - 1) + k_p (exp(e_p max(q_lo - q, 0)) - 1) - c q'

with ``s`` the factor from the chain's sense to section 3.4.2's (the strength tables').

Each generator's torque also has its muscles' short-range stiffness (docs/arm.md): an active
muscle pulled away from the length it had on the swing's planned path resists at first like a
spring whose stiffness is proportional to its force, before any reflex, up to a small elastic
limit ``d_lim``; beyond it the cross-bridges yield and the torque falls back to the generator's::

    T_m = T_gen,m(s q, +-s q') + kappa T_iso,m(s q_plan) max(0, min(d_m, 2 d_lim - d_m))

with ``d_m`` the joint's stretch of that generator's muscles away from the planned angle
``q_plan`` (the input ``arm.<joint>.planned_rad``; the run without the ball follows it, so the term
acts only on what the ball changes), ``kappa`` and ``d_lim`` per joint.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sm
import sympy.physics.mechanics as me

from backhand.components.torque_generator import max_voluntary_torque
from backhand.mechanics.assembly import Assembly


@dataclass(frozen=True)
class ArmJoint:
    """A joint of the distal arm and its pair of torque generators."""

    angle: str  # the chain's angle (backhand.motion.columns)
    strength_joint: str  # the strength preset's joint
    positive: str  # the generator turning the angle the 3.4.2 positive way
    negative: str
    sign: float  # chain sense -> 3.4.2 sense

    def generators(self) -> tuple[str, str]:
        return self.positive, self.negative


JOINTS: tuple[ArmJoint, ...] = (
    ArmJoint("forearm_supination", "elbow", "pronation", "supination", -1.0),
    ArmJoint("wrist_flexion", "wrist", "flexion", "extension", 1.0),
    ArmJoint("wrist_ulnar_deviation", "wrist", "radial_deviation", "ulnar_deviation", -1.0),
)
JOINT_NAMES = tuple(j.angle for j in JOINTS)


@dataclass
class DistalArm:
    forearm: me.ReferenceFrame
    hand: me.ReferenceFrame
    wrist: me.Point
    hand_com: me.Point


def _joint_coordinate(asm: Assembly, joint: str, free: bool):
    if free:
        return asm.coordinate(f"arm.{joint}")
    angle = asm.prescribed(f"chain.{joint}")
    return angle, angle.diff(me.dynamicsymbols._t)


def joint_torque(asm: Assembly, joint: ArmJoint, angle, rate) -> dict[str, sm.Expr]:
    """The free joint's torque about its axis, chain sense, split into its parts."""
    p = lambda name: asm.param(f"arm.{joint.angle}.{name}")  # noqa: E731
    s = joint.sign
    planned = asm.input(f"arm.{joint.angle}.planned_rad")
    strength, short_range = {}, {}
    for m, sense in ((joint.positive, 1), (joint.negative, -1)):
        prefix = f"strength.{joint.strength_joint}.{m}"
        stretch = -sense * s * (angle - planned)  # > 0: this generator's muscles are lengthened
        isometric = max_voluntary_torque(asm, prefix, s * planned, 0)
        # Beyond the elastic limit the cross-bridges detach: over as much stretch again the torque
        # falls back to the generator's (continuous, so that an integrator's steps need not find a jump).
        short_range[m] = p("short_range_stiffness_per_rad") * isometric * sm.Max(
            0, sm.Min(stretch, 2 * p("short_range_limit_rad") - stretch))
        strength[m] = max_voluntary_torque(asm, prefix, s * angle, sense * s * rate) + short_range[m]
    activation = {m: asm.input(f"activation.{joint.angle}.{m}") for m in joint.generators()}
    active = s * (activation[joint.positive] * strength[joint.positive]
                  - activation[joint.negative] * strength[joint.negative])
    short = s * (activation[joint.positive] * short_range[joint.positive]
                 - activation[joint.negative] * short_range[joint.negative])
    k, e = p("passive_stiffness_nm"), p("passive_exponent_per_rad")
    passive = (-k * (sm.exp(e * sm.Max(angle - p("upper_limit_rad"), 0)) - 1)
               + k * (sm.exp(e * sm.Max(p("lower_limit_rad") - angle, 0)) - 1))
    damping = -p("damping_nms_rad") * rate
    # A torque from outside the subject's muscles (zero in a run): the handle for inverse dynamics,
    # which solves for the torque that gives the joint the trial's acceleration.
    applied = p("applied_torque_nm")
    return {"active": active, "short_range": short, "passive": passive, "damping": damping, "applied": applied,
            "generators": strength}


def add_distal_arm(asm: Assembly, free: tuple[str, ...]) -> DistalArm:
    """The forearm and hand on the base; ``free``: the chain angles that are torque-driven."""
    unknown = set(free) - set(JOINT_NAMES)
    if unknown:
        raise ValueError(f"no distal-arm joint {sorted(unknown)}; the joints are {JOINT_NAMES}")
    c = lambda name: asm.param(f"chain.{name}")  # noqa: E731
    coords = {j.angle: _joint_coordinate(asm, j.angle, j.angle in free) for j in JOINTS}
    (supination, _), (flexion, _), (deviation, _) = (coords[j] for j in JOINT_NAMES)

    forearm, hand = me.ReferenceFrame("C"), me.ReferenceFrame("D")
    forearm.orient_axis(asm.base, asm.base.x, supination)
    hand.orient_body_fixed(forearm, (flexion, deviation, 0), "321")
    elbow = asm.origin
    forearm_com = elbow.locatenew("forearm_com", c("elbow_to_forearm_com_m") * forearm.x)
    wrist = elbow.locatenew("wrist", c("forearm_length_m") * forearm.x)
    for point in (forearm_com, wrist):
        asm.carry(point, elbow, forearm)
    hand_com = wrist.locatenew("hand_com", c("wrist_to_hand_com_m") * hand.x + c("hand_com_offset_m") * hand.y)
    asm.carry(hand_com, wrist, hand)
    for name, frame, point in (("forearm", forearm, forearm_com), ("hand", hand, hand_com)):
        inertia = me.inertia(frame, *(c(f"{name}_inertia_{i}_kg_m2") for i in (1, 2, 3)))
        asm.add_body(me.RigidBody(f"{name}_bone", point, frame, c(f"{name}_mass_kg"), (inertia, point)))
        asm.add_force(point, c(f"{name}_mass_kg") * asm.gravity)

    axes = {"forearm_supination": forearm.x, "wrist_flexion": forearm.z, "wrist_ulnar_deviation": hand.y}
    on_hand, wrist_free = 0 * hand.x, False
    for joint in JOINTS:
        angle, rate = coords[joint.angle]
        asm.add_output(f"arm_{joint.angle}_rad", angle, "rad")
        asm.add_output(f"arm_{joint.angle}_rate_rad_s", rate, "rad/s")
        asm.add_output(f"arm_{joint.angle}_acceleration_rad_s2", rate.diff(me.dynamicsymbols._t), "rad/s^2")
        if joint.angle not in free:
            continue
        parts = joint_torque(asm, joint, angle, rate)
        total = parts["active"] + parts["passive"] + parts["damping"] + parts["applied"]
        for part in ("active", "passive", "damping"):
            asm.add_output(f"arm_{joint.angle}_{part}_torque_nm", parts[part], "N m",
                           "about the joint axis, chain sense")
        asm.add_output(f"arm_{joint.angle}_short_range_torque_nm", parts["short_range"], "N m",
                       "the active torque's short-range part, about the joint axis, chain sense")
        for movement, generator in parts["generators"].items():
            asm.add_output(f"arm_{joint.angle}_max_{movement}_torque_nm", generator, "N m",
                           "the generator's torque at full activation (short-range part included), in its own sense")
        asm.add_output(f"arm_{joint.angle}_torque_nm", total, "N m")
        asm.add_output(f"arm_{joint.angle}_power_w", total * rate, "W")
        if joint.angle == "forearm_supination":
            # On the forearm from the upper arm (a prescribed body: no reaction in this system).
            asm.add_torque(forearm, total * axes[joint.angle])
        else:
            on_hand += total * axes[joint.angle]
            wrist_free = True
    if wrist_free:
        asm.add_torque(hand, on_hand)
        asm.add_torque(forearm, -on_hand)
    return DistalArm(forearm, hand, wrist, hand_com)
