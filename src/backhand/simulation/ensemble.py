"""How much the unknown motion matters: an ensemble of plausible reconstructions of one trial.

The bundled motions are reconstructed (docs/trials.md): the impact conditions are measured, the
joint-angle histories are not. Each ensemble member draws the reconstruction's uncertain inputs
within their documented uncertainty (:data:`UNCERTAINTY`; the priors' own standard deviations for
the literature priors), rebuilds the motion with :func:`backhand.trials.reconstruct.reconstruct`
as a constrained reconstruction (so every member meets the impact conditions: racket orientation
and impact point at the ball, impact-point velocity equal to the member's racket velocity; and the
statements of :mod:`backhand.trials.constraints` to within :data:`ACCEPT_EXCESS` tolerances, else
it is redrawn), and runs the full backhand. The
loading measures are reported as their 5 %, 50 % and 95 % values over the members.

Nothing here looks at the thesis's output tables.
"""

from __future__ import annotations

import math
import multiprocessing
import os
import sys
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor, as_completed
from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np

from backhand.errors import InputError
from backhand.motion.spline import JointAngleHistory
from backhand.presets.players import TRIAL, canonical
from backhand.trials.reconstruct import ImpactTargets, Prior, Priors, reconstruct
from backhand.trials.trial_file import Trial, trial_targets

DEG = math.pi / 180.0
CLIP_SD = 2.0  # draws are normal, cut at two standard deviations: no member rests on a tail value
MAX_ATTEMPTS = 5  # redraws when no arm pose reaches a member's impact point

# Uncertainty of the measured impact conditions (assumed sizes; the thesis gives none).
UNCERTAINTY = {
    "racket_velocity_m_s": (0.5, "racket velocity at impact, per component: about 2 % of the speed, "
                                 "typical of marker-based velocities at 200 Hz (assumed)"),
    "face_angle_rad": (3.0 * DEG, "face tilt and yaw: our reading of Table 6.3's Vicon angles (assumed)"),
    "profile_peak_s": (0.005, "timing of each joint's peak rate before impact (assumed)"),
    "profile_width_scale": (0.2, "relative width of each joint's rate profile (assumed)"),
    "wrist_flexion_after_impact": (1.0, "the forced wrist flexion after impact: 0 to twice the trial's "
                                        "assumed size, uniform (2.2.7, Knudson 2004)"),
}
MEASURES = {"mpst_range_nm": "mpst_nm", "mijf_range_n": "mijf_n", "mfet_range_nm": "mfet_nm",
            "mwmf_range_n": "mwmf_n"}


@dataclass(frozen=True)
class Member:
    """One plausible reconstruction: what was drawn, and the motion built from it."""

    index: int
    targets: ImpactTargets
    priors: Priors
    motion: JointAngleHistory
    attempts: int
    constraint_excess: dict[str, float]
    constraint_measures: dict[str, float]


def _clipped_normal(rng: np.random.Generator, size=None) -> np.ndarray | float:
    return np.clip(rng.standard_normal(size), -CLIP_SD, CLIP_SD)


def draw_inputs(targets: ImpactTargets, rng: np.random.Generator) -> tuple[ImpactTargets, Priors]:
    """One draw of the reconstruction's uncertain inputs around ``targets`` and the default priors."""
    base = Priors()
    changes: dict[str, Any] = {}
    for f in fields(Priors):
        value = getattr(base, f.name)
        if isinstance(value, Prior):  # the true value is anywhere the prior allows: draw its mean
            changes[f.name] = replace(value, mean=value.mean + value.sd * float(_clipped_normal(rng)))
    peak_sd = UNCERTAINTY["profile_peak_s"][0]
    width_sd = UNCERTAINTY["profile_width_scale"][0]
    changes["profile_peak_s"] = tuple(min(0.0, p + peak_sd * float(_clipped_normal(rng)))
                                      for p in base.profile_peak_s)
    changes["profile_width_s"] = tuple(w * (1 + width_sd * float(_clipped_normal(rng)))
                                       for w in base.profile_width_s)
    priors = replace(base, **changes)
    velocity_sd, face_sd = UNCERTAINTY["racket_velocity_m_s"][0], UNCERTAINTY["face_angle_rad"][0]
    drawn = replace(
        targets,
        racket_velocity_m_s=tuple(np.asarray(targets.racket_velocity_m_s) + velocity_sd * _clipped_normal(rng, 3)),
        face_tilt_rad=targets.face_tilt_rad + face_sd * float(_clipped_normal(rng)),
        face_yaw_rad=targets.face_yaw_rad + face_sd * float(_clipped_normal(rng)),
        wrist_flexion_after_impact_rad=targets.wrist_flexion_after_impact_rad * float(rng.uniform(0.0, 2.0)),
    )
    return drawn, priors


# Plausible: no statement broken by more than five tolerances (in line within 30 deg, strength
# ratios within 1.25, the wrist extending no faster than 2.5 rad/s before impact).
ACCEPT_EXCESS = 5.0


def _build_member(trial_targets_, seed: int, index: int) -> Member:
    """One member from its own random stream (seed, index), so members do not depend on one another."""
    rng = np.random.default_rng([seed, index])
    for attempt in range(1, MAX_ATTEMPTS + 1):
        drawn, priors = draw_inputs(trial_targets_, rng)
        try:
            rec = reconstruct(drawn, priors)
        except InputError:
            continue
        excess = rec.info["constraint_excess"]
        if max(excess.values()) > ACCEPT_EXCESS:
            continue
        motion = JointAngleHistory(rec.time_s, rec.values, noise_sd=0.0,
                                   source=f"ensemble member {index} (seed {seed}), RECONSTRUCTED")
        return Member(index, drawn, priors, motion, attempt, excess, rec.info["constraint_measures"])
    raise InputError("--seed", f"ensemble member {index}: no reconstruction met the constraints in "
                     f"{MAX_ATTEMPTS} draws", "try another seed")


def members(trial: Trial, n: int, seed: int = 0, progress: bool = False) -> list[Member]:
    """``n`` plausible reconstructions of ``trial``; the same seed gives the same members. Each is
    a constrained reconstruction (:mod:`backhand.trials.constraints`) of its own draw; the
    members are built in worker processes (the reconstruction is numpy-bound)."""
    if not (isinstance(n, int) and 1 <= n <= 1000):
        raise InputError("--ensemble", f"{n!r} is not an ensemble size", "give a whole number from 1 to 1000")
    targets = trial_targets(trial)
    workers = min(n, os.cpu_count() or 1)
    if workers == 1:
        return [_build_member(targets, seed, i) for i in _progress(range(n), n, progress)]
    context = multiprocessing.get_context("spawn")  # no forked copies of the parent's threads
    with ProcessPoolExecutor(max_workers=workers, mp_context=context) as pool:
        futures = [pool.submit(_build_member, targets, seed, i) for i in range(n)]
        for _ in _progress(as_completed(futures), n, progress):
            pass
        return [f.result() for f in futures]


def _progress(iterable, total: int, show: bool):
    if not show:
        return iterable
    from tqdm import tqdm

    return tqdm(iterable, total=total, desc="reconstructing ensemble members", unit="member", file=sys.stderr)


def percentiles(values) -> list[float]:
    """``[p5, median, p95]`` (linear interpolation between members)."""
    return [float(v) for v in np.percentile(np.asarray(values, dtype=float), [5, 50, 95])]


def refuse_player_level(overrides: dict | None) -> None:
    """An ensemble perturbs the trial's own reconstruction; a player level rebuilds the swing from the
    trial's targets, which would undo each member: the two are refused together."""
    level = (overrides or {}).get("options.player_level", TRIAL)
    if canonical(level) != TRIAL:
        raise InputError("--ensemble", f"an ensemble perturbs the trial's own reconstruction; options.player_level "
                         f"{level!r} rebuilds the swing instead", "drop one of --ensemble and the player level")


def run_ensemble(trial: Trial, n: int, seed: int = 0, progress: bool = False, built: list[Member] | None = None,
                 **prepare_kwargs) -> dict[str, Any]:
    """Solve ``n`` members on every core; the ranges and each member's loading measures.
    ``built``: members already made by :func:`members` for this trial, size and seed (a study
    that strikes one ensemble at several impact points reconstructs it once)."""
    from backhand.simulation.trial import load_models, prepare, simulate

    refuse_player_level(prepare_kwargs.get("overrides"))
    if built is None:
        built = members(trial, n, seed, progress)
    elif len(built) != n:
        raise InputError("built", f"{len(built)} members given for an ensemble of {n}", "pass members(trial, n, seed)")
    setups = [prepare(trial.with_motion(m.motion, f"{trial.description} (ensemble member {m.index})"),
                      **prepare_kwargs) for m in built]
    load_models(setups[0])  # once, before the threads
    with ThreadPoolExecutor(max_workers=os.cpu_count() or 1) as pool:
        results = list(pool.map(lambda s: simulate(s, no_ball_baseline=False), setups))
    rows = []
    for m, result in zip(built, results, strict=True):
        s = result.summary
        rows.append({"member": m.index, "attempts": m.attempts, **{key: s[key] for key in MEASURES.values()},
                     "racket_velocity_m_s": list(m.targets.racket_velocity_m_s),
                     "torque_limits_exceeded": s["torque_limits_exceeded"],
                     "constraint_excess": m.constraint_excess, "constraint_measures": m.constraint_measures})
    out: dict[str, Any] = {key: percentiles([r[measure] for r in rows]) for key, measure in MEASURES.items()}
    # MPST, MFET and MWMF are signed peaks, and members may peak with either sign: their sizes too.
    for key, measure in MEASURES.items():
        if measure != "mijf_n":
            out[key.replace("_range_", "_magnitude_range_")] = percentiles([abs(r[measure]) for r in rows])
    out["ensemble"] = {"members": n, "seed": seed, "percentiles": [5, 50, 95],
                       "uncertainty": {k: {"value": v, "source": why} for k, (v, why) in UNCERTAINTY.items()},
                       "priors": "each literature prior's mean drawn from its own sd (trials.reconstruct.Priors), "
                                 f"cut at {CLIP_SD:g} sd",
                       "constraints": "each member is a constrained reconstruction (trials.constraints); members "
                                      f"breaking a statement by more than {ACCEPT_EXCESS:g} tolerances are redrawn",
                       "runs": rows}
    return out
