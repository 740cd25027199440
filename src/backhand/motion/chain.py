"""Kinematics of the prescribed chain thorax A - upper arm B - forearm C - hand D.

Exactly the listing's geometry (Appendix 1)::

    N -> INTNA   BODY321(ANA3, ANA2, ANA1)        thorax frame
    INTNA -> A   BODY321(-pi/2, -pi/2, 0)          fixed: A1 = INTNA3, A2 = INTNA1, A3 = INTNA2
    A -> B       BODY321(AAB3, AAB2, AAB1)         shoulder
    B -> C       BODY321(ABC3, ABC2, ABC1)         elbow
    C -> D       BODY321(ACD3, ACD2, 0)            wrist

    PO  = (FIXX, FIXY, FIXZ)                       thorax centre
    P1  = PO + L2 A1                               shoulder
    BO  = P1 + L3 B1,   P2 = P1 + L4 B1             upper-arm mass centre, elbow
    CO  = P2 + L6 C1,   P5 = P2 + L7 C1             forearm mass centre, wrist
    DO  = P5 + L9 D1 + L35 D2                      hand mass centre

Every vector is expressed in the Newtonian frame N (N3 up; the listing's gravity is G N3 with
G = -9.81). All functions are vectorised over an array of m time samples.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from backhand.errors import InputError
from backhand.motion import rotations
from backhand.motion.columns import ELBOW, N_SIGNALS, SHOULDER, THORAX_ANGLES, THORAX_POSITION, WRIST

BODIES = ("thorax", "upper_arm", "forearm", "hand")
LOADED_BODIES = ("upper_arm", "forearm", "hand")

# Fixed rotation from the thorax frame INTNA to the thorax body A (listing DIRCOS(INTNA,A,...)).
THORAX_FIXED_ROTATION = rotations.matrix(-math.pi / 2, -math.pi / 2, 0.0)


@dataclass(frozen=True)
class ChainParameters:
    """Masses, principal inertias (about the mass centre, along the body's axes 1, 2, 3) and
    lengths of the prescribed chain, and the magnitude of gravity (pointing along -N3).
    :meth:`listing` gives the listing's INPUT block (Appendix 1), from the bundled defaults file
    where each value has its source; the upper-arm and forearm masses there are the bone parts
    only (the soft tissue is the separate wobbling masses WB, WC)."""

    thorax_mass_kg: float
    upper_arm_mass_kg: float
    forearm_mass_kg: float
    hand_mass_kg: float
    thorax_inertia_1_kg_m2: float
    thorax_inertia_2_kg_m2: float
    thorax_inertia_3_kg_m2: float
    upper_arm_inertia_1_kg_m2: float
    upper_arm_inertia_2_kg_m2: float
    upper_arm_inertia_3_kg_m2: float
    forearm_inertia_1_kg_m2: float
    forearm_inertia_2_kg_m2: float
    forearm_inertia_3_kg_m2: float
    hand_inertia_1_kg_m2: float
    hand_inertia_2_kg_m2: float
    hand_inertia_3_kg_m2: float
    thorax_to_shoulder_m: float
    shoulder_to_upper_arm_com_m: float
    upper_arm_length_m: float
    elbow_to_forearm_com_m: float
    forearm_length_m: float
    wrist_to_hand_com_m: float
    hand_com_offset_m: float
    gravity_m_s2: float

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            if not isinstance(value, int | float) or not math.isfinite(value):
                raise InputError(f"chain.{f.name}", f"must be a finite number, got {value!r}")
            if f.name == "gravity_m_s2" and value < 0:
                raise InputError("chain.gravity_m_s2", "is the magnitude of gravity", "give 9.81, or 0 for none")
            if f.name not in ("hand_com_offset_m", "gravity_m_s2") and value <= 0:
                raise InputError(f"chain.{f.name}", f"must be positive, got {value:g}")

    @classmethod
    def listing(cls, **changes: float) -> ChainParameters:
        """The listing's chain (``chain.*`` of the bundled defaults), with ``changes``."""
        from backhand.presets.run_defaults import defaults

        return cls(**(defaults().section("chain") | changes))

    @staticmethod
    def listing_names() -> dict[str, str]:
        """Field name -> the listing's symbol."""
        from backhand.presets.listing import CHAIN

        return {path.removeprefix("chain."): symbol for path, symbol in CHAIN.items()}

    def mass(self, body: str) -> float:
        return getattr(self, f"{body}_mass_kg")

    def inertia(self, body: str) -> np.ndarray:
        return np.array([getattr(self, f"{body}_inertia_{i}_kg_m2") for i in (1, 2, 3)])

    def com_offset(self, body: str) -> np.ndarray:
        """Mass centre in the body's axes, from the body's origin joint."""
        return {
            "thorax": np.zeros(3),
            "upper_arm": np.array([self.shoulder_to_upper_arm_com_m, 0.0, 0.0]),
            "forearm": np.array([self.elbow_to_forearm_com_m, 0.0, 0.0]),
            "hand": np.array([self.wrist_to_hand_com_m, self.hand_com_offset_m, 0.0]),
        }[body]

    def geometry(self) -> tuple[float, ...]:
        return (self.thorax_to_shoulder_m, self.shoulder_to_upper_arm_com_m, self.upper_arm_length_m,
                self.elbow_to_forearm_com_m, self.forearm_length_m, self.wrist_to_hand_com_m,
                self.hand_com_offset_m)


@dataclass(frozen=True)
class PointKinematics:
    """Position, velocity and acceleration of a point in N, each (m, 3)."""

    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray


@dataclass(frozen=True)
class BodyKinematics:
    """A body's orientation and motion, all in N.

    ``rotation[k, :, j]`` is body axis j+1 in N at sample k (so ``v_N = rotation @ v_body``);
    ``origin`` is the body's reference point: thorax centre PO for the thorax, shoulder P1 for
    the upper arm, elbow P2 for the forearm, wrist P5 for the hand."""

    rotation: np.ndarray
    angular_velocity: np.ndarray
    angular_acceleration: np.ndarray
    origin: PointKinematics

    def axis(self, j: int) -> np.ndarray:
        """Body axis ``j`` (1, 2 or 3) in N, shape (m, 3)."""
        return self.rotation[:, :, j - 1]

    def point(self, offset) -> PointKinematics:
        """A point fixed in the body at ``offset`` (body axes, from the origin; (3,) or (m, 3))."""
        r_body = np.broadcast_to(np.asarray(offset, dtype=float), self.angular_velocity.shape)
        r = np.einsum("kij,kj->ki", self.rotation, r_body)
        w, al = self.angular_velocity, self.angular_acceleration
        return PointKinematics(
            self.origin.position + r,
            self.origin.velocity + rotations.cross(w, r),
            self.origin.acceleration + rotations.cross(al, r) + rotations.cross(w, rotations.cross(w, r)),
        )

    def to_body(self, vectors) -> np.ndarray:
        """Components along the body's axes of vectors given in N ((3,) or (m, 3))."""
        v = np.broadcast_to(np.asarray(vectors, dtype=float), self.angular_velocity.shape)
        return np.einsum("kji,kj->ki", self.rotation, v)


@dataclass(frozen=True)
class ChainState:
    """The prescribed chain at m time samples.

    ``bodies``: "thorax" (A), "upper_arm" (B), "forearm" (C), "hand" (D), and "thorax_frame"
    (INTNA). ``points``: "thorax_centre" (PO), "shoulder" (P1), "upper_arm_com" (BO), "elbow" (P2,
    which is also the forearm's PE), "forearm_com" (CO), "wrist" (P5, also the hand's PW),
    "hand_com" (DO). ``inputs`` holds the 14 prescribed values and their two time derivatives,
    (m, 14) each, in the order of :data:`backhand.motion.columns.SIGNALS`."""

    time: np.ndarray
    bodies: dict[str, BodyKinematics]
    points: dict[str, PointKinematics]
    inputs: tuple[np.ndarray, np.ndarray, np.ndarray]
    params: ChainParameters
    _derived: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def derived(self, key, make: Callable[[], Any]) -> Any:
        """``make()``, a quantity of this motion alone, kept with the state while it is shared
        (read-only, as a kept chain is: a sweep's runs over rackets or impacts all need it). A
        writable state may still change, so its quantity is made every time."""
        if self.time.flags.writeable:
            return make()
        try:
            return self._derived[key]
        except KeyError:
            return self._derived.setdefault(key, make())  # two threads may both make it: one is kept

    def point(self, body: str, offset) -> PointKinematics:
        """Kinematics of a point fixed in ``body`` at ``offset`` (body axes, from its origin)."""
        return self.body(body).point(offset)

    def body(self, name: str) -> BodyKinematics:
        try:
            return self.bodies[name]
        except KeyError:
            choices = ", ".join(self.bodies)
            raise InputError("body", f"unknown body {name!r}", f"choose one of {choices}") from None

    def __len__(self) -> int:
        return len(self.time)

    def read_only(self) -> ChainState:
        """This state with every array made read-only (in place), for a state that is shared."""
        arrays = [self.time, *self.inputs]
        for b in self.bodies.values():
            arrays += [b.rotation, b.angular_velocity, b.angular_acceleration]
        for p in [*self.points.values(), *(b.origin for b in self.bodies.values())]:
            arrays += [p.position, p.velocity, p.acceleration]
        for a in arrays:
            a.flags.writeable = False
        return self

    def at(self, rows: np.ndarray, time: np.ndarray | None = None) -> ChainState:
        """The state at some of its samples (``rows``: their numbers), labelled ``time`` if given
        (the same instants on another grid's rounding)."""
        def point(p: PointKinematics) -> PointKinematics:
            return PointKinematics(p.position[rows], p.velocity[rows], p.acceleration[rows])

        bodies = {name: BodyKinematics(b.rotation[rows], b.angular_velocity[rows], b.angular_acceleration[rows],
                                       point(b.origin)) for name, b in self.bodies.items()}
        return ChainState(self.time[rows] if time is None else np.asarray(time, dtype=float), bodies,
                          {name: point(p) for name, p in self.points.items()},
                          tuple(a[rows] for a in self.inputs), self.params)


def _as_inputs(time, values, rates, accelerations):
    t = np.atleast_1d(np.asarray(time, dtype=float))
    out = []
    for label, a in (("values", values), ("rates", rates), ("accelerations", accelerations)):
        a = np.asarray(a, dtype=float)
        if a.ndim == 1:
            a = a[None, :]
        if a.shape != (len(t), N_SIGNALS):
            raise InputError(f"chain.{label}", f"expected shape ({len(t)}, {N_SIGNALS}), got {a.shape}")
        out.append(a)
    return t, out


def chain_state(time, values, rates, accelerations, params: ChainParameters | None = None,
                upper: ChainState | None = None) -> ChainState:
    """The chain's kinematics from the 14 prescribed inputs and their first two derivatives.

    ``values``, ``rates``, ``accelerations``: (m, 14) in the canonical order, SI units. ``upper``:
    a chain at the same times, whose thorax and upper arm are taken instead of computed again where
    its thorax and shoulder inputs and parameters are these (a torque-driven run's chain differs
    from the prescribed one from the elbow on)."""
    params = params or ChainParameters.listing()
    t, (q, qd, qdd) = _as_inputs(time, values, rates, accelerations)
    m = len(t)
    if upper is not None and _same_upper(upper, t, (q, qd, qdd), params):
        thorax_frame, thorax, upper_arm = (upper.bodies[b] for b in ("thorax_frame", "thorax", "upper_arm"))
        centre, shoulder, elbow = (upper.points[p] for p in ("thorax_centre", "shoulder", "elbow"))
        upper_arm_com = upper.points["upper_arm_com"]
    else:
        thorax_frame, thorax, upper_arm, centre, shoulder, elbow = _upper_chain(q, qd, qdd, params)
        upper_arm_com = upper_arm.point(params.com_offset("upper_arm"))
    r_b, w_b, a_b = upper_arm.rotation, upper_arm.angular_velocity, upper_arm.angular_acceleration

    r_c, w_c, a_c = rotations.compose(r_b, w_b, a_b, q[:, ELBOW], qd[:, ELBOW], qdd[:, ELBOW])
    forearm = BodyKinematics(r_c, w_c, a_c, elbow)
    wrist = forearm.point([params.forearm_length_m, 0.0, 0.0])

    pad = np.zeros((m, 1))  # the wrist's third angle is zero in the listing
    wq = np.hstack([q[:, WRIST], pad])
    wqd = np.hstack([qd[:, WRIST], pad])
    wqdd = np.hstack([qdd[:, WRIST], pad])
    r_d, w_d, a_d = rotations.compose(r_c, w_c, a_c, wq, wqd, wqdd)
    hand = BodyKinematics(r_d, w_d, a_d, wrist)

    bodies = {"thorax_frame": thorax_frame, "thorax": thorax, "upper_arm": upper_arm, "forearm": forearm,
              "hand": hand}
    points = {
        "thorax_centre": centre,
        "shoulder": shoulder,
        "upper_arm_com": upper_arm_com,
        "elbow": elbow,
        "forearm_com": forearm.point(params.com_offset("forearm")),
        "wrist": wrist,
        "hand_com": hand.point(params.com_offset("hand")),
    }
    return ChainState(t, bodies, points, (q, qd, qdd), params)


def _upper_chain(q, qd, qdd, params: ChainParameters) -> tuple:
    """The thorax (its frame, itself) and the upper arm, and the thorax's centre, the shoulder and
    the elbow."""
    m = len(q)
    zero = np.zeros((m, 3))
    eye = np.broadcast_to(np.eye(3), (m, 3, 3))
    centre = PointKinematics(q[:, THORAX_POSITION], qd[:, THORAX_POSITION], qdd[:, THORAX_POSITION])
    r_int, w_int, a_int = rotations.compose(eye, zero, zero, q[:, THORAX_ANGLES], qd[:, THORAX_ANGLES],
                                            qdd[:, THORAX_ANGLES])
    thorax_frame = BodyKinematics(r_int, w_int, a_int, centre)
    # The fixed INTNA -> A rotation adds no angular velocity.
    thorax = BodyKinematics(r_int @ THORAX_FIXED_ROTATION, w_int, a_int, centre)
    shoulder = thorax.point([params.thorax_to_shoulder_m, 0.0, 0.0])
    r_b, w_b, a_b = rotations.compose(thorax.rotation, w_int, a_int, q[:, SHOULDER], qd[:, SHOULDER],
                                      qdd[:, SHOULDER])
    upper_arm = BodyKinematics(r_b, w_b, a_b, shoulder)
    elbow = upper_arm.point([params.upper_arm_length_m, 0.0, 0.0])
    return thorax_frame, thorax, upper_arm, centre, shoulder, elbow


_UPPER = slice(THORAX_POSITION.start, SHOULDER.stop)  # the thorax's and shoulder's inputs


def _same_upper(upper: ChainState, t, inputs, params: ChainParameters) -> bool:
    return (upper.params == params and np.array_equal(upper.time, t)
            and all(np.array_equal(a[:, _UPPER], b[:, _UPPER]) for a, b in zip(upper.inputs, inputs, strict=True)))


def chain_state_from_motion(motion, time, params: ChainParameters | None = None) -> ChainState:
    """The chain's kinematics at ``time`` from a :class:`~backhand.motion.spline.JointAngleHistory`."""
    values, rates, accelerations = motion.evaluate(time)
    return chain_state(time, values, rates, accelerations, params)
