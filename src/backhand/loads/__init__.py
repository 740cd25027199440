"""The loads on the prescribed chain: net joint torques and resultant joint forces.

* :mod:`~backhand.loads.chain_loads`: :func:`joint_loads`, the entry point;
* :mod:`~backhand.loads.kane` and :mod:`~backhand.loads.kane_derivation`: Kane's method with
  auxiliary speeds, derived symbolically and shipped as generated numpy code;
* :mod:`~backhand.loads.newton_euler`: the recursive Newton-Euler pass that checks it;
* :mod:`~backhand.loads.external`: the forces and couples the free bodies put on the bones;
* :mod:`~backhand.loads.held_racket`: the racket as one rigid body in the hand (the swing's loads);
* :mod:`~backhand.loads.strength_check`: joint torques against the subject's maximum voluntary
  torques (thesis 6.2.5).

The names below are imported on first use (PEP 562), not with the package.
"""

from backhand.lazy import lazy_names

# Public name -> (submodule, its attribute).
_LAZY = {
    **{name: ("external", name) for name in ("Couple", "ExternalLoads", "PointForce")},
    "JOINT_LOAD_COLUMNS": ("chain_loads", "COLUMNS"), "joint_loads": ("chain_loads", "joint_loads"),
}

__all__ = list(_LAZY)

__getattr__, __dir__ = lazy_names(__name__, _LAZY)
