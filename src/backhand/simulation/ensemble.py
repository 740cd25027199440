"""How much the unknown motion matters: an ensemble of plausible reconstructions of one trial.

The bundled motions are reconstructed (docs/trials.md): the impact conditions are measured, the
joint-angle histories are not. Each ensemble member draws the reconstruction's uncertain inputs
within their documented uncertainty (:data:`UNCERTAINTY`; the priors' own standard deviations for
the literature priors), rebuilds the motion with :func:`backhand.motion.reconstruct.reconstruct`
(so every member meets the impact constraints: racket orientation and impact point at the ball,
impact-point velocity equal to the member's racket velocity), and runs the full backhand. The
loading measures are reported as their 5 %, 50 % and 95 % values over the members.

Nothing here looks at the thesis's output tables.
"""

from __future__ import annotations

import math
import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np

from backhand.errors import InputError
from backhand.motion.reconstruct import ImpactTargets, Prior, Priors, reconstruct
from backhand.motion.spline import JointAngleHistory
from backhand.motion.trials import Trial, trial_targets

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


def members(trial: Trial, n: int, seed: int = 0) -> list[Member]:
    """``n`` plausible reconstructions of ``trial``; the same seed gives the same members. Each
    member has its own random stream (seed, index), so members do not depend on one another."""
    if not (isinstance(n, int) and 1 <= n <= 1000):
        raise InputError("--ensemble", f"{n!r} is not an ensemble size", "give a whole number from 1 to 1000")
    targets = trial_targets(trial)

    def build(index: int) -> Member:
        rng = np.random.default_rng([seed, index])
        for attempt in range(1, MAX_ATTEMPTS + 1):
            drawn, priors = draw_inputs(targets, rng)
            try:
                rec = reconstruct(drawn, priors)
            except InputError:
                continue
            motion = JointAngleHistory(rec.time_s, rec.values, noise_sd=0.0,
                                       source=f"ensemble member {index} (seed {seed}), RECONSTRUCTED")
            return Member(index, drawn, priors, motion, attempt)
        raise InputError("--seed", f"ensemble member {index}: no reconstruction met the impact constraints in "
                         f"{MAX_ATTEMPTS} draws", "try another seed")

    with ThreadPoolExecutor(max_workers=os.cpu_count() or 1) as pool:
        return list(pool.map(build, range(n)))


def percentiles(values) -> list[float]:
    """``[p5, median, p95]`` (linear interpolation between members)."""
    return [float(v) for v in np.percentile(np.asarray(values, dtype=float), [5, 50, 95])]


def run_ensemble(trial: Trial, n: int, seed: int = 0, **prepare_kwargs) -> dict[str, Any]:
    """Solve ``n`` members on every core; the ranges and each member's loading measures."""
    from backhand.models.backhand import model
    from backhand.simulation.trial import prepare, simulate

    model("backhand-racket"), model("backhand-wobbling-mass")  # loaded once, before the threads
    built = members(trial, n, seed)
    setups = [prepare(trial.with_motion(m.motion, f"{trial.description} (ensemble member {m.index})"),
                      **prepare_kwargs) for m in built]
    with ThreadPoolExecutor(max_workers=os.cpu_count() or 1) as pool:
        results = list(pool.map(lambda s: simulate(s, no_ball_baseline=False), setups))
    rows = []
    for m, result in zip(built, results, strict=True):
        s = result.summary
        rows.append({"member": m.index, "attempts": m.attempts, **{key: s[key] for key in MEASURES.values()},
                     "racket_velocity_m_s": list(m.targets.racket_velocity_m_s),
                     "torque_limits_exceeded": s["torque_limits_exceeded"]})
    out: dict[str, Any] = {key: percentiles([r[measure] for r in rows]) for key, measure in MEASURES.items()}
    # MPST, MFET and MWMF are signed peaks, and members may peak with either sign: their sizes too.
    for key, measure in MEASURES.items():
        if measure != "mijf_n":
            out[key.replace("_range_", "_magnitude_range_")] = percentiles([abs(r[measure]) for r in rows])
    out["ensemble"] = {"members": n, "seed": seed, "percentiles": [5, 50, 95],
                       "uncertainty": {k: {"value": v, "source": why} for k, (v, why) in UNCERTAINTY.items()},
                       "priors": "each literature prior's mean drawn from its own sd (motion.reconstruct.Priors), "
                                 f"cut at {CLIP_SD:g} sd",
                       "runs": rows}
    return out
