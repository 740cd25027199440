"""The player's preparation for impact (docs/arm.md, "The preparation for impact"): co-contraction
and grip force as functions of time, and the grip's stiffness as the grip force sets it.

Each rises from its baseline at its onset (ms from impact, at or before it) along a quintic over its
rise time to its level, and stays there::

    x(t) = x_base + (x_level - x_base) S((t - t_onset) / t_rise),   S(w) = w^3 (10 - 15 w + 6 w^2)

The co-contraction's level is ``options.co_contraction``, the grip force's
``preparation.grip_force_n``. The grip's spring and handle-torsion stiffnesses are the trial's
(Table 4.7) times the grip force at impact over the force at which that grip was identified
(``preparation.grip_reference_force_n``): active muscle's stiffness is proportional to its force
(Rack & Westbury 1974; Cui et al. 2008), as is a soft tissue's with an exponential stress-strain
law (Fung 1967). Dampings take the square root of the factor, which keeps each spring-damper's
damping ratio. The grip's stiffness is held at its impact value through the 50 ms window (a
parameter of the compiled model): the grip's force changes over tens of milliseconds.
``options.grip_tightness`` ``loose``, ``normal``, ``tight`` are shortcuts for 20, 40 and 80 N at
impact (Knudson 1991a's intermediate and advanced players, and twice the latter).
"""

from __future__ import annotations

import math

import numpy as np

GRIP_TIGHTNESS_N = {"loose": 20.0, "normal": 40.0, "tight": 80.0}
GRIP_STIFFNESSES = ("grip.hypothenar_stiffness_n_m", "grip.thenar_stiffness_n_m", "grip.torsion_stiffness_nm_rad")
GRIP_DAMPINGS = ("grip.hypothenar_damping_ns_m2", "grip.thenar_damping_ns_m2", "grip.torsion_damping_nms_rad")


def quintic_up(w):
    w = np.clip(w, 0.0, 1.0)
    return w**3 * (10 - 15 * w + 6 * w**2)


def rise(time_s, baseline: float, level: float, onset_ms: float, rise_ms: float):
    """The preparation's law at ``time_s`` (s from impact)."""
    w = (np.asarray(time_s, dtype=float) * 1e3 - onset_ms) / rise_ms
    return baseline + (level - baseline) * quintic_up(w)


def co_contraction(parameters, time_s):
    """The antagonists' activation at ``time_s`` (s from impact)."""
    return rise(time_s, parameters["preparation.co_contraction_baseline"], parameters["options.co_contraction"],
                parameters["preparation.co_contraction_onset_ms"], parameters["preparation.co_contraction_rise_ms"])


def grip_force(parameters, time_s):
    """The grip force (N) of the preparation at ``time_s``."""
    return rise(time_s, parameters["preparation.grip_force_baseline_n"], parameters["preparation.grip_force_n"],
                parameters["preparation.grip_onset_ms"], parameters["preparation.grip_rise_ms"])


def grip_force_at_impact(parameters) -> float:
    """The grip force at impact: the tightness shortcut's, else the preparation's."""
    tightness = parameters["options.grip_tightness"]
    if tightness in GRIP_TIGHTNESS_N:
        return GRIP_TIGHTNESS_N[tightness]
    return float(grip_force(parameters, 0.0))


def grip_factor(parameters) -> float:
    """The factor on the trial's grip stiffnesses."""
    return grip_force_at_impact(parameters) / parameters["preparation.grip_reference_force_n"]


def scaled_grip(values: dict[str, float], factor: float) -> dict[str, float]:
    """The grip's stiffnesses times ``factor`` and its dampings times its square root."""
    return ({k: values[k] * factor for k in GRIP_STIFFNESSES}
            | {k: values[k] * math.sqrt(factor) for k in GRIP_DAMPINGS})
