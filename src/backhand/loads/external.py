"""External loads on the prescribed bones: the forces and couples the free bodies exert on them.

Sign convention: every force and couple here is the one that *acts on the bone*. For a
spring between a point of a bone and a free body, that is the spring's pull on the bone. In the
listing's terms, ``FORCE(Pbone/Pfree, v)`` puts ``v`` on the free body and ``-v`` on the bone, so
pass ``-v`` here; ``TORQUE(bone/free, T)`` likewise means ``-T`` on the bone.

Vectors (forces, couples, positions) are in the Newtonian frame N. A point is given either as
an ``offset`` fixed in the bone (the bone's own axes 1, 2, 3, measured from its origin joint:
shoulder for the upper arm, elbow for the forearm, wrist for the hand) or as a ``position`` in N
at each sample. Any value may be a single (3,) vector, used at every sample, or (m, 3).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from backhand.errors import InputError
from backhand.motion.chain import LOADED_BODIES, ChainState


@dataclass(frozen=True)
class PointForce:
    """A force acting on ``body`` at a point of it."""

    body: str
    force_n: object
    offset_m: object = None
    position_m: object = None
    label: str = ""


@dataclass(frozen=True)
class Couple:
    """A pure moment acting on ``body``."""

    body: str
    torque_nm: object
    label: str = ""


@dataclass(frozen=True)
class ResolvedLoads:
    """Loads on one bone at m samples: forces (k, m, 3) with moment arms from the bone's origin
    (k, m, 3), both in N, and the sum of the couples (m, 3)."""

    forces: np.ndarray
    arms: np.ndarray
    couple: np.ndarray

    @property
    def total_force(self) -> np.ndarray:
        return self.forces.sum(axis=0)

    @property
    def moment_about_origin(self) -> np.ndarray:
        return np.cross(self.arms, self.forces).sum(axis=0) + self.couple


@dataclass(frozen=True)
class ExternalLoads:
    """All forces and couples on the upper arm, forearm and hand (see module notes for signs)."""

    forces: tuple[PointForce, ...] = field(default_factory=tuple)
    couples: tuple[Couple, ...] = field(default_factory=tuple)

    def __post_init__(self):
        object.__setattr__(self, "forces", tuple(self.forces))
        object.__setattr__(self, "couples", tuple(self.couples))
        for i, item in enumerate(self.forces + self.couples):
            if item.body not in LOADED_BODIES:
                kind = "forces" if i < len(self.forces) else "couples"
                raise InputError(f"external.{kind}[{item.label or i}].body", f"unknown body {item.body!r}",
                                 f"choose one of {', '.join(LOADED_BODIES)}")
        for i, f in enumerate(self.forces):
            if (f.offset_m is None) == (f.position_m is None):
                raise InputError(f"external.forces[{f.label or i}]",
                                 "give exactly one of offset_m or position_m")

    def resolve(self, state: ChainState) -> dict[str, ResolvedLoads]:
        """Forces with their moment arms in N, per bone, at the state's samples."""
        m = len(state)
        out = {}
        for body in LOADED_BODIES:
            kin = state.bodies[body]
            forces, arms = [], []
            for i, f in enumerate(self.forces):
                if f.body != body:
                    continue
                where = f"external.forces[{f.label or i}]"
                forces.append(_vectors(f.force_n, m, where + ".force_n"))
                if f.offset_m is not None:
                    offset = _vectors(f.offset_m, m, where + ".offset_m")
                    arms.append(np.einsum("kij,kj->ki", kin.rotation, offset))
                else:
                    arms.append(_vectors(f.position_m, m, where + ".position_m") - kin.origin.position)
            couple = np.zeros((m, 3))
            for i, c in enumerate(self.couples):
                if c.body == body:
                    couple = couple + _vectors(c.torque_nm, m, f"external.couples[{c.label or i}].torque_nm")
            shape = (len(forces), m, 3)
            out[body] = ResolvedLoads(np.array(forces).reshape(shape), np.array(arms).reshape(shape), couple)
        return out


def _vectors(value, m: int, where: str) -> np.ndarray:
    a = np.asarray(value, dtype=float)
    if a.shape == (3,):
        a = np.broadcast_to(a, (m, 3))
    if a.shape != (m, 3):
        raise InputError(where, f"expected a (3,) or ({m}, 3) array, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise InputError(where, "contains NaN or infinite values")
    return a
