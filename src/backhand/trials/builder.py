"""Rebuilding the bundled trials' motion files: ``python -m backhand.trials.builder``.

Each trial file's impact conditions go through :func:`backhand.trials.reconstruct.reconstruct`
(the constrained method) and the result is written as the trial's motion CSV, labelled
RECONSTRUCTED. The six trials are rebuilt in parallel processes (about 15 s each on a quiet core).
"""

from __future__ import annotations

import math
from pathlib import Path

from backhand.motion.csvfile import write_csv
from backhand.trials.reconstruct import BUILDER_VERSION, Priors, reconstruct
from backhand.trials.trial_file import TRIAL_NUMBERS, load_trial, trial_targets


def write_trial_motion(trial, folder: str | Path | None = None, priors: Priors | None = None,
                       report: dict | None = None) -> Path:
    """Rebuild one bundled trial's motion CSV from its trial file; returns the path written.
    ``report``, if given, receives the reconstruction's account of the statements (its ``info``)."""
    targets = trial_targets(trial)
    rec = reconstruct(targets, priors)
    if report is not None:
        report.update(rec.info | {"impact_values": rec.impact_values.tolist()})
    folder = Path(folder) if folder else Path(__file__).resolve().parents[1] / "presets" / "data" / "trials"
    path = folder / f"trial-{trial.number:02d}-motion.csv"
    metadata = {
        "trial": str(trial.number),
        "reconstructed": "true",
        "description": (f"RECONSTRUCTED joint-angle histories of trial {trial.number}, not measured data: "
                        "built "
                        f"by backhand.trials.reconstruct (builder version {BUILDER_VERSION}, constrained) from "
                        "the impact conditions of Tables 4.1, 4.8 and 6.3, the listing's grip frame and ball "
                        "position, chapter 2's joint kinematics and the statements of 2.2.7, 6.2.5 and 6.3.4 "
                        "(backhand.trials.constraints); see docs/trials.md"),
        "impact_time_s": "0",
    }
    write_csv(path, rec.time_s, rec.values, metadata, angle_unit="deg", digits=10)
    return path


def _write_number(number: int, folder) -> tuple[Path, dict, dict]:
    trial = load_trial(number, with_motion=False)
    constrained: dict = {}
    path = write_trial_motion(trial, folder, report=constrained)
    prior_only = reconstruct(trial_targets(trial), method="priors")
    return path, prior_only.info | {"impact_values": prior_only.impact_values.tolist()}, constrained


def rebuild(folder: str | Path | None = None) -> list[tuple[Path, dict, dict]]:
    """Rebuild every bundled trial's motion CSV; per trial the path and the prior-only and
    constrained reconstructions' accounts of the statements."""
    import multiprocessing
    import os
    from concurrent.futures import ProcessPoolExecutor

    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=min(len(TRIAL_NUMBERS), os.cpu_count() or 1), mp_context=context) as pool:
        return list(pool.map(_write_number, TRIAL_NUMBERS, [folder] * len(TRIAL_NUMBERS)))


def write_all(folder: str | Path | None = None) -> list[Path]:
    """Rebuild every bundled trial's motion CSV."""
    return [path for path, _, _ in rebuild(folder)]


def statements_table(rows: list[tuple[Path, dict, dict]]) -> str:
    """Markdown: per trial, the statements' measures of the prior-only -> constrained motions."""
    from backhand.motion.columns import INDEX

    def cell(prior: dict, constrained: dict, key: str, digits: int = 1) -> str:
        a, b = prior["constraint_measures"][key], constrained["constraint_measures"][key]
        return f"{a:.{digits}f} -> {b:.{digits}f}"

    def angle(info: dict, name: str) -> float:
        return math.degrees(info["impact_values"][INDEX[name]])

    lines = ["| trial | racket-forearm angle at 7 ms (deg) | swing strength ratio, max | same, 10 ms before impact "
             "| wrist flexion after 20 ms (deg) | elbow flexion at impact (deg) "
             "| wrist ulnar deviation at impact (deg) |",
             "|---|---|---|---|---|---|---|"]
    for number, (_, prior, constrained) in zip(TRIAL_NUMBERS, rows, strict=True):
        lines.append(
            f"| {number} | {cell(prior, constrained, 'racket_forearm_angle_deg')} "
            f"| {cell(prior, constrained, 'swing_strength_ratio_max', 2)} "
            f"| {cell(prior, constrained, 'swing_strength_ratio_before_impact_max', 2)} "
            f"| {cell(prior, constrained, 'wrist_flexion_after_impact_deg')} "
            f"| {angle(prior, 'elbow_flexion'):.1f} -> {angle(constrained, 'elbow_flexion'):.1f} "
            f"| {angle(prior, 'wrist_ulnar_deviation'):.1f} -> {angle(constrained, 'wrist_ulnar_deviation'):.1f} |")
    return "\n".join(lines)


if __name__ == "__main__":  # python -m backhand.trials.builder: rebuild the bundled motion files
    built = rebuild()
    for written, _, _ in built:
        print(written)
    print(statements_table(built))
