"""Rebuilding the bundled trials' motion files: ``python -m backhand.motion.trial_builder``.

Each trial file's impact conditions go through :func:`backhand.motion.reconstruct.reconstruct`
(the constrained method) and the result is written as the trial's motion CSV, labelled
RECONSTRUCTED. The six trials are rebuilt in parallel processes (about 15 s each on a quiet core).
"""

from __future__ import annotations

from pathlib import Path

from backhand.motion.csvfile import write_csv
from backhand.motion.reconstruct import BUILDER_VERSION, Priors, reconstruct
from backhand.motion.trials import TRIAL_NUMBERS, load_trial, trial_targets


def write_trial_motion(trial, folder: str | Path | None = None, priors: Priors | None = None) -> Path:
    """Rebuild one bundled trial's motion CSV from its trial file; returns the path written."""
    targets = trial_targets(trial)
    rec = reconstruct(targets, priors)
    folder = Path(folder) if folder else Path(__file__).resolve().parents[1] / "parameters" / "presets" / "trials"
    path = folder / f"trial-{trial.number:02d}-motion.csv"
    metadata = {
        "trial": str(trial.number),
        "reconstructed": "true",
        "description": (f"RECONSTRUCTED joint-angle histories of trial {trial.number}, not measured data: "
                        "built "
                        f"by backhand.motion.reconstruct (builder version {BUILDER_VERSION}, constrained) from "
                        "the impact conditions of Tables 4.1, 4.8 and 6.3, the listing's grip frame and ball "
                        "position, chapter 2's joint kinematics and the statements of 2.2.7, 6.2.5 and 6.3.4 "
                        "(backhand.motion.constraints); see docs/trials.md"),
        "impact_time_s": "0",
    }
    write_csv(path, rec.time_s, rec.values, metadata, angle_unit="deg", digits=10)
    return path


def _write_number(number: int, folder) -> Path:
    return write_trial_motion(load_trial(number, with_motion=False), folder)


def write_all(folder: str | Path | None = None) -> list[Path]:
    """Rebuild every bundled trial's motion CSV."""
    import multiprocessing
    import os
    from concurrent.futures import ProcessPoolExecutor

    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=min(len(TRIAL_NUMBERS), os.cpu_count() or 1), mp_context=context) as pool:
        return list(pool.map(_write_number, TRIAL_NUMBERS, [folder] * len(TRIAL_NUMBERS)))


if __name__ == "__main__":  # python -m backhand.motion.trial_builder: rebuild the bundled motion files
    for written in write_all():
        print(written)
