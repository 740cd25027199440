"""A player level's swing: the trial's reconstruction rebuilt so that the wrist meets impact as
players of that level do (``options.player_level``; docs/arm.md, "Players").

The reconstruction's own machinery (:func:`backhand.trials.reconstruct.reconstruct`) meets the
trial's racket pose and velocity at impact exactly; here its wrist-flexion prior and rate prior
become the level's pose and rate, held tightly, and for a wrist moving into flexion at impact the
statement "the wrist extends up to impact" is dropped (it describes skilled players); the racket's
elevation, the one racket angle the reconstruction chooses, is held at the trial's. What the
other statements then cost (the racket no longer in line with the forearm, say) is in the swing's
``info``. A reconstruction takes 15-90 s; each is kept in the cache folder (one per trial, level
and builder version). A measured swing (a user's capture) is never rebuilt."""

from __future__ import annotations

import hashlib
import json
import math
import sys
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from backhand.files import write_atomic
from backhand.mechanics.cache import cache_dir
from backhand.motion import rotations
from backhand.presets.players import TRIAL, canonical, level_sources, level_values
from backhand.trials.constraints import Constraints
from backhand.trials.trial_file import Trial, trial_targets

if TYPE_CHECKING:
    from backhand.trials.reconstruct import Priors

# The reconstruction (scipy.optimize, the chain's loads), the splines and the CSV format (pandas) are
# imported where a level's swing is built: the run's setup imports this module, and the command line
# checks its input with that setup before it needs any of them.

DEG = math.pi / 180.0
POSE_SD_RAD = 0.25 * DEG  # how tightly the level's wrist angle at impact is held (backhand choice)
RATE_SD_RAD_S = 0.1  # and its rate
ELEVATION_SD_RAD = 0.01 * DEG  # the racket's elevation is the trial's: the same racket pose at impact
SWING_VERSION = "1"  # bump when the way a level changes the reconstruction changes


def racket_elevation(trial: Trial) -> float:
    """The racket's long-axis elevation at impact in the trial's own swing (the reconstruction's one
    free racket angle: the face's tilt and yaw are the trial's)."""
    from backhand.trials.reconstruct import GRIP_ORIENTATION_RAD, racket_reference

    targets = trial_targets(trial)
    hand = trial.chain_state(np.zeros(1)).bodies["hand"].rotation[0]
    racket = hand @ rotations.matrix(*GRIP_ORIENTATION_RAD)
    # racket = Rz(yaw) Rx(tilt) Ry(-elevation) reference: undo the outer two and the reference
    turn = (rotations.rot_x(targets.face_tilt_rad).T @ rotations.rot_z(targets.face_yaw_rad).T @ racket
            @ racket_reference().T)
    return -math.atan2(turn[0, 2], turn[0, 0])


def level_priors_and_constraints(trial: Trial, level: str) -> tuple[Priors, Constraints]:
    """The reconstruction's priors and statements for a level: its wrist at impact, the racket held
    at the trial's own pose."""
    from backhand.trials.reconstruct import Prior, Priors

    values, sources = level_values(level), level_sources(level)
    priors = replace(Priors(),
                     wrist_flexion=Prior(values["wrist_flexion_deg"] * DEG, POSE_SD_RAD, sources["wrist_flexion_deg"]),
                     wrist_flexion_rate=Prior(values["wrist_flexion_rate_rad_s"], RATE_SD_RAD_S,
                                              sources["wrist_flexion_rate_rad_s"]),
                     racket_elevation=Prior(racket_elevation(trial), ELEVATION_SD_RAD, "the trial's own swing"))
    constraints = Constraints()
    if values["wrist_flexion_rate_rad_s"] > 0:  # a wrist flexing into impact: "extending up to impact" is not its
        constraints = replace(constraints, wrist_extending_tolerance_rad_s=math.inf)
    return priors, constraints


def _cache_path(trial: Trial, level: str, priors: Priors, constraints: Constraints) -> Path:
    from backhand.trials.reconstruct import BUILDER_VERSION

    key = json.dumps([SWING_VERSION, BUILDER_VERSION, trial.name, repr(trial_targets(trial)), repr(priors),
                      repr(constraints)])
    digest = hashlib.sha256(key.encode()).hexdigest()[:16]
    return cache_dir() / "swings" / f"{trial.name}-{level}-{digest}.csv"


def level_swing(trial: Trial, level: str) -> tuple[Trial, dict]:
    """The trial with the level's swing, and what its reconstruction says (``info``). The trial
    itself where the level is ``trial`` or the swing was measured."""
    from backhand.motion.csvfile import csv_text, read_csv
    from backhand.motion.spline import JointAngleHistory
    from backhand.trials.reconstruct import reconstruct

    level = canonical(level)
    if level == TRIAL:
        return trial, {}
    if not trial.reconstructed:
        return trial, {"swing": "measured: kept as captured (a player level changes only the preparation)"}
    priors, constraints = level_priors_and_constraints(trial, level)
    path = _cache_path(trial, level, priors, constraints)
    if not path.exists():
        print(f"backhand: rebuilding trial {trial.label}'s swing for the {level} player (once per machine, "
              "15-90 s)", file=sys.stderr, flush=True)
        rec = reconstruct(trial_targets(trial), priors, constraints=constraints)
        info = {"constraint_excess": rec.info["constraint_excess"],
                "constraint_measures": rec.info["constraint_measures"]}
        metadata = {"trial": str(trial.label), "reconstructed": "true", "impact_time_s": "0",
                    "description": f"RECONSTRUCTED swing of trial {trial.label} for the {level} player level "
                                   "(backhand.trials.player_swing)",
                    "player_level": level, "reconstruction": json.dumps(info)}
        path.parent.mkdir(parents=True, exist_ok=True)
        write_atomic(path, csv_text(rec.time_s, rec.values, metadata, angle_unit="deg", digits=10).encode())
    table = read_csv(path)
    info = json.loads(table.metadata.get("reconstruction", "{}"))
    motion = JointAngleHistory(table.time_s, table.values, 0.0, table.metadata, table.source)
    return trial.with_motion(motion, f"{trial.description} (swing rebuilt for the {level} player)"), info
