"""Where a racket design may lie: the ITF's rules and the envelope of real rackets, and the map
from the optimiser's unit box onto it.

The envelope (``twu``) is drawn from the Tennis Warehouse University set, the data errors left out:
the seven measured specs (mass, balance, swingweight, twistweight, RA, head size, length) of a
design lie within the set's own range of each, and within the set's joint spread: a Mahalanobis
distance from the set's mean (by the set's covariance) no larger than 99 % of the real rackets'
own. The optimiser works in a box [-1, 1]^7 that is stretched radially onto that ellipsoid (the
box's surface onto the ellipsoid's), so every candidate it makes is inside the spread of real
rackets; each spec is then held to the set's range (and a point that this moves out of the
ellipsoid is moved back towards the mean until it is inside). Without ``twu`` the box maps linearly onto
the ranges alone. Tension (no TWU column) and the string pattern (a choice) come after.

The rules (``itf``): the ITF Rules of Tennis, Rule 4 and Appendix II, as the builder checks them
(:func:`~backhand.rackets.specs.check_itf`, refusals by rule name).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from backhand.errors import InputError
from backhand.rackets.specs import parse_pattern, uniform_pattern_problem

ENVELOPE_FIELDS = ("mass_g", "balance_cm", "swingweight", "twistweight", "ra", "head_in2", "length_in")
ENVELOPE_QUANTILE = 0.99  # of the real rackets' own Mahalanobis distances
# No TWU column: the usual 50-60 lbs (rackets.specs.ESTIMATES) widened by 5 lbs either way.
TENSION_LBS = (45.0, 65.0)
# The patterns of the published sheets here (docs/rackets/*.specs.toml: 16x19, 18x20, 16x20) and the
# builder's estimate (16x19), with 16x18, the open pattern of the same mains.
PATTERNS = ("16x18", "16x19", "16x20", "18x20")
WITHIN = ("itf", "twu")
SPEC_DIGITS = 6  # a design's specs rounded so that its spec sheet rebuilds the same racket


def parse_within(text: str | None) -> tuple[str, ...]:
    names = tuple(dict.fromkeys(p.strip().lower() for p in (text or "itf,twu").split(",") if p.strip()))
    unknown = [n for n in names if n not in WITHIN]
    if unknown or not names:
        raise InputError("--within", f"{(unknown or [text])[0]!r} is not a set of limits",
                         "give itf, twu or itf,twu (the default)")
    return names


def parse_patterns(text: str | None) -> tuple[str, ...]:
    names = tuple(dict.fromkeys(p.strip().lower() for p in (text or ",".join(PATTERNS)).split(",") if p.strip()))
    for name in names:
        parse_pattern(name)
    return names


@dataclass(frozen=True)
class Space:
    """The design space: limits, the TWU envelope, tension range and patterns."""

    within: tuple[str, ...]
    patterns: tuple[str, ...]

    @cached_property
    def _twu(self):
        from backhand.rackets.twu import FIELD_COLUMNS, twu_rackets

        table = twu_rackets().table
        values = table[[FIELD_COLUMNS[f] for f in ENVELOPE_FIELDS]].to_numpy(dtype=float)
        mean = values.mean(axis=0)
        covariance = np.cov(values, rowvar=False)
        chol = np.linalg.cholesky(covariance)
        distances = np.sqrt((np.linalg.solve(chol, (values - mean).T) ** 2).sum(axis=0))
        return {"mean": mean, "chol": chol, "low": values.min(axis=0), "high": values.max(axis=0),
                "sd": values.std(axis=0), "radius": float(np.quantile(distances, ENVELOPE_QUANTILE)),
                "table": table}

    @property
    def dimensions(self) -> int:
        return len(ENVELOPE_FIELDS) + 2

    def bounds(self) -> list[tuple[float, float]]:
        return [(-1.0, 1.0)] * len(ENVELOPE_FIELDS) + [(0.0, 1.0), (0.0, float(len(self.patterns) - 1))]

    def integrality(self) -> list[bool]:
        return [False] * (self.dimensions - 1) + [True]

    def specs(self, u) -> dict:
        """The spec sheet of a point of the optimiser's box (rounded to :data:`SPEC_DIGITS`)."""
        u = np.asarray(u, dtype=float)
        twu = self._twu
        box = u[: len(ENVELOPE_FIELDS)]
        if "twu" in self.within:
            norm = float(np.linalg.norm(box))
            stretch = float(np.max(np.abs(box))) / norm if norm > 0 else 0.0
            values = twu["mean"] + twu["chol"] @ (box * stretch * twu["radius"])
        else:
            values = twu["low"] + (box + 1) / 2 * (twu["high"] - twu["low"])
        values = np.clip(values, twu["low"], twu["high"])
        if "twu" in self.within:  # clipping can leave the ellipsoid: back towards the mean (inside both)
            distance = float(np.linalg.norm(np.linalg.solve(twu["chol"], values - twu["mean"])))
            values = twu["mean"] + (values - twu["mean"]) * min(1.0, twu["radius"] / max(distance, 1e-300))
        specs = {f: round(float(v), SPEC_DIGITS) for f, v in zip(ENVELOPE_FIELDS, values, strict=True)}
        specs["tension_lbs"] = round(TENSION_LBS[0] + float(u[-2]) * (TENSION_LBS[1] - TENSION_LBS[0]), SPEC_DIGITS)
        specs["pattern"] = self.patterns[int(round(float(u[-1])))]
        return specs

    def distance(self, specs: dict) -> float:
        """The specs' Mahalanobis distance from the TWU set's mean."""
        twu = self._twu
        x = np.array([specs[f] for f in ENVELOPE_FIELDS], dtype=float)
        z = np.linalg.solve(twu["chol"], x - twu["mean"])
        return float(math.sqrt(z @ z))

    def outside(self, specs: dict) -> str | None:
        """Why a spec sheet lies outside the TWU envelope (None: inside), by rule name."""
        if "twu" not in self.within:
            return None
        twu = self._twu
        for field, low, high in zip(ENVELOPE_FIELDS, twu["low"], twu["high"], strict=True):
            if not low - 1e-6 <= specs[field] <= high + 1e-6:  # the specs' rounding
                return f"twu range: {field} {specs[field]:g} is outside the real rackets' {low:g} to {high:g}"
        distance = self.distance(specs)
        if distance > twu["radius"] * (1 + 1e-6):
            return (f"twu spread: Mahalanobis distance {distance:.2f} beyond the {twu['radius']:.2f} of "
                    f"{ENVELOPE_QUANTILE:.0%} of real rackets")
        return None

    def check_patterns(self) -> None:
        """Every pattern offered is a uniform one (ITF Appendix II (a)) when the rules apply."""
        if "itf" not in self.within:
            return
        for name in self.patterns:
            problem = uniform_pattern_problem(*parse_pattern(name), 100.0)
            if problem:
                raise InputError("--patterns", f"{name}: {problem}", "offer uniform patterns such as 16x19, 18x20")

    def envelope(self) -> dict:
        twu = self._twu
        return {"fields": list(ENVELOPE_FIELDS), "mean": [float(v) for v in twu["mean"]],
                "low": [float(v) for v in twu["low"]], "high": [float(v) for v in twu["high"]],
                "radius": twu["radius"], "quantile": ENVELOPE_QUANTILE, "rackets": len(twu["table"]),
                "tension_lbs": list(TENSION_LBS), "patterns": list(self.patterns), "within": list(self.within)}

    def nearest(self, specs: dict, n: int = 5) -> list[dict]:
        """The ``n`` real rackets nearest a design, by distance in the set's standard deviations."""
        from backhand.rackets.twu import FIELD_COLUMNS

        twu = self._twu
        table = twu["table"]
        x = np.array([specs[f] for f in ENVELOPE_FIELDS], dtype=float)
        values = table[[FIELD_COLUMNS[f] for f in ENVELOPE_FIELDS]].to_numpy(dtype=float)
        distance = np.sqrt((((values - x) / twu["sd"]) ** 2).sum(axis=1))
        order = np.argsort(distance, kind="stable")[:n]
        return [{"code": table["code"].iloc[i], "racket": f"{table['brand'].iloc[i]} {table['model'].iloc[i]}",
                 "distance_sd": round(float(distance[i]), 3),
                 **{f: float(values[i, j]) for j, f in enumerate(ENVELOPE_FIELDS)},
                 "frequency_hz": float(table["vibration_hz"].iloc[i])} for i in order]
