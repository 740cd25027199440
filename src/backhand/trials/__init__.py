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

from backhand.lazy import lazy_names

# Public name -> (submodule, its attribute).
_LAZY = {name: ("trial_file", name) for name in ("TRIAL_NUMBERS", "GripParameters", "Trial", "load_trial",
                                                  "load_trial_file")}

__all__ = list(_LAZY)

__getattr__, __dir__ = lazy_names(__name__, _LAZY)
