"""Named parameter sets: bundled TOML files with the source of every value.

A preset file holds nested tables. Each leaf is either a plain value or a table
``{ value = ..., source = "Table 5.5, part E" }``; the source is kept beside the value so
reports can cite it. Values are addressed by dotted paths (``stringbed.initial_tension_n``).

A :class:`Schema` lists the paths a kind of preset must have and the physical constraint on
each; :func:`load` validates every value against it and raises :class:`~backhand.InputError`
naming the path. Users can keep their own files anywhere and pass a file path wherever a
preset name is accepted.
"""

from __future__ import annotations

import tomllib
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from backhand.errors import InputError
from backhand.parameters.spec import Schema as Schema
from backhand.parameters.spec import Spec as Spec

PRESET_ROOT = resources.files("backhand.parameters") / "presets"


@dataclass(frozen=True)
class Preset:
    """A validated, immutable parameter set: flat dotted paths to values, with their sources."""

    name: str
    kind: str
    values: Mapping[str, Any]
    sources: Mapping[str, str]
    description: str = ""
    origin: str = ""

    def __getitem__(self, path: str) -> Any:
        try:
            return self.values[path]
        except KeyError:
            raise InputError(path, f"no such parameter in {self.kind} preset {self.name!r}") from None

    def get(self, path: str, default: Any = None) -> Any:
        return self.values.get(path, default)

    def section(self, prefix: str) -> dict[str, Any]:
        """The values under ``prefix.``, keyed by the rest of their path."""
        head = prefix + "."
        return {k[len(head):]: v for k, v in self.values.items() if k.startswith(head)}

    def with_values(self, overrides: Mapping[str, Any], schema: Schema, prefix: str = "") -> Preset:
        """A copy with some values replaced, each validated like the file's own; errors name the
        path as the parameter set does (``prefix`` + path)."""
        values = dict(self.values)
        sources = dict(self.sources)
        for path, value in overrides.items():
            if path not in schema.specs and path not in schema.optional:
                raise InputError(prefix + path, f"no such parameter in a {self.kind} preset",
                                 "`backhand parameters --json` lists the parameter paths")
            values[path] = schema.check(path, value, prefix + path)
            sources[path] = "user override"
        return Preset(self.name, self.kind, values, sources, self.description, self.origin)


def flatten(table: Mapping[str, Any], prefix: str = "") -> tuple[dict[str, Any], dict[str, str]]:
    """Nested TOML tables to dotted paths; ``{value, source}`` leaves give the source."""
    values: dict[str, Any] = {}
    sources: dict[str, str] = {}
    for key, item in table.items():
        path = f"{prefix}{key}"
        if isinstance(item, Mapping) and "value" in item:
            values[path] = item["value"]
            sources[path] = str(item.get("source", ""))
        elif isinstance(item, Mapping):
            sub_values, sub_sources = flatten(item, path + ".")
            values.update(sub_values)
            sources.update(sub_sources)
        else:
            values[path] = item
            sources[path] = ""
    return values, sources


def bundled_names(kind: str) -> list[str]:
    """Names of the bundled presets of one kind (the folder ``presets/<kind>``)."""
    folder = PRESET_ROOT / kind
    if not folder.is_dir():
        return []
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml"))


def _read(kind: str, name_or_path: str | Path) -> tuple[dict[str, Any], str]:
    text = str(name_or_path)
    candidate = Path(text)
    if text.endswith(".toml") or candidate.suffix == ".toml":
        if not candidate.is_file():
            raise InputError(kind, f"preset file {text!r} does not exist")
        origin = str(candidate)
        raw = candidate.read_bytes()
    else:
        resource = PRESET_ROOT / kind / f"{text}.toml"
        if not resource.is_file():
            names = ", ".join(bundled_names(kind)) or "none bundled"
            raise InputError(kind, f"unknown preset {text!r}", f"choose one of {names}, or give a .toml file")
        origin = f"bundled:{kind}/{text}"
        raw = resource.read_bytes()
    try:
        return tomllib.loads(raw.decode("utf-8")), origin
    except tomllib.TOMLDecodeError as exc:
        raise InputError(kind, f"preset {text!r} is not valid TOML: {exc}") from None


def read_flat(kind: str, name_or_path: str | Path) -> tuple[dict[str, Any], dict[str, str], str]:
    """A preset file's values and sources by path, unvalidated (for showing any kind of preset)."""
    table, _ = _read(kind, name_or_path)
    meta = table.pop("meta", {})
    values, sources = flatten(table)
    return values, sources, str(meta.get("description", "")) if isinstance(meta, Mapping) else ""


def load(kind: str, name_or_path: str | Path, schema: Schema) -> Preset:
    """Read, flatten and validate a preset (a bundled name, or a path to a ``.toml`` file)."""
    table, origin = _read(kind, name_or_path)
    meta = table.pop("meta", {})
    values, sources = flatten(table)
    checked: dict[str, Any] = {}
    for path, spec in schema.specs.items():
        if path not in values:
            raise InputError(path, f"missing from {kind} preset {name_or_path!s}", "add it to the file")
        checked[path] = spec.check(path, values[path])
    for path, default in schema.optional.items():
        checked[path] = schema.check(path, values[path]) if path in values else default
        if path not in values:
            sources[path] = "backhand default when the preset does not set it (docs/decisions.md)"
    unknown = sorted(set(values) - set(checked))
    if unknown:
        raise InputError(unknown[0], f"not a parameter of a {kind} preset", "check the spelling")
    name = str(meta.get("name", Path(str(name_or_path)).stem))
    return Preset(name, kind, checked, sources, str(meta.get("description", "")), origin)


def parse_assignments(items: Iterable[str]) -> dict[str, Any]:
    """``PATH=VALUE`` strings (from ``--set``) to a dict; VALUE is read as TOML (number, bool,
    string, list), falling back to a plain string."""
    out: dict[str, Any] = {}
    for item in items:
        if "=" not in item:
            raise InputError("--set", f"expected PATH=VALUE, got {item!r}")
        path, text = (part.strip() for part in item.split("=", 1))
        try:
            out[path] = tomllib.loads(f"v = {text}")["v"]
        except tomllib.TOMLDecodeError:
            out[path] = text
    return out
