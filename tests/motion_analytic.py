"""A smooth analytic motion with exact derivatives, for the motion tests."""

import numpy as np

from backhand.motion.columns import N_SIGNALS


def analytic_motion(t, seed=0, scale=1.0):
    """q_i(t) = a_i + b_i sin(w_i t + p_i) and its exact first two derivatives, (m, 14) each."""
    rng = np.random.default_rng(seed)
    a = rng.uniform(-1.0, 1.0, N_SIGNALS)
    b = scale * rng.uniform(0.2, 0.8, N_SIGNALS)
    w = rng.uniform(2.0, 12.0, N_SIGNALS)
    p = rng.uniform(0.0, 2 * np.pi, N_SIGNALS)
    a[:3] *= 0.3  # thorax translation in metres
    b[:3] *= 0.3
    arg = np.outer(t, w) + p
    return a + b * np.sin(arg), b * w * np.cos(arg), -b * w**2 * np.sin(arg)
