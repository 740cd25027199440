"""Joint-angle time histories and the prescribed (angle-driven) chain thorax - upper arm - forearm - hand.

* :mod:`~backhand.motion.csvfile`: the joint-angle CSV format (docs/motion.md);
* :mod:`~backhand.motion.spline`: quintic smoothing splines, :class:`JointAngleHistory`;
* :mod:`~backhand.motion.chain`: the chain's kinematics, :func:`chain_state`;
* :mod:`~backhand.motion.loads`: net joint torques and internal joint forces, :func:`joint_loads`
  (Kane's method with auxiliary speeds, checked by Newton-Euler);
* :mod:`~backhand.motion.trials`: the six bundled, RECONSTRUCTED trials, :func:`load_trial`.
"""

from backhand.motion.chain import (
    BodyKinematics,
    ChainParameters,
    ChainState,
    PointKinematics,
    chain_state,
    chain_state_from_motion,
)
from backhand.motion.columns import SIGNAL_NAMES, SIGNALS
from backhand.motion.csvfile import MotionTable, read_csv, write_csv
from backhand.motion.external import Couple, ExternalLoads, PointForce
from backhand.motion.loads import COLUMNS as JOINT_LOAD_COLUMNS
from backhand.motion.loads import joint_loads
from backhand.motion.spline import JointAngleHistory
from backhand.motion.trials import TRIAL_NUMBERS, GripParameters, Trial, load_trial

__all__ = [
    "SIGNALS", "SIGNAL_NAMES", "JOINT_LOAD_COLUMNS", "TRIAL_NUMBERS",
    "BodyKinematics", "ChainParameters", "ChainState", "PointKinematics",
    "chain_state", "chain_state_from_motion",
    "MotionTable", "read_csv", "write_csv", "JointAngleHistory",
    "Couple", "ExternalLoads", "PointForce", "joint_loads",
    "GripParameters", "Trial", "load_trial",
]
