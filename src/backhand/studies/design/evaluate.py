"""What one racket design costs: its spec sheet built by the TWU rules, swung through one trial at
one impact place (or a session's strokes), the objective and the ball's speed.

The objective is the size of any numeric key of the run's summary (``mijf_n``, ``mpst_nm``,
``ecrb_eccentric_work_j`` ...); with players, the sum of its sizes over the session's strokes (the
session's accumulated load, docs/session.md) and the ball speed their mean. The strokes' places are
drawn once, seeded, inside the face that the smallest head of the design space models, so every
design meets the same strokes. Runs that do not need the run without the ball (or the muscles)
are made without it, which changes no other key.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import asdict, dataclass, field
from functools import cached_property

import numpy as np

from backhand.errors import InputError

THESIS_RACKETS = ("lm-prestige-57", "lm-prestige-70", "lm8-57", "lm8-75")
REPORTED = ("mijf_n", "mpst_nm", "mfet_nm", "ball_speed_out_m_s", "contact_time_ms", "peak_grip_thenar_n")


@dataclass(frozen=True)
class Task:
    """What is optimised: the run every design goes through, the objective and the ball-speed floor."""

    objective: str
    min_ball_speed: float
    trial: str | None = "36"
    trial_file: str | None = None
    subject: str | None = None
    arm: str = "torque-driven"
    point: str | None = None
    impact_mm: str | None = None
    players: tuple[str, ...] = ()
    strokes: int = 16
    seed: int = 1
    overrides: tuple[tuple[str, object], ...] = ()
    end_ms: float = 50.0
    within: tuple[str, ...] = ("itf", "twu")
    patterns: tuple[str, ...] = ()
    rules: str = field(default="")  # the builder's TWU rules, as shipped (their file's hash)

    def fingerprint(self) -> str:
        text = json.dumps(asdict(self), sort_keys=True, default=str)
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    @property
    def baseline(self) -> bool:
        return self.objective.startswith(("no_ball_", "impact_increment_")) or self.objective.startswith("forced")

    @property
    def muscles(self) -> bool:
        return self.objective.startswith(("ecrb_", "muscle"))


def rules_stamp() -> str:
    from backhand.rackets.rules import CALIBRATION_TOML

    return hashlib.sha256(CALIBRATION_TOML.read_bytes()).hexdigest()[:12]


class Evaluator:
    """Evaluates spec sheets and preset rackets for one :class:`Task` (in this process)."""

    def __init__(self, task: Task, smallest_head_in2: float = 85.0):
        self.task = task
        self.smallest_head_in2 = smallest_head_in2

    @cached_property
    def trial(self):
        from backhand.trials.trial_file import load_trial, load_trial_file

        return load_trial_file(self.task.trial_file) if self.task.trial_file else load_trial(self.task.trial)

    @cached_property
    def places(self) -> list[tuple[str | None, tuple | None]]:
        """(point, impact_mm) of each stroke: the one impact of a trial, or the session's draws."""
        task = self.task
        if not task.players:
            mm = None if task.impact_mm is None else tuple(float(v) for v in task.impact_mm.split(","))
            return [(task.point, mm)]
        from backhand.components.face import reach_mm
        from backhand.presets.racket import stringbed_geometry
        from backhand.rackets.files import convert
        from backhand.studies.session import draw_places, resolve_players

        smallest = convert({"mass_g": 300, "balance_cm": 33, "swingweight": 317, "head_in2": self.smallest_head_in2})
        reach = reach_mm(stringbed_geometry(smallest.preset))
        rng = np.random.default_rng(task.seed)
        places = [draw_places(p, task.strokes, rng, reach)[0] for p in resolve_players(list(task.players))]
        return [(None, (float(a), float(c))) for a, c in np.concatenate(places)]

    def _overrides(self) -> dict:
        task = self.task
        out = dict(task.overrides)
        out["options.arm"] = task.arm
        out.setdefault("options.muscles", task.muscles)  # the tendon's analysis only where it is the objective
        return out

    def run(self, racket: str | None = None, racket_values: dict | None = None) -> dict:
        """The outcome of one racket: ``status`` ok (``objective``, ``ball_speed_out_m_s``, ``values``),
        refused (``why``) or failed (``why``)."""
        from backhand.simulation.trial import prepare, simulate

        overrides = self._overrides() | {f"racket.{k}": v for k, v in (racket_values or {}).items()}
        sizes, speeds, first = [], [], None
        for point, mm in self.places:
            try:
                setup = prepare(self.trial, racket=racket, point=point, impact_mm=mm, overrides=overrides,
                                end_ms=self.task.end_ms, subject=self.task.subject)
            except InputError as exc:
                return {"status": "refused", "why": str(exc)}
            try:
                summary = simulate(setup, no_ball_baseline=self.task.baseline).summary
            except (RuntimeError, ArithmeticError, np.linalg.LinAlgError) as exc:
                return {"status": "failed", "why": f"{type(exc).__name__}: {exc}"}
            value = summary.get(self.task.objective)
            if isinstance(value, bool) or not isinstance(value, int | float):
                keys = sorted(k for k, v in summary.items() if isinstance(v, int | float) and not isinstance(v, bool))
                raise InputError("--objective", f"{self.task.objective!r} is not a numeric key of a run's summary",
                                 f"give one of {', '.join(keys[:12])} ... (`backhand simulate --json` lists them)")
            speed = summary.get("ball_speed_out_m_s")
            if not (math.isfinite(value) and isinstance(speed, int | float) and math.isfinite(speed)):
                return {"status": "failed", "why": f"{self.task.objective} or the ball speed undefined"}
            sizes.append(abs(float(value)))
            speeds.append(float(speed))
            first = first or summary
        values = {k: float(first[k]) for k in REPORTED if isinstance(first.get(k), int | float)}
        return {"status": "ok", "objective": float(np.sum(sizes)), "ball_speed_out_m_s": float(np.mean(speeds)),
                "values": values if not self.task.players else {}}

    def specs(self, specs: dict) -> dict:
        """A design's outcome: its spec sheet checked (the rules named when one is broken), built,
        and run."""
        from backhand.rackets.files import convert

        try:
            converted = convert({"name": "design", "strung": True, **specs},
                                allow_non_itf="itf" not in self.task.within)
        except InputError as exc:
            return {"status": "refused", "why": str(exc)}
        values = {k: v for k, v in converted.preset.values.items() if v is not None}
        outcome = self.run(racket=None, racket_values=values)
        if outcome["status"] == "ok":
            outcome["frequency_hz"] = converted.built.derived["frequency_hz"]
        return outcome
