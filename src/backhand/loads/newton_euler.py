"""Joint loads of the prescribed chain by a recursive Newton-Euler pass (the check on Kane).

From the hand inwards, each bone's Newton and Euler equations give the force and moment its
proximal neighbour exerts on it, given what its distal neighbour exerts (equal and opposite to
what it received). Moments are taken about the joint centre, so the shoulder, elbow and wrist
moments are the net joint torques the listing brings into evidence (TORB*, TORC*, TORD*).
"""

from __future__ import annotations

import numpy as np

from backhand.loads.external import ResolvedLoads
from backhand.motion.chain import ChainParameters, ChainState

# Each bone's proximal joint: (bone, parent side of the joint, joint name).
_CHAIN = (("hand", "wrist"), ("forearm", "elbow"), ("upper_arm", "shoulder"))


def joint_reactions(state: ChainState, params: ChainParameters, loads: dict[str, ResolvedLoads]):
    """Force and moment (about the joint centre) that each bone's proximal neighbour exerts on it.

    Returns ``{joint: (force (m,3), moment (m,3))}`` in N for "wrist", "elbow", "shoulder"."""
    g = np.array([0.0, 0.0, -params.gravity_m_s2])
    out = {}
    child_force = child_moment = None
    child_joint_position = None
    for body, joint in _CHAIN:
        kin = state.bodies[body]
        origin = kin.origin.position
        com = kin.point(params.com_offset(body))
        mass = params.mass(body)
        inertia = np.einsum("kij,j,klj->kil", kin.rotation, params.inertia(body), kin.rotation)
        w, al = kin.angular_velocity, kin.angular_acceleration
        ext = loads[body]
        r_com = com.position - origin

        # Newton: F_joint + m g + F_ext - F_child = m a_com
        force = mass * (com.acceleration - g) - ext.total_force
        # Euler about the joint centre: M_joint + sum(r x F) - M_child = dH_com/dt + r_com x m a_com
        d_h = np.einsum("kij,kj->ki", inertia, al) + np.cross(w, np.einsum("kij,kj->ki", inertia, w))
        moment = d_h + np.cross(r_com, mass * (com.acceleration - g)) - ext.moment_about_origin
        if child_force is not None:
            force = force + child_force
            moment = moment + child_moment + np.cross(child_joint_position - origin, child_force)
        out[joint] = (force, moment)
        child_force, child_moment, child_joint_position = force, moment, origin
    return out
