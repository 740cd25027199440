"""The racket as one rigid body fixed in the hand: the swing's own loads on the arm.

The reconstruction (:mod:`backhand.trials.reconstruct`) checks the joint torques a candidate
motion needs before the ball arrives and as the swing goes on. The simulation holds the racket
in a compliant grip with a flexible frame; for the swing alone (no ball) the racket moves
almost rigidly with the hand, so here it is one rigid body: handle part E, head part F and the
nine string particles lumped at the geometric stringbed centre, all on the long axis E3 (the
racket preset's Table 5.4/5.5 parts). Its handle point sits at the hand's mass centre, as in
the reconstruction (the listing's L10..L12 and Q17..Q19 cancel).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from backhand.loads.external import Couple, ExternalLoads, PointForce
from backhand.motion import rotations
from backhand.motion.chain import ChainParameters, ChainState


@dataclass(frozen=True)
class RigidRacket:
    """Mass, centre of mass (from the handle point, along E3) and central principal inertias
    (about E1, E2, E3) of a racket held rigidly."""

    mass_kg: float
    com_from_handle_m: float
    inertia_kgm2: tuple[float, float, float]


def rigid_racket(name: str, handle_to_centre_m: float) -> RigidRacket:
    """The parts of racket preset ``name`` combined by the parallel-axis theorem; the strings'
    nine particles at ``handle_to_centre_m`` along the long axis."""
    from backhand.components.face import POINTS
    from backhand.presets.racket import load_racket

    r = load_racket(name)
    handle_point = r["frame.handle_point_from_butt_m"]
    parts = [  # (mass, position along E3 from the handle point, central inertias E1, E2, E3)
        (r["frame.handle_mass_kg"], r["frame.handle_com_from_butt_m"] - handle_point,
         (r["frame.handle_inertia_transverse_kgm2"], r["frame.handle_inertia_frontal_kgm2"],
          r["frame.handle_inertia_longitudinal_kgm2"])),
        (r["frame.head_mass_kg"], r["frame.pin_from_butt_m"] - handle_point + r["frame.head_com_from_pin_m"],
         (r["frame.head_inertia_transverse_kgm2"], r["frame.head_inertia_frontal_kgm2"],
          r["frame.head_inertia_longitudinal_kgm2"])),
        (len(POINTS) * r["stringbed.node_mass_kg"], handle_to_centre_m, (0.0, 0.0, 0.0)),
    ]
    mass = sum(m for m, _, _ in parts)
    com = sum(m * z for m, z, _ in parts) / mass
    transverse = sum(i[0] + m * (z - com) ** 2 for m, z, i in parts)
    frontal = sum(i[1] + m * (z - com) ** 2 for m, z, i in parts)
    longitudinal = sum(i[2] for _, _, i in parts)
    return RigidRacket(mass, com, (transverse, frontal, longitudinal))


def held_racket_loads(state: ChainState, racket: RigidRacket, grip_orientation_rad,
                      params: ChainParameters) -> ExternalLoads:
    """What the rigidly held racket does to the hand: its weight and the reverse of its mass
    times acceleration at its centre of mass, and the reverse of its rate of change of angular
    momentum (Euler's equations) as a couple."""
    hand = state.bodies["hand"]
    grip = rotations.matrix(*grip_orientation_rad)
    com_offset = params.com_offset("hand") + grip @ np.array([0.0, 0.0, racket.com_from_handle_m])
    com = hand.point(com_offset)
    gravity = np.array([0.0, 0.0, -params.gravity_m_s2])
    force = racket.mass_kg * (gravity - com.acceleration)
    inertia_hand = grip @ np.diag(racket.inertia_kgm2) @ grip.T
    inertia = np.einsum("kij,jl,kml->kim", hand.rotation, inertia_hand, hand.rotation)
    w, alpha = hand.angular_velocity, hand.angular_acceleration
    spin = np.einsum("kij,kj->ki", inertia, w)
    couple = -(np.einsum("kij,kj->ki", inertia, alpha) + np.cross(w, spin))
    return ExternalLoads((PointForce("hand", force, offset_m=com_offset, label="held racket"),),
                         (Couple("hand", couple, label="held racket"),))
