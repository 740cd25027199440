"""A technique written as a trial file the other commands take (`--trial-file`): the trial's own
file with the perturbed motion beside it and the grip's preparation in it."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from backhand.technique.variables import VARIABLES

SAMPLE_S = 0.0005  # the written motion's spacing: the quintics are resolved well inside it


def technique_trial_files(technique, path: str | Path, command: str) -> dict[Path, str]:
    """The files of ``technique`` (a :class:`backhand.technique.TechniqueSetup`) as a trial file
    ``path`` and its motion CSV (``<stem>-motion.csv``): {path: text}, for the caller to write
    together."""
    from backhand.motion.csvfile import csv_text
    from backhand.trials.trial_file import trial_file_text

    path = Path(path)
    trial = technique.setup.trial
    motion = trial.motion
    lo, hi = motion.time_range
    time = np.round(np.arange(round(lo / SAMPLE_S), round(hi / SAMPLE_S) + 1) * SAMPLE_S, 9)
    values, _, _ = motion.evaluate(time)
    csv_path = path.with_name(path.stem + "-motion.csv")
    described = ", ".join(f"{n} {v:+g} {VARIABLES[n].unit}" for n, v in technique.changes.items()) or "none"
    metadata = {"trial": str(trial.number), "reconstructed": "true",
                "description": f"technique of {trial.name} changed by `backhand {command}`: {described}"}
    preset = trial.preset
    values_by_path = dict(preset.values)
    sources = {k: preset.sources.get(k, "") for k in values_by_path}
    values_by_path["motion.file"] = csv_path.name
    sources["motion.file"] = f"the technique's joint angles, written beside this file by `backhand {command}`"
    for name, value in technique.changes.items():
        var = VARIABLES[name]
        if var.kind == "parameter":
            values_by_path[var.target] = float(value)
            sources[var.target] = f"technique {name} = {value:g} {var.unit} (`backhand {command}`)"
    description = f"{trial.name} with a changed technique ({described}); docs/technique.md"
    text = trial_file_text(values_by_path, sources, path.stem, description,
                           f"Technique trial: {trial.name}, changed by `backhand {command}` ({described}).")
    return {csv_path: csv_text(time, values, metadata), path: text}
