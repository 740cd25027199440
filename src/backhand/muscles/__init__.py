"""The forearm's muscles (docs/muscles.md): musculotendon paths as fitted polynomials of the joint
angles (:mod:`.paths`, fitted to an OpenSim model by :mod:`.osim`), De Groote et al. 2016's Hill-type
muscle (:mod:`.hill`), the units of a run (:mod:`.model`) scaled to the player (:mod:`.scaling`),
and the sharing of each instant's net torques among them (:mod:`.sharing`, :mod:`.analysis`)."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np

from backhand.muscles.analysis import SHARED, MotionState, motion_state, muscle_analysis, shared_torques
from backhand.muscles.model import BUNDLED, MuscleSet, model_muscles, muscle_set, read_path_file
from backhand.muscles.scaling import strength_factors

__all__ = ["MuscleSet", "RunMuscles", "SHARED", "muscle_set", "prepare_muscles", "run_muscles", "strength_factors"]


@lru_cache(maxsize=16)
def scaled_muscles(values: tuple, forearm_length_m: float, strength: str | None, model: str = BUNDLED
                   ) -> tuple[MuscleSet, dict]:
    """The run's units scaled to the player, and the strength factors (built once per set of
    values: a sweep's runs share them). ``model``: the bundled units, or an OpenSim model whose
    muscles replace theirs (architecture and fitted paths; the rest stay)."""
    values, fitted = dict(values), None
    if model != BUNDLED:
        from backhand.muscles.osim import user_model

        replaced, path_file = user_model(model, model_muscles())
        values |= replaced
        fitted = read_path_file(path_file)
    muscles = muscle_set(values, forearm_length_m, fitted)
    factors = strength_factors(muscles, strength)
    return muscles.with_forces(factors), factors


@dataclass(frozen=True)
class RunMuscles:
    """One run's units, scaled to its player, and what they need from its motion alone: made
    (:func:`prepare_muscles`) as soon as the motion is known, then run on the run's torques."""

    muscles: MuscleSet
    factors: dict
    free: tuple[str, ...]  # the torque-driven joints (their generators' torques are shared)
    time_s: np.ndarray
    q: np.ndarray
    rates: np.ndarray
    floor: np.ndarray
    motion: MotionState


def prepare_muscles(parameters, forearm_length_m: float, strength: str | None, time_s: np.ndarray, q: np.ndarray,
                    rates: np.ndarray, floor: np.ndarray) -> RunMuscles:
    """``q``, ``rates`` (n, 4) the chain's elbow flexion, forearm supination, wrist flexion and
    ulnar deviation; ``floor`` the antagonists' co-contraction at each sample."""
    values = parameters.section("muscles")
    model = values.pop("model", BUNDLED)
    muscles, factors = scaled_muscles(tuple(values.items()), forearm_length_m, strength, model)
    free = tuple(parameters["options.torque_driven_joints"]) if parameters["options.arm"] == "torque-driven" else ()
    return RunMuscles(muscles, factors, free, time_s, q, rates, floor, motion_state(muscles, q, rates, time_s, floor))


def run_muscles(run: RunMuscles, series: dict) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """One run's muscle series and summary; ``series`` the run's columns (its net or generator
    torques)."""
    muscles = run.muscles
    columns, summary = muscle_analysis(muscles, run.q, run.rates, run.time_s, shared_torques(series, run.free),
                                       run.floor, run.motion)
    summary["muscle_strength_scale"] = dict(run.factors)
    summary["muscle_length_scale"] = muscles.length_scale
    ecrb_fit = muscles.path_errors.get("ecrb")
    if ecrb_fit:
        summary["ecrb_path_fit_mm"] = ecrb_fit
    return columns, summary
