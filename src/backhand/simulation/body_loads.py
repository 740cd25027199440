"""What the free groups do to the bones: the external loads of the chain's inverse dynamics."""

from __future__ import annotations

import numpy as np
import pandas as pd

from backhand.loads.external import Couple, ExternalLoads, PointForce
from backhand.mechanics.model import columns
from backhand.motion.chain import ChainState
from backhand.simulation.setup import Setup


def _to_n(body, frame: pd.DataFrame, pattern: str) -> np.ndarray:
    """Columns ``pattern`` (with {} for x, y, z) in body axes, as vectors in N."""
    local = columns(frame, [pattern.format(a) for a in "xyz"])
    return np.einsum("kij,kj->ki", body.rotation, local)


def external_loads(setup: Setup, chain: ChainState, racket: pd.DataFrame | None,
                   upper: pd.DataFrame, fore: pd.DataFrame) -> ExternalLoads:
    b, c, d = (chain.bodies[n] for n in ("upper_arm", "forearm", "hand"))
    length_b, length_c = setup.chain.upper_arm_length_m, setup.chain.forearm_length_m
    forces = [
        PointForce("upper_arm", _to_n(b, upper, "bone_proximal_force_{}_n"), offset_m=[0.0, 0.0, 0.0],
                   label="upper-arm tissue, shoulder"),
        PointForce("upper_arm", _to_n(b, upper, "bone_distal_force_{}_n"), offset_m=[length_b, 0.0, 0.0],
                   label="upper-arm tissue, elbow"),
        PointForce("forearm", _to_n(c, fore, "bone_distal_force_{}_n"), offset_m=[length_c, 0.0, 0.0],
                   label="forearm tissue, wrist"),
    ]
    # The listing ties the forearm tissue's proximal spring to P2, a point of the upper arm.
    if setup.options["options.forearm_tissue_anchor"] == "upper_arm":
        forces.append(PointForce("upper_arm", _to_n(b, fore, "bone_proximal_force_{}_n"), offset_m=[length_b, 0.0, 0.0],
                                 label="forearm tissue, elbow (on the upper arm, as the listing)"))
    else:
        forces.append(PointForce("forearm", _to_n(c, fore, "bone_proximal_force_{}_n"), offset_m=[0.0, 0.0, 0.0],
                                 label="forearm tissue, elbow"))
    couples = []
    if setup.options["options.tissue_couple"]:
        couples += [Couple("upper_arm", _to_n(b, upper, "bone_couple_{}_nm"), label="upper-arm tissue's couple"),
                    Couple("forearm", _to_n(c, fore, "bone_couple_{}_nm"), label="forearm tissue's couple")]
    if racket is not None:
        forces.append(PointForce("hand", _to_n(d, racket, "hand_reaction_force_{}_n"),
                                 offset_m=setup.chain.com_offset("hand"), label="grip"))
        moment = np.einsum("kij,kj->ki", d.rotation,
                           columns(racket, [f"hand_reaction_moment_{a}_nm" for a in "xyz"]))
        couples.append(Couple("hand", moment, label="grip moment about the hand's centre"))
    return ExternalLoads(tuple(forces), tuple(couples))


def humeral_flexion_torque(chain: ChainState, loads: pd.DataFrame) -> np.ndarray:
    """The elbow's net torque about the humeral flexion axis B3 (the axis ABC3 turns about), beside
    the listing's component along the forearm's C3."""
    along_c = columns(loads, ["elbow_torque_supination_nm", "elbow_torque_adduction_nm", "elbow_torque_flexion_nm"])
    in_n = np.einsum("kij,kj->ki", chain.bodies["forearm"].rotation, along_c)
    return np.einsum("ki,ki->k", in_n, chain.bodies["upper_arm"].axis(3))
