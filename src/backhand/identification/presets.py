"""Writing identified parameters as a preset file that ``--racket`` / ``--ball`` accept.

The package reads presets with ``tomllib``, which cannot write; the files are simple enough
(tables of ``{ value, source }`` leaves) that a few lines here do it rather than adding a
dependency.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from pathlib import Path

from backhand.errors import InputError
from backhand.presets import Preset


def _toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int | float):
        if not math.isfinite(value):
            raise ValueError(f"cannot write the non-finite value {value!r} to a preset")
        return repr(float(value)) if isinstance(value, float) else str(value)
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    return json.dumps(str(value))  # a JSON string is a valid TOML basic string


def write_preset(path: str | Path, base: Preset, identified: Mapping[str, float], source: str, name: str,
                 description: str) -> Path:
    """``base`` with the ``identified`` values (paths as in the preset, no ``racket.`` prefix),
    each carrying ``source``; every other value keeps its own source."""
    path = Path(path)
    if path.suffix != ".toml":
        raise InputError("--out", f"{path} is not a .toml file", "give a file name ending in .toml")
    unknown = sorted(set(identified) - set(base.values))
    if unknown:
        raise KeyError(f"{unknown[0]} is not a path of the {base.kind} preset")
    tables: dict[str, list[str]] = {}
    for key, value in base.values.items():
        if value is None:
            continue  # an optional value the base preset leaves unset
        head, _, rest = key.rpartition(".")  # "" for a top-level value (a ball preset's)
        given = key in identified
        leaf = identified[key] if given else value
        cite = source if given else base.sources.get(key, "")
        tables.setdefault(head, []).append(f"{rest} = {{ value = {_toml_value(leaf)}, source = {_toml_value(cite)} }}")
    lines = ["# Written by backhand identify. Identified values name their data in their source.",
             *tables.pop("", []), "", "[meta]", f"name = {_toml_value(name)}",
             f"description = {_toml_value(description)}", ""]
    for head, rows in tables.items():  # top-level values must come before the first table
        lines += [f"[{head}]", *rows, ""]
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines))
    return path
