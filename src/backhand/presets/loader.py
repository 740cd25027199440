"""Reading preset files: bundled TOML files with the source of every value, or the user's own.

A preset file holds nested tables. Each leaf is either a plain value or a table
``{ value = ..., source = "Table 5.5, part E" }``; the source is kept beside the value so
reports can cite it. Values are addressed by dotted paths (``stringbed.initial_tension_n``).

A :class:`Schema` lists the paths a kind of preset must have and the physical constraint on
each; :func:`load` validates every value against it and raises :class:`~backhand.InputError`
naming the path. Users can keep their own files anywhere and pass a file path wherever a
preset name is accepted.
"""

from __future__ import annotations

import difflib
import hashlib
import os
import stat
import time
import tomllib
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from types import MappingProxyType
from typing import Any

from backhand.errors import InputError
from backhand.presets.spec import Schema, near_misses

PRESET_ROOT = resources.files("backhand.presets") / "data"  # the bundled preset files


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
                close = near_misses(path, [*schema.specs, *schema.optional])
                raise InputError(prefix + path, f"no such parameter in a {self.kind} preset",
                                 f"did you mean {', '.join(prefix + c for c in close)}?" if close
                                 else "`backhand parameters --json` lists the parameter paths")
            values[path] = schema.check(path, value, prefix + path)
            sources[path] = "user override"
        return Preset(self.name, self.kind, values, sources, self.description, self.origin)


_LEAF_KEYS = {"value", "source"}


def flatten(table: Mapping[str, Any], prefix: str = "", origin: str = "") -> tuple[dict[str, Any], dict[str, str]]:
    """Nested TOML tables to dotted paths; ``{value, source}`` leaves give the source. A leaf table
    with other keys, or a source that is not text, is refused (naming ``origin``, the file)."""
    values: dict[str, Any] = {}
    sources: dict[str, str] = {}
    where = f" in {origin}" if origin else ""
    for key, item in table.items():
        path = f"{prefix}{key}"
        if isinstance(item, Mapping) and "value" in item:
            extra = sorted(set(item) - _LEAF_KEYS)
            if extra:
                raise InputError(path, f"a {{value, source}} entry{where} has the unexpected key {extra[0]!r}",
                                 "write it as { value = ..., source = \"...\" }")
            source = item.get("source", "")
            if not isinstance(source, str):
                raise InputError(f"{path}.source", f"expected text{where}, got {source!r}",
                                 "quote the source, e.g. source = \"Table 5.5\"")
            values[path] = item["value"]
            sources[path] = source
        elif isinstance(item, Mapping):
            sub_values, sub_sources = flatten(item, path + ".", origin)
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


# What a user's file of each kind is called in a refusal (the bundled ones are presets).
_FILE_NOUNS = {"trials": "trial file", "rackets": "racket file", "balls": "ball file", "subjects": "measurement file",
               "strength": "strength file", "players": "player-level file", "defaults": "defaults file"}


def _noun(kind: str) -> str:
    return _FILE_NOUNS.get(kind, f"{kind} preset file")


def check_regular_file(kind: str, text: str, path: Path) -> None:
    """Refuse, without opening it, a preset path that is missing or not a plain file (a folder or
    a FIFO would fail or block later with a misleading message)."""
    noun = _noun(kind)
    try:
        mode = path.stat().st_mode
    except FileNotFoundError:
        raise InputError(noun, f"{text!r} does not exist", "check the path") from None
    except OSError as exc:
        raise InputError(noun, f"cannot read {text!r}: {exc.strerror}", "check the path") from None
    if stat.S_ISDIR(mode):
        raise InputError(noun, f"{text!r} is a folder, not a {noun}", "give the path of a .toml file")
    if not stat.S_ISREG(mode):
        raise InputError(noun, f"{text!r} is not a regular file (a pipe or device)", "give the path of a .toml file")


def decode_preset(kind: str, text: str, raw: bytes) -> dict[str, Any]:
    """A preset's bytes to its table; undecodable or malformed text is an InputError with its line."""
    noun = _noun(kind) if text.endswith(".toml") else f"{kind} preset"
    try:
        body = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[:exc.start].count(b"\n") + 1
        raise InputError(noun, f"{text!r} is not UTF-8 text (byte {exc.start}, line {line})",
                         "save the file as UTF-8") from None
    try:
        return tomllib.loads(body)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(noun, f"{text!r} is not valid TOML: {exc}", "fix the line named") from None


def _read(kind: str, name_or_path: str | Path) -> tuple[dict[str, Any], str]:
    text = str(name_or_path)
    if not text.strip():
        raise InputError(kind, "the preset name is empty", "give a bundled preset name or a .toml file")
    candidate = Path(text)
    if text.endswith(".toml") or candidate.suffix == ".toml":
        check_regular_file(kind, text, candidate)
        origin = str(candidate)
        try:
            raw = candidate.read_bytes()
        except OSError as exc:
            raise InputError(kind, f"cannot read preset file {text!r}: {exc.strerror}", "check its permissions") \
                from None
    else:
        resource = PRESET_ROOT / kind / f"{text}.toml"
        if "/" in text or "\\" in text or not resource.is_file():
            names = ", ".join(bundled_names(kind)) or "none bundled"
            raise InputError(kind, f"unknown preset {text!r}", f"choose one of {names}, or give a .toml file")
        origin = f"bundled:{kind}/{text}"
        raw = resource.read_bytes()
    return decode_preset(kind, text, raw), origin


def _meta(table: dict[str, Any], origin: str) -> dict[str, Any]:
    """The file's ``[meta]`` table (name, description), checked: text values only."""
    meta = table.pop("meta", {})
    if not isinstance(meta, Mapping):
        raise InputError("meta", f"must be a table in {origin}, got {meta!r}",
                         'write [meta] with name = "..." and description = "..."')
    for key in ("name", "description"):
        if key in meta and not (isinstance(meta[key], str) and meta[key].strip()):
            raise InputError(f"meta.{key}", f"must be non-empty text in {origin}, got {meta[key]!r}",
                             f'write {key} = "..."')
    return dict(meta)


def read_flat(kind: str, name_or_path: str | Path) -> tuple[dict[str, Any], dict[str, str], str]:
    """A preset file's values and sources by path, unvalidated (for showing any kind of preset)."""
    table, origin = _read(kind, name_or_path)
    meta = _meta(table, origin)
    values, sources = flatten(table, origin=origin)
    return values, sources, str(meta.get("description", ""))


def in_file(exc: InputError, origin: str) -> InputError:
    """The same error with the file it came from named (once)."""
    if origin in exc.problem:
        return exc
    return InputError(exc.field, f"{exc.problem} (in {origin})", exc.fix)


def _check_untyped_optional(path: str, value: Any, default: Any, origin: str) -> Any:
    """An optional value without a spec must at least have its default's type."""
    same_type = type(value) is type(default) or (
        isinstance(default, float) and isinstance(value, int) and not isinstance(value, bool))
    if default is None or same_type:
        return value
    raise InputError(path, f"expected {type(default).__name__} in {origin}, got {value!r}",
                     f"e.g. {path} = {default!r}")


_LOADED: dict[tuple, Preset] = {}


_STAMPS: dict[tuple, tuple[str, str]] = {}  # (path, its stat) -> (resolved path, digest)
SETTLED_S = 2.0  # a file's stamp is kept once it is this much older than its last change


def _file_stamp(kind: str, name_or_path: str | Path) -> tuple | None:
    """Which file a preset name or path means, and a digest of its bytes (None when it is not a
    plain readable file: the full read then says why). Resolving and hashing took 75 us a load,
    a few loads a run: so the answer is kept per (path, device, inode, size, change times), but
    only for a file whose last change is :data:`SETTLED_S` old, since a file rewritten within one
    tick of the clock can keep its times (git's "racily clean" entries)."""
    text = str(name_or_path)
    path = Path(text) if text.endswith(".toml") else Path(str(PRESET_ROOT / kind / f"{text}.toml"))
    try:
        info = os.stat(path)
        if not stat.S_ISREG(info.st_mode):
            return None
        key = (text, kind, info.st_dev, info.st_ino, info.st_size, info.st_mtime_ns, info.st_ctime_ns)
        kept = _STAMPS.get(key)
        if kept is not None:
            return kept
        stamp = str(path.resolve()), hashlib.sha1(path.read_bytes()).hexdigest()
    except (OSError, ValueError):
        return None
    if time.time_ns() - max(info.st_mtime_ns, info.st_ctime_ns) > SETTLED_S * 1e9:
        _STAMPS[key] = stamp
    return stamp


def load(kind: str, name_or_path: str | Path, schema: Schema) -> Preset:
    """Read, flatten and validate a preset (a bundled name, or a path to a ``.toml`` file). A file
    is parsed and validated once per content (a prepared problem reads nothing; this makes
    repeated public calls cheap too); the preset returned is read-only."""
    stamp = _file_stamp(kind, name_or_path)
    key = (kind, str(name_or_path), id(schema), stamp)
    if stamp is not None and key in _LOADED:
        return _LOADED[key]
    preset = _load(kind, name_or_path, schema)
    if stamp is not None:
        _LOADED[key] = preset
    return preset


def _load(kind: str, name_or_path: str | Path, schema: Schema) -> Preset:
    table, origin = _read(kind, name_or_path)
    meta = _meta(table, origin)
    values, sources = flatten(table, origin=origin)
    known = set(schema.specs) | set(schema.optional)
    unknown = sorted(set(values) - known)
    if unknown:
        close = difflib.get_close_matches(unknown[0], sorted(known), n=1)
        raise InputError(unknown[0], f"not a parameter of a {kind} preset ({origin})",
                         f"did you mean {close[0]}?" if close else "check the spelling")
    checked: dict[str, Any] = {}
    try:
        for path, spec in schema.specs.items():
            if path not in values:
                raise InputError(path, f"missing from {kind} preset {origin}", "add it to the file")
            checked[path] = spec.check(path, values[path])
        for path, default in schema.optional.items():
            if path not in values:
                checked[path] = default
                sources[path] = "backhand default when the preset does not set it (docs/decisions.md)"
            elif schema.spec(path) is not None:
                checked[path] = schema.check(path, values[path])
            else:
                checked[path] = _check_untyped_optional(path, values[path], default, origin)
    except InputError as exc:
        raise in_file(exc, origin) from None
    name = str(meta.get("name", Path(str(name_or_path)).stem))
    return Preset(name, kind, MappingProxyType(checked), MappingProxyType(sources), str(meta.get("description", "")),
                  origin)


def parse_assignments(items: Iterable[str]) -> dict[str, Any]:
    """``PATH=VALUE`` strings (from ``--set``) to a dict; VALUE is read as TOML (number, bool,
    string, list), falling back to a plain string. An empty path or value is refused."""
    out: dict[str, Any] = {}
    for item in items:
        if "=" not in item:
            raise InputError("--set", f"expected PATH=VALUE, got {item!r}", "e.g. --set racket.frame.length_m=0.69")
        path, text = (part.strip() for part in item.split("=", 1))
        if not path:
            raise InputError("--set", f"{item!r} names no parameter", "give PATH=VALUE; `backhand parameters` "
                             "lists the paths")
        if not text:
            raise InputError(path, "--set gives no value", f"give {path}=VALUE")
        try:
            out[path] = tomllib.loads(f"v = {text}")["v"]
        except tomllib.TOMLDecodeError:
            out[path] = text
    return out
