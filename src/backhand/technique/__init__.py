"""Technique as parameters (docs/technique.md): a trial's swing changed by named variables at
impact (:mod:`.variables`), each joint's change a quintic that keeps the swing smooth and the other
joints keeping the racket's state at impact (:mod:`.swing`), within the player's strength before
impact; one-at-a-time studies (:mod:`.study`) and an optimisation (:mod:`.optimise`) over them."""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from backhand.errors import InputError
from backhand.technique.swing import (
    PerturbedMotion,
    check_strength,
    compensated_changes,
    pre_impact_margins,
    reach_s,
)
from backhand.technique.variables import VARIABLES, check_value, variable

__all__ = ["ShiftedMotion", "TechniqueSetup", "impact_offset", "starting_values", "technique_setup"]


@dataclass(frozen=True)
class ShiftedMotion:
    """The swing met ``shift_s`` later (positive) or earlier: the motion at ``t + shift_s``."""

    base: object
    shift_s: float

    def __getattr__(self, name):
        return getattr(self.base, name)

    @property
    def time_range(self) -> tuple[float, float]:
        lo, hi = self.base.time_range
        return lo - self.shift_s, hi - self.shift_s

    def evaluate(self, t):
        return self.base.evaluate(np.asarray(t, dtype=float) + self.shift_s)


@dataclass(frozen=True)
class TechniqueSetup:
    setup: Any  # the prepared run (backhand.simulation.setup.Setup)
    changes: dict[str, float]  # the variables, in their units
    joint_changes: dict[str, tuple[float, float]]  # every joint's (angle, rate) change at impact, SI
    kept_within: dict[str, float]  # what the racket's kept state misses by
    strength_ratios: dict[str, float]  # the swing's largest demand before impact, per joint torque


def impact_offset(trial, params) -> np.ndarray:
    """The impact point in the hand's axes (the racket rigid in the hand at impact)."""
    from backhand.trials.reconstruct import impact_point_offset
    from backhand.trials.trial_file import trial_targets

    try:
        return impact_point_offset(trial_targets(trial), params)
    except InputError:  # a user's grip frame: the hand's centre stands in for the impact point
        return params.com_offset("hand")


def starting_values(base, names) -> list[float]:
    """Each variable's value in the trial's own run: no change for a joint or the timing, the
    run's own parameter value (within the variable's bounds) for a grip variable."""
    out = []
    for name in names:
        var = VARIABLES[name]
        value = float(base.parameters[var.target]) if var.kind == "parameter" else 0.0
        out.append(min(max(value, var.bounds[0]), var.bounds[1]))
    return out


def technique_setup(base, changes: dict[str, float], *, keep: bool = True) -> TechniqueSetup:
    """``base`` (a prepared Setup) with the technique ``changes`` ({variable: value in its unit});
    with ``keep`` the joint changes keep the racket's state at impact. Refused: a value outside its
    variable's bounds, a racket state that cannot be kept, a swing beyond the player's strength."""
    changes = {name: check_value(variable(name, "technique"), float(value)) for name, value in changes.items()
               if value != 0.0 or variable(name, "technique").kind == "parameter"}
    if not changes:  # no change: the run itself, to the bit
        ratios = pre_impact_margins(base.trial.motion, base.chain, base.trial.racket, base.strength)
        return TechniqueSetup(base, {}, {}, {}, ratios)
    trial, params = base.trial, base.chain
    motion = trial.motion
    timing = changes.get("impact_timing_ms", 0.0)
    if timing:
        motion = ShiftedMotion(motion, timing * 1e-3)
    asked = {}
    for name, value in changes.items():
        var = VARIABLES[name]
        if var.kind in ("angle", "rate"):
            angle, rate = asked.get(var.target, (0.0, 0.0))
            asked[var.target] = (angle + var.to_si(value), rate) if var.kind == "angle" else (angle,
                                                                                             rate + var.to_si(value))
    joint_changes, misses = compensated_changes(motion, asked, params, impact_offset(trial, params), keep=keep)
    perturbed = PerturbedMotion(motion, joint_changes, reach_s(motion)) if joint_changes else motion
    baseline = pre_impact_margins(trial.motion, params, trial.racket, base.strength)
    ratios = pre_impact_margins(perturbed, params, trial.racket, base.strength)
    check_strength(ratios, baseline)
    overrides = {VARIABLES[n].target: v for n, v in changes.items() if VARIABLES[n].kind == "parameter"}
    described = ", ".join(f"{n} {v:+g}" for n, v in changes.items())
    setup = replace(base, trial=trial.with_motion(perturbed, f"{trial.description} (technique: {described})"),
                    parameters=base.parameters.with_overrides(overrides) if overrides else base.parameters)
    return TechniqueSetup(setup, changes, joint_changes, misses, ratios)

