"""The one parameter set: every number a simulation uses, with its unit, range and source.

A :class:`ParameterSet` is a flat mapping from dotted paths (``racket.stringbed.initial_tension_n``,
``grip.hypothenar_stiffness_n_m``, ``options.body``) to :class:`Parameter` entries. It is made from
presets (each section under its prefix) and changed only through :meth:`ParameterSet.with_overrides`,
which validates every value by the spec of its path and refuses a path it does not hold.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from functools import cached_property
from typing import Any

from backhand.errors import InputError
from backhand.presets import Preset
from backhand.presets.spec import Schema, Spec, near_misses


@dataclass(frozen=True)
class Parameter:
    path: str
    value: Any
    spec: Spec | None
    source: str

    def as_row(self) -> dict:
        row = dict(self._row)
        if row["range"] is not None:
            row["range"] = list(row["range"])
        return row

    @cached_property
    def _row(self) -> dict:
        # Built once per entry: the sets derived by overrides share their other entries, and every
        # run records its set's rows.
        spec = self.spec
        return {"path": self.path, "value": self.value, "unit": spec.unit if spec else "",
                "source": self.source, "range": spec.range if spec else None}


class ParameterSet(Mapping):
    """An immutable, validated set of parameters by path."""

    def __init__(self, entries: Iterable[Parameter]):
        self._entries = {e.path: e for e in entries}
        self._sections: dict[str, dict[str, Any]] = {}  # prefix -> section, once asked (the set never changes)

    @classmethod
    def from_preset(cls, prefix: str, preset: Preset, schema: Schema) -> ParameterSet:
        return cls(Parameter(f"{prefix}{path}", value, schema.spec(path), preset.sources.get(path, ""))
                   for path, value in preset.values.items())

    def merged(self, other: ParameterSet) -> ParameterSet:
        return ParameterSet([*self._entries.values(), *other._entries.values()])

    def __getitem__(self, path: str) -> Any:
        return self.entry(path).value

    def __iter__(self):
        return iter(self._entries)

    def __len__(self) -> int:
        return len(self._entries)

    def entry(self, path: str) -> Parameter:
        try:
            return self._entries[path]
        except KeyError:
            raise self.unknown(path) from None

    def unknown(self, path: str) -> InputError:
        close = near_misses(path, self._entries)
        fix = (f"did you mean {', '.join(close)}?" if close
               else "`backhand parameters --json` lists every path")
        return InputError(path, "not a parameter of this simulation", fix)

    def section(self, prefix: str) -> dict[str, Any]:
        """Values under ``prefix.``, keyed by the rest of their path (a new dict each call). Kept
        once found: a run asks for its options some twenty times, each a scan of every path."""
        if prefix not in self._sections:
            head = prefix + "."
            self._sections[prefix] = {path[len(head):]: e.value for path, e in self._entries.items()
                                      if path.startswith(head)}
        return dict(self._sections[prefix])

    def with_overrides(self, overrides: Mapping[str, Any]) -> ParameterSet:
        entries = dict(self._entries)
        for path, value in overrides.items():
            if not isinstance(path, str) or not path.strip():
                raise InputError("--set", f"empty parameter path in {path!r}={value!r}", "give PATH=VALUE")
            old = self.entry(path)
            checked = old.spec.check(path, value) if old.spec else value
            entries[path] = Parameter(path, checked, old.spec, "user override")
        return ParameterSet(entries.values())

    def with_values(self, values: Mapping[str, Any], source) -> ParameterSet:
        """Values that come from somewhere named (a player's files), validated by their specs;
        ``source``: the source text, or a function of the path that gives it."""
        entries = dict(self._entries)
        for path, value in values.items():
            old = self.entry(path)
            checked = old.spec.check(path, value) if old.spec else value
            entries[path] = Parameter(path, checked, old.spec, source(path) if callable(source) else str(source))
        return ParameterSet(entries.values())

    def rows(self) -> list[dict]:
        return [e.as_row() for e in self._entries.values()]
