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

import importlib

# Public name -> (submodule, its attribute).
_LAZY = {
    **{name: ("chain", name) for name in ("BodyKinematics", "ChainParameters", "ChainState", "PointKinematics",
                                         "chain_state", "chain_state_from_motion")},
    "SIGNAL_NAMES": ("columns", "SIGNAL_NAMES"), "SIGNALS": ("columns", "SIGNALS"),
    **{name: ("csvfile", name) for name in ("MotionTable", "read_csv", "write_csv")},
    "JointAngleHistory": ("spline", "JointAngleHistory"),
}

__all__ = list(_LAZY)


def __getattr__(name: str):
    if name not in _LAZY:
        raise AttributeError(f"module 'backhand.motion' has no attribute {name!r}")
    module, attribute = _LAZY[name]
    value = getattr(importlib.import_module(f"backhand.motion.{module}"), attribute)
    globals()[name] = value  # the next use is an ordinary attribute
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))
