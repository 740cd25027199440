"""The trials that drive the chain: the six bundled ones and the user's own.

* :mod:`~backhand.trials.trial_file`: a trial's impact conditions, grip and motion, from a bundled
  preset or a trial file, :func:`load_trial`;
* :mod:`~backhand.trials.reconstruct`: the reconstruction of the bundled trials' joint angles
  from their impact conditions, with :mod:`~backhand.trials.constraints` (what the thesis says
  about the motion) and its priors;
* :mod:`~backhand.trials.builder`: rebuilds the bundled motion files
  (``python -m backhand.trials.builder``);
* :mod:`~backhand.trials.player_swing`: a player level's swing, rebuilt from the trial's.

The names below are imported on first use (PEP 562): loading a trial does not import the
reconstruction's optimiser.
"""

import importlib

# Public name -> (submodule, its attribute).
_LAZY = {name: ("trial_file", name) for name in ("TRIAL_NUMBERS", "GripParameters", "Trial", "load_trial",
                                                  "load_trial_file")}

__all__ = list(_LAZY)


def __getattr__(name: str):
    if name not in _LAZY:
        raise AttributeError(f"module 'backhand.trials' has no attribute {name!r}")
    module, attribute = _LAZY[name]
    value = getattr(importlib.import_module(f"backhand.trials.{module}"), attribute)
    globals()[name] = value  # the next use is an ordinary attribute
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))
