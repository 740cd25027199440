"""What a parameter must be: its kind, unit and allowed range (:class:`Spec`), and the set of
paths a kind of preset must hold (:class:`Schema`)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from backhand.errors import InputError


@dataclass(frozen=True)
class Spec:
    """What one parameter must be: a number that is positive, non-negative or any real; or a
    string from a set of choices; or a list of numbers of a given length."""

    kind: str = "positive"  # positive | nonnegative | real | fraction | choice | vector | bool
    unit: str = ""
    choices: tuple[str, ...] = ()
    length: int = 0
    description: str = ""

    def check(self, path: str, value: Any) -> Any:
        if self.kind == "choice":
            if value not in self.choices:
                raise InputError(path, f"unknown value {value!r}", f"choose one of {', '.join(self.choices)}")
            return value
        if self.kind == "bool":
            if not isinstance(value, bool):
                raise InputError(path, f"expected true or false, got {value!r}")
            return value
        if self.kind == "vector":
            if not isinstance(value, list | tuple) or (self.length and len(value) != self.length):
                raise InputError(path, f"expected a list of {self.length} numbers, got {value!r}")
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
        return value

    def _unit(self) -> str:
        return f" in {self.unit}" if self.unit else ""


@dataclass(frozen=True)
class Schema:
    """The parameters a kind of preset must hold, by dotted path."""

    kind: str
    specs: Mapping[str, Spec]
    optional: Mapping[str, Any] = field(default_factory=dict)  # path -> default value
