"""What a parameter must be: its kind, unit and allowed range (:class:`Spec`), and the set of
paths a kind of preset must hold (:class:`Schema`)."""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace
from typing import Any

from backhand.errors import InputError


@dataclass(frozen=True)
class Spec:
    """What one parameter must be: a number that is positive, non-negative or any real; or a
    string from a set of choices; or a list of numbers of a given length."""

    kind: str = "positive"  # positive | nonnegative | real | fraction | choice | subset | vector | bool | text
    unit: str = ""
    choices: tuple[str, ...] = ()
    length: int = 0
    description: str = ""
    maximum: float = math.inf  # physical upper bound (inclusive), generous enough for any real case
    minimum: float = -math.inf  # lower bound for "real" numbers

    @property
    def range(self) -> list | None:
        """The allowed values, as ``backhand parameters`` lists them."""
        if self.kind in ("choice", "subset"):
            return list(self.choices)
        if self.kind == "bool":
            return [False, True]
        if self.kind == "text":  # its choices are examples of the form
            return list(self.choices) or ["text"]
        low = {"positive": self.smallest, "nonnegative": 0.0, "fraction": 0.0}.get(self.kind, self.minimum)
        high = 1.0 if self.kind == "fraction" else self.maximum
        return [None if math.isinf(low) else low, None if math.isinf(high) else high]

    @property
    def smallest(self) -> float:
        """The least positive value: the given minimum, else a millionth of the maximum (a positive
        quantity six decades below its largest plausible value is a slip of units), else 0."""
        if self.minimum > 0:
            return self.minimum
        return self.maximum * 1e-6 if math.isfinite(self.maximum) else 0.0

    def with_bounds(self, minimum: float = -math.inf, maximum: float = math.inf) -> Spec:
        return replace(self, minimum=minimum, maximum=maximum)

    def check(self, path: str, value: Any) -> Any:
        if self.kind == "choice":
            if value not in self.choices:
                raise InputError(path, f"unknown value {value!r}", f"choose one of {', '.join(self.choices)}")
            return value
        if self.kind == "subset":  # a list of choices, or one string of them separated by commas
            names = [v.strip() for v in value.split(",")] if isinstance(value, str) else value
            if not isinstance(names, list | tuple) or not names or not all(isinstance(v, str) for v in names):
                raise InputError(path, f"expected a list of names, got {value!r}",
                                 f"write e.g. {','.join(self.choices[:2])}")
            for name in names:
                if name not in self.choices:
                    raise InputError(path, f"unknown name {name!r}", f"choose from {', '.join(self.choices)}")
            return [c for c in self.choices if c in names]
        if self.kind == "text":  # a name or a file's path
            if not isinstance(value, str) or not value.strip():
                raise InputError(path, f"expected a name or a path, got {value!r}", self.description or None)
            return value.strip()
        if self.kind == "bool":
            if not isinstance(value, bool):
                raise InputError(path, f"expected true or false, got {value!r}")
            return value
        if self.kind == "vector":
            if not isinstance(value, list | tuple) or (self.length and len(value) != self.length):
                count = f"{self.length} " if self.length else ""
                raise InputError(path, f"expected a list of {count}numbers{self._unit()}, got {value!r}",
                                 "write e.g. [1.0, 2.0]" if not self.length else None)
            return [self._number(path, v, "real") for v in value]
        return self._number(path, value, self.kind)

    def _number(self, path: str, value: Any, kind: str) -> float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise InputError(path, f"expected a number{self._unit()}, got {value!r}")
        value = float(value)
        if not math.isfinite(value):
            raise InputError(path, f"must be finite, got {value}")
        if kind == "positive" and value <= 0:
            raise InputError(path, f"must be positive{self._unit()}, got {value:g}")
        if kind == "nonnegative" and value < 0:
            raise InputError(path, f"must not be negative{self._unit()}, got {value:g}")
        if kind == "fraction" and not 0 <= value <= 1:
            raise InputError(path, f"must lie between 0 and 1, got {value:g}")
        low = self.smallest if kind == "positive" else self.minimum
        if not low <= value <= self.maximum:
            low, high = self.range
            raise InputError(path, f"{value:g}{self._unit()} is outside the physical range",
                             f"give a value in [{'-inf' if low is None else f'{low:g}'}, "
                             f"{'inf' if high is None else f'{high:g}'}]")
        return value

    def _unit(self) -> str:
        return f" in {self.unit}" if self.unit else ""


@dataclass(frozen=True)
class Schema:
    """The parameters a kind of preset must hold, by dotted path."""

    kind: str
    specs: Mapping[str, Spec]
    optional: Mapping[str, Any] = field(default_factory=dict)  # path -> default value
    optional_specs: Mapping[str, Spec] = field(default_factory=dict)  # how an optional value is checked

    def spec(self, path: str) -> Spec | None:
        return self.specs.get(path) or self.optional_specs.get(path)

    def check(self, path: str, value: Any, field: str | None = None) -> Any:
        """A value for ``path`` validated by its spec (optional paths too, when they have one);
        an error names ``field`` (default: the path)."""
        spec = self.spec(path)
        return spec.check(field or path, value) if spec else value


def near_misses(path: str, known: Iterable[str], n: int = 3) -> list[str]:
    """The known paths a mistyped ``path`` most likely meant: under the same parent, the last parts
    closest in spelling and those holding every word given (``stringbed.tension`` ->
    ``stringbed.initial_tension_n``); else the closest whole paths."""
    known = sorted(known)
    parent, _, last = path.rpartition(".")
    siblings = {k.rpartition(".")[2]: k for k in known if k.rpartition(".")[0] == parent}
    close = difflib.get_close_matches(last, list(siblings), n=n, cutoff=0.75)
    words = [w for w in last.split("_") if len(w) > 2]
    holding = [name for name in siblings if words and all(w in name for w in words)]
    found = [siblings[name] for name in dict.fromkeys(close + sorted(holding, key=len))]
    return found[:n] if found else difflib.get_close_matches(path, known, n=n, cutoff=0.6)
