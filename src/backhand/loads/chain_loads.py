"""Net joint torques and resultant internal joint forces of the prescribed chain.

:func:`joint_loads` is the entry point. Two independent formulations give the same numbers:

* ``method="kane"`` (default), as the listing: Kane's method with auxiliary generalised speeds,
  derived symbolically once and evaluated as generated numpy code
  (:mod:`backhand.loads.kane`);
* ``method="newton-euler"``: a recursive Newton-Euler pass in numpy
  (:mod:`backhand.loads.newton_euler`), kept as the check.

Each torque is named after the joint movement whose axis coincides with that body axis when the
joint's angles are zero (docs/motion.md); a positive component tends to turn the distal bone in
that movement's positive sense. Output columns (see :data:`COLUMNS`) and their listing names:

=====================================  =======  =====================================================
column                                 listing  meaning
=====================================  =======  =====================================================
elbow_force_x_n, _y_n, _z_n            FEX..Z   force of the upper arm B on the forearm C at the
                                                elbow, along the forearm axes C1, C2, C3
elbow_force_n                          FE       its magnitude
wrist_force_x_n, _y_n, _z_n            FWX..Z   force of the forearm C on the hand D at the wrist,
                                                along the hand axes D1, D2, D3
wrist_force_n                          FW       its magnitude
shoulder_torque_external_rotation_nm   TORB1    moment of the thorax A on B about the shoulder,
shoulder_torque_horizontal_adduction_nm TORB2   components along B1, B2, B3
shoulder_torque_flexion_nm             TORB3
elbow_torque_supination_nm             TORC1    moment of B on C about the elbow, along C1, C2, C3
elbow_torque_adduction_nm              TORC2
elbow_torque_flexion_nm                TORC3
wrist_torque_ulnar_deviation_nm        TORD2    moment of C on D about the wrist, along D2, D3
wrist_torque_flexion_nm                TORD3
=====================================  =======  =====================================================
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from backhand.errors import InputError
from backhand.loads import kane, newton_euler
from backhand.loads.external import ExternalLoads
from backhand.mechanics.model import results_frame
from backhand.motion.chain import ChainParameters, ChainState
from backhand.presets import listing

COLUMNS: tuple[tuple[str, str], ...] = tuple(listing.JOINT_LOADS.items())  # (column, listing name)
METHODS = ("kane", "newton-euler")


def joint_loads(state: ChainState, params: ChainParameters | None = None,
                external: ExternalLoads | None = None, *, method: str = "kane") -> pd.DataFrame:
    """Joint loads at the state's samples, one row per sample, indexed by ``time_s``.

    ``params`` supplies masses and inertias (default: the ones the state was computed with); its
    lengths must be the state's. ``external``: forces and couples on the bones (see
    :mod:`backhand.loads.external` for the sign convention)."""
    frame = results_frame(joint_load_columns(state, params, external, method=method))
    frame.index = pd.Index(state.time, name="time_s")
    frame.attrs["method"] = method
    return frame


def joint_load_columns(state: ChainState, params: ChainParameters | None = None,
                       external: ExternalLoads | None = None, *, method: str = "kane") -> dict[str, np.ndarray]:
    """:func:`joint_loads` as column name -> (samples,) array, in :data:`COLUMNS` order."""
    params = params or state.params
    if params.geometry() != state.params.geometry():
        raise InputError("params", "segment lengths differ from those the chain state was computed with",
                         "compute the state with the same ChainParameters")
    if method not in METHODS:
        raise InputError("method", f"unknown method {method!r}", f"choose one of {', '.join(METHODS)}")
    loads = (external or ExternalLoads()).resolve(state)
    if method == "kane":
        raw = kane.evaluate(state, params, loads)
    else:
        raw = _from_reactions(state, newton_euler.joint_reactions(state, params, loads))
    for joint in ("elbow", "wrist"):
        raw[f"{joint}_force_n"] = np.sqrt(sum(raw[f"{joint}_force_{a}_n"] ** 2 for a in "xyz"))
    return {name: np.asarray(raw[name], dtype=float) for name, _ in COLUMNS}


def _from_reactions(state: ChainState, reactions) -> dict[str, np.ndarray]:
    """Body-axis components of the Newton-Euler joint reactions, by column name."""
    upper_arm, forearm, hand = (state.bodies[b] for b in ("upper_arm", "forearm", "hand"))
    fe = forearm.to_body(reactions["elbow"][0])
    fw = hand.to_body(reactions["wrist"][0])
    tb = upper_arm.to_body(reactions["shoulder"][1])
    tc = forearm.to_body(reactions["elbow"][1])
    td = hand.to_body(reactions["wrist"][1])
    out = {f"elbow_force_{a}_n": fe[:, i] for i, a in enumerate("xyz")}
    out.update({f"wrist_force_{a}_n": fw[:, i] for i, a in enumerate("xyz")})
    shoulder = ("external_rotation", "horizontal_adduction", "flexion")
    out.update({f"shoulder_torque_{name}_nm": tb[:, i] for i, name in enumerate(shoulder)})
    out.update({f"elbow_torque_{name}_nm": tc[:, i] for i, name in enumerate(("supination", "adduction", "flexion"))})
    out.update({"wrist_torque_ulnar_deviation_nm": td[:, 1], "wrist_torque_flexion_nm": td[:, 2]})
    return out


def listing_names() -> dict[str, str]:
    """Output column -> the listing's variable."""
    return dict(COLUMNS)
