"""Session load: many strokes of one trial's swing, each struck at a place on the face drawn from
where players of a level hit the ball, and what they add up to at the elbow.

The thesis closes on an accumulation hypothesis: "an accumulation of peak loads from off-centre
hits is a more likely cause" of tennis elbow than frame vibration. A session here is ``strokes``
runs of the same swing, racket and arm, differing only in the impact place, drawn from a bivariate
normal per level (presets/impact_distributions/players.toml, sources there) or resampled from a
user's own CSV of places. Draws outside the part of the face the nine-mass stringbed represents
are drawn again (a truncated distribution; the fraction is reported).

Accumulated load: the sum of each stroke's peak, and the count of strokes whose peak exceeds a
threshold. No injury threshold is published for these loads (the thesis: "it is unknown what the
critical loads are"), so the threshold is relative, as the thesis's own comparison is: 18 % above
the same swing's centre impact, the rise in peak elbow force the thesis found for its off-centre
trial (Table 6.4: MIJF 180.0 -> 212.6 N).
"""

from __future__ import annotations

import csv
import math
import tomllib
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from backhand.errors import InputError
from backhand.presets import PRESET_ROOT
from backhand.presets.players import LEVELS, TRIAL, canonical, level_values

MEASURES = {"mijf_n": "MIJF (N)", "mpst_nm": "MPST (N m)", "mfet_nm": "MFET (N m)"}
ARM_MEASURES = {"forced_wrist_flexion_deg": "forced wrist flexion (deg)"}
# The tendon (docs/muscles.md): what ECRB's tendon takes per stroke, counted against the same
# relative threshold as the joint loads (no tendon injury threshold is published either).
MUSCLE_MEASURES = {"ecrb_peak_force_n": "ECRB peak force (N)", "ecrb_eccentric_work_j": "ECRB eccentric work (J)",
                   "ecrb_peak_tendon_strain_percent": "ECRB peak tendon strain (%)"}
STRAIN_KEY = "ecrb_peak_tendon_strain_percent"
THRESHOLD_FACTOR = 1.18
THRESHOLD_SOURCE = ("18 % above the same swing's centre impact: the rise in peak elbow force of the thesis's "
                    "off-centre trial (Glynn 2007, Table 6.4); no injury threshold is published")
MAX_STROKES = 100_000


@dataclass(frozen=True)
class Player:
    name: str
    description: str
    mean_mm: tuple[float, float] | None = None
    sd_mm: tuple[float, float] | None = None
    correlation: float = 0.0
    places_mm: np.ndarray | None = None  # a user's own strokes, resampled
    sources: tuple[tuple[str, str], ...] = ()

    def draw(self, rng: np.random.Generator, n: int) -> np.ndarray:
        if self.places_mm is not None:
            return self.places_mm[rng.integers(0, len(self.places_mm), size=n)]
        (sa, sc), r = self.sd_mm, self.correlation
        cov = [[sa * sa, r * sa * sc], [r * sa * sc, sc * sc]]
        return rng.multivariate_normal(self.mean_mm, cov, size=n)


def bundled_players() -> dict[str, Player]:
    data = tomllib.loads((PRESET_ROOT / "impact_distributions" / "players.toml").read_text())
    players = {}
    for name, d in data.items():
        players[name] = Player(name, d["description"], (d["mean_along_mm"]["value"], d["mean_across_mm"]["value"]),
                               (d["sd_along_mm"]["value"], d["sd_across_mm"]["value"]), d["correlation"]["value"],
                               sources=tuple((k, v["source"]) for k, v in d.items() if isinstance(v, dict)))
    return players


def player_from_csv(path: Path) -> Player:
    """A user's strokes: a CSV with columns along_mm and across_mm, one row per stroke."""
    try:
        with open(path, newline="") as handle:
            rows = list(csv.DictReader(handle))
    except OSError as exc:
        raise InputError("--players", f"cannot read {path} ({exc.strerror})", "give a CSV of impact places") from None
    if not rows or not {"along_mm", "across_mm"} <= set(rows[0]):
        raise InputError("--players", f"{path} has no along_mm and across_mm columns",
                         "write one row per stroke with columns along_mm,across_mm (mm from the stringbed centre)")
    try:
        places = np.array([[float(r["along_mm"]), float(r["across_mm"])] for r in rows])
    except (TypeError, ValueError):
        raise InputError("--players", f"{path} has a value that is not a number", "fix the file") from None
    if not np.all(np.isfinite(places)):
        raise InputError("--players", f"{path} has a value that is not finite", "fix the file")
    return Player(path.stem, f"the strokes of {path.name} ({len(places)} places, resampled)", places_mm=places,
                  sources=(("places", str(path)),))


def level_player(level: str) -> Player:
    """A player level of the package's one vocabulary (``skilled``, ``intermediate``, ``novice``):
    the impact distribution its preset names (presets/players/levels.toml)."""
    distribution = bundled_players()[level_values(level)["impact_distribution"]]
    return replace(distribution, name=level, description=f"{level} player: {distribution.description}")


def resolve_players(names: list[str]) -> list[Player]:
    bundled = bundled_players()
    players = []
    for name in names:
        if name in bundled:
            players.append(bundled[name])
        elif name in LEVELS:
            players.append(level_player(name))
        elif name.endswith(".csv"):
            players.append(player_from_csv(Path(name)))
        else:
            raise InputError("--players", f"unknown player level {name!r}",
                             f"choose from {', '.join((*LEVELS, *bundled))}, "
                             "or give a CSV of places (along_mm,across_mm)")
    if len({p.name for p in players}) != len(players):
        raise InputError("--players", "a player is named twice", "name each once")
    return players


def draw_places(player: Player, n: int, rng: np.random.Generator, reach: tuple[float, float, float, float]):
    """``n`` places inside the modelled face (``reach``: along low, high, across low, high, mm),
    and the fraction of raw draws that fell outside and were drawn again."""
    a0, a1, c0, c1 = reach
    kept, tried = [], 0
    while sum(len(k) for k in kept) < n:
        batch = player.draw(rng, max(n, 16))
        tried += len(batch)
        inside = (batch[:, 0] >= a0) & (batch[:, 0] <= a1) & (batch[:, 1] >= c0) & (batch[:, 1] <= c1)
        kept.append(batch[inside])
        if tried > 50 * n + 1000:
            raise InputError("--players", f"{player.name}: almost no draws land on the modelled face",
                             "check the distribution's mean and spread")
    places = np.concatenate(kept)[:n]
    return np.round(places, 3), 1.0 - sum(len(k) for k in kept) / tried


def modelled_reach(racket: str | None, trial) -> tuple[float, float, float, float]:
    """The place range (mm from the centre particle) the racket's nine particles span."""
    from backhand.components.face import reach_mm
    from backhand.presets.racket import load_racket, stringbed_geometry

    return reach_mm(stringbed_geometry(load_racket(racket or trial.racket)))


def session_spec(places: np.ndarray, trial, trial_file: str | None, racket: str | None, arm: str,
                 subject_file: str | None = None, hold: str | None = None):
    """The session's one sweep: the places on one swing; ``hold``: a player level whose preparation
    and swing every stroke uses (``options.player_level``), None for the trial's own."""
    from backhand.studies.sweep import parse_spec

    base: dict[str, Any] = {"trial_file": trial_file} if trial_file else {"trial": trial.number}
    if subject_file:
        base["subject_file"] = str(Path(subject_file).resolve())
    if racket:
        base["racket"] = racket
    base["arm"] = arm
    base["baseline"] = arm == "torque-driven"  # forced flexion is measured against the no-ball run
    fixed = {"options.player_level": hold} if hold else {}
    return parse_spec({"sweep": base, "set": fixed, "grid": {"impact_mm": places.tolist()}})


def percentiles(values: np.ndarray) -> list[float] | None:
    values = values[np.isfinite(values)]
    return [float(v) for v in np.percentile(values, [5, 50, 95])] if len(values) else None


def session_measures(arm: str, strokes: dict[str, np.ndarray]) -> dict[str, str]:
    """The measures a session reports: the elbow's, the wrist's with the torque-driven arm, and the
    tendon's where the runs had the muscles."""
    measures = dict(MEASURES) | (ARM_MEASURES if arm == "torque-driven" else {})
    return measures | (MUSCLE_MEASURES if np.isfinite(strokes[STRAIN_KEY]).any() else {})


def summarise(player: Player, strokes: dict[str, np.ndarray], centre: dict[str, float], off_model: float,
              arm: str) -> dict[str, Any]:
    measures = session_measures(arm, strokes)
    out: dict[str, Any] = {"strokes": int(len(strokes["along_mm"])), "description": player.description,
                           "redrawn_off_model_fraction": off_model,
                           "failed": int(np.sum(strokes["failed"]))}
    accumulated: dict[str, Any] = {}
    magnitudes = {}
    for key in measures:
        values = strokes[key]
        out[key] = percentiles(values)
        size = np.abs(values[np.isfinite(values)])
        magnitudes[key] = percentiles(size)
        threshold = THRESHOLD_FACTOR * abs(centre[key]) if key in centre else None
        accumulated[key] = {"sum": float(size.sum()), "mean": float(size.mean()) if len(size) else None}
        if threshold is not None:
            accumulated[key] |= {"threshold": threshold, "count_above": int(np.sum(size > threshold)),
                                 "fraction_above": float(np.mean(size > threshold)) if len(size) else None}
    out["magnitudes"] = magnitudes  # signed peaks may change sign from stroke to stroke
    out["accumulated"] = accumulated
    out["distribution"] = {k: v for k, v in player.sources}
    return out


def player_strokes(dataset, slices: dict[str, slice]) -> dict[str, dict[str, np.ndarray]]:
    """Each player's strokes from the session's one sweep: places and per-stroke measures."""
    keys = [*MEASURES, *ARM_MEASURES, *MUSCLE_MEASURES]
    out = {}
    for name, part in slices.items():
        sub = dataset.isel(impact_mm=part)
        out[name] = {"along_mm": sub["impact_along_mm"].values, "across_mm": sub["impact_across_mm"].values,
                     "failed": sub["failed"].values.astype(bool),
                     **{k: (sub[k].values if k in sub else np.full(sub.sizes["impact_mm"], math.nan)) for k in keys}}
    return out


def run_session(players: list[Player], strokes: int, trial, *, trial_file: str | None = None,
                subject_file: str | None = None, racket: str | None = None, arm: str = "angle-driven", seed: int = 0,
                out: Path | None = None, hold: str | None = None,
                resume: bool = False, backend: str = "local", workers: int | None = None, progress=None):
    """Every player's ``strokes`` on one swing, as one sweep (journaled in ``out`` if given, so an
    interrupted session resumes); returns the report and the Dataset of every stroke. ``hold``: the
    player level whose preparation and swing the strokes share (docs/arm.md), None: the trial's."""
    from backhand.studies.sweep import run_sweep

    if not 1 <= strokes <= MAX_STROKES:
        raise InputError("--strokes", f"{strokes} is not a number of strokes", f"give 1 to {MAX_STROKES}")
    hold = canonical(hold, "--hold") if hold else None
    reach = modelled_reach(racket, trial)
    rng = np.random.default_rng(seed)
    places, slices, off_model, start = [np.zeros((1, 2))], {}, {}, 1  # first: the centre impact
    for player in players:
        drawn, off_model[player.name] = draw_places(player, strokes, rng, reach)
        places.append(drawn)
        slices[player.name] = slice(start, start + strokes)
        start += strokes
    spec = session_spec(np.concatenate(places), trial, trial_file, racket, arm, subject_file,
                        None if hold == TRIAL else hold)
    result = run_sweep(spec, out, resume=resume, backend=backend, workers=workers, progress=progress)
    ds = result.dataset
    centre = {k: float(ds[k].values[0]) for k in MEASURES}
    if not all(math.isfinite(v) for v in centre.values()):
        raise InputError("--trial", "the centre impact of this swing failed: no threshold to count against",
                         "check the trial and racket with `backhand simulate`")
    centre |= {k: float(ds[k].values[0]) for k in MUSCLE_MEASURES if k in ds and math.isfinite(ds[k].values[0])}
    by_player = player_strokes(ds, slices)
    report = {"players": {p.name: summarise(p, by_player[p.name], centre, off_model[p.name], arm) for p in players},
              "trial": trial.ref, "racket": racket or trial.racket, "arm": arm, "seed": seed,
              "hold": hold or TRIAL,
              "centre_impact": centre, "threshold_rule": THRESHOLD_SOURCE,
              "modelled_face_mm": {"along": list(reach[:2]), "across": list(reach[2:])},
              "runs": result.runs, "failed": result.failed, "wall_s": result.wall_s}
    return report, ds, by_player
