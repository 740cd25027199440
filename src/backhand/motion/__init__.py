"""Joint-angle time histories and the kinematics of the prescribed (angle-driven) chain thorax -
upper arm - forearm - hand.

* :mod:`~backhand.motion.csvfile`: the joint-angle CSV format (docs/motion.md);
* :mod:`~backhand.motion.columns`: the fourteen joint inputs in their one order;
* :mod:`~backhand.motion.spline`: quintic smoothing splines, :class:`JointAngleHistory`;
* :mod:`~backhand.motion.rotations`: body-fixed 3-2-1 rotations over time;
* :mod:`~backhand.motion.chain`: the chain's kinematics, :func:`chain_state`;
* :mod:`~backhand.motion.racket_in_hand`: how the racket moves in the hand at impact.

The loads on the chain are :mod:`backhand.loads`; the trials that drive it, :mod:`backhand.trials`.
The names below are imported on first use (PEP 562), not with the package, so that a submodule
loads without scipy or sympy.
"""

from backhand.lazy import lazy_names

# Public name -> (submodule, its attribute).
_LAZY = {
    **{name: ("chain", name) for name in ("BodyKinematics", "ChainParameters", "ChainState", "PointKinematics",
                                         "chain_state", "chain_state_from_motion")},
    "SIGNAL_NAMES": ("columns", "SIGNAL_NAMES"), "SIGNALS": ("columns", "SIGNALS"),
    **{name: ("csvfile", name) for name in ("MotionTable", "read_csv", "write_csv")},
    "JointAngleHistory": ("spline", "JointAngleHistory"),
}

__all__ = list(_LAZY)

__getattr__, __dir__ = lazy_names(__name__, _LAZY)
