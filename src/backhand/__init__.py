"""backhand: the ball-racket-arm impact of a one-handed tennis backhand, and what it does to the elbow.

The model follows Glynn (2007), *A 3D subject-specific simulation model of one-handed tennis
backhand groundstrokes* (Loughborough University); see the documentation for where this package
follows the thesis's text, where its Autolev listing, and why.
"""

__version__ = "0.1.0"

from backhand.errors import InputError  # noqa: E402

__all__ = ["InputError", "__version__"]
