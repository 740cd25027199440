"""backhand: the ball-racket-arm impact of a one-handed tennis backhand, and what it does to the elbow.

The model follows Glynn (2007), *A 3D subject-specific simulation model of one-handed tennis
backhand groundstrokes* (Loughborough University); see the documentation for where this package
follows the thesis's text, where its Autolev listing, and why.

The few things a newcomer needs are here at the top (docs/python.md walks through them)::

    import backhand
    result = backhand.simulate(36)                 # trial 36, its racket and point, 50 ms
    result.summary["mijf_n"], result.series        # the loading measures, the time series
    backhand.parameters(36)                        # every parameter path, value, unit, source
    backhand.experiments.stringbed_impact("lm8-57", (0, 1), speed=30.0)

They are imported on first use, not here: ``import backhand`` loads no numerical library.
"""

from backhand.errors import InputError
from backhand.lazy import lazy_names
from backhand.version import __citation__, __version__

# Public name -> (module, attribute in it; None for the module itself). Kept as text so that
# nothing heavy is imported until a name is used (PEP 562's module __getattr__).
_LAZY = {
    "simulate": ("backhand.api", "simulate"),
    "parameters": ("backhand.api", "parameter_table"),
    "load_trial": ("backhand.api", "load_trial"),
    "load_racket": ("backhand.presets.racket", "load_racket"),
    "experiments": ("backhand.simulation.experiments", None),
    "Problem": ("backhand.mechanics.problem", "Problem"),
    "solve": ("backhand.mechanics.problem", "solve"),
    "solve_batch": ("backhand.mechanics.problem", "solve_batch"),
    "write_outputs": ("backhand.report.run_folder", "write_outputs"),
    "sweep": ("backhand.api", "sweep"),
}

__all__ = ["InputError", "__citation__", "__version__", *_LAZY]

__getattr__, __dir__ = lazy_names(__name__, _LAZY)
