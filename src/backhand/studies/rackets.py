"""Which racket loads the elbow least: several rackets on the same trial and impact points.

Every racket (a bundled preset or a preset file, for instance one written by ``backhand racket
from-specs``) is swung through the same trial and struck at the same stringbed points; all runs
are prepared (and so validated) first, then solved together, one per thread. Each row is one
racket at one point with chapter 6's elbow measures, the grip peaks, the ball's speed and the
contact time, and its rank among the rackets at that point (1: the least peak internal elbow
force, MIJF; the torque ranks by the size of the peaks). The rackets' own mass properties and
model frequency sit beside the rows, so that a ranking can be read against what differs.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numpy as np

from backhand.components.face import POINTS, parse_point
from backhand.errors import InputError

KEYS = ("mijf_n", "mpst_nm", "mfet_nm", "mwmf_n", "peak_grip_hypothenar_n", "peak_grip_thenar_n",
        "ball_speed_out_m_s", "contact_time_ms")
RANKED = {"rank": "mijf_n", "rank_mpst": "mpst_nm", "rank_mfet": "mfet_nm"}

Progress = Callable[[str], None]


def check_rackets(names: Iterable[str] | None) -> list[str]:
    """Rackets named once each and loadable (bundled names or .toml files)."""
    from backhand.presets.racket import load_racket

    names = list(names or [])
    if len(names) < 1:
        raise InputError("--rackets", "names no racket", "give presets or .toml files separated by commas")
    seen = set()
    for name in names:
        if name in seen:
            raise InputError("--rackets", f"{name!r} is named twice", "name each racket once")
        seen.add(name)
        load_racket(name)
    return names


def parse_points(text: str | None) -> list[tuple[int, int]] | None:
    """``all``, or points ``R,C`` separated by semicolons (``0,0;1,0``); None: the trial's own."""
    if text is None:
        return None
    if text.strip().lower() == "all":
        return list(POINTS)
    points = [parse_point(part) for part in text.split(";") if part.strip()]
    if not points:
        raise InputError("--points", f"{text!r} names no point", "give all, or R,C;R,C")
    if len(set(points)) != len(points):
        raise InputError("--points", f"{text!r} names a point twice", "name each point once")
    return points


def racket_row(name: str) -> dict[str, Any]:
    """A racket's spec-sheet values as the model has them (strung) and its free-free frequency."""
    from backhand.presets.racket import load_racket
    from backhand.rackets import modes

    racket = load_racket(name)
    props = modes.mass_properties(racket)
    return {"racket": name, "name": racket.name, "mass_g": round(props["mass_kg"] * 1e3, 1),
            "balance_cm": round(props["balance_m"] * 100, 2), "swingweight": round(props["swingweight_kgm2"] * 1e4, 1),
            "twistweight": round(props["twistweight_kgm2"] * 1e4, 2),
            "frequency_hz": round(modes.out_of_plane_hz(racket), 1),
            "initial_tension_n": round(racket["stringbed.initial_tension_n"], 1)}


def study(rackets: Iterable[str], trial=36, points: list[tuple[int, int]] | None = None,
          overrides: dict | None = None, workers: int | None = None,
          progress: Progress = lambda label: None, subject=None) -> dict[str, Any]:
    """Every racket at every point of one trial (a number or a :class:`~backhand.trials.trial_file.Trial`,
    a user's too), ranked per point; ``subject``: a user's player (as ``prepare``)."""
    from backhand.simulation.trial import load_models, prepare, simulate

    rackets = check_rackets(rackets)
    overrides = dict(overrides or {})
    jobs = []
    for name in rackets:
        for point in points or [None]:
            setup = prepare(trial, racket=name, point=point, overrides=overrides, subject=subject)
            jobs.append((name, setup))
    load_models(jobs[0][1])
    baseline = overrides.get("options.arm") == "torque-driven"  # forced flexion needs the run without the ball

    def run(job):
        name, setup = job
        summary = simulate(setup, no_ball_baseline=baseline).summary
        progress(f"{name}, point {setup.point[0]},{setup.point[1]}")
        return name, setup, summary

    with ThreadPoolExecutor(max_workers=workers or min(len(jobs), os.cpu_count() or 1)) as pool:
        done = list(pool.map(run, jobs))
    rows = [{"racket": name, "point": f"{setup.point[0]},{setup.point[1]}",
             **{k: _round(summary.get(k)) for k in KEYS}} for name, setup, summary in done]
    _rank(rows)
    rows.sort(key=lambda row: (row["point"], row["rank"]))
    arm = overrides.get("options.arm", "angle-driven")
    label = trial.ref if hasattr(trial, "ref") else trial
    return {"trial": label, "arm": arm, "points": sorted({row["point"] for row in rows}), "rows": rows,
            "rackets": [racket_row(name) for name in rackets], "overall": _overall(rows, rackets)}


def _rank(rows: list[dict]) -> None:
    for point in {row["point"] for row in rows}:
        here = [row for row in rows if row["point"] == point]
        for rank_key, measure in RANKED.items():
            ordered = sorted(here, key=lambda row: _size(row[measure]))
            for place, row in enumerate(ordered, start=1):
                row[rank_key] = place


def _overall(rows: list[dict], rackets: list[str]) -> list[dict]:
    """Each racket's mean rank and mean MIJF over the points, best first."""
    out = []
    for name in rackets:
        mine = [row for row in rows if row["racket"] == name]
        forces = [row["mijf_n"] for row in mine if row["mijf_n"] is not None]
        out.append({"racket": name, "mean_rank": round(float(np.mean([row["rank"] for row in mine])), 3),
                    "mean_mijf_n": round(float(np.mean(forces)), 3) if forces else None})
    return sorted(out, key=lambda row: (row["mean_rank"], _size(row["mean_mijf_n"])))


def _size(value) -> float:
    return abs(value) if value is not None else float("inf")


def _round(value):
    return round(float(value), 3) if isinstance(value, int | float) and np.isfinite(value) else None
