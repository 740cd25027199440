"""Printing a command's result: one JSON object with ``--json``, readable text otherwise."""

from __future__ import annotations

import json
import sys


def emit(result: dict, as_json: bool, text: str | None = None) -> None:
    """Print a command's result: one JSON object with --json, readable text otherwise."""
    if as_json:
        json.dump(result, sys.stdout, default=_jsonable)
        sys.stdout.write("\n")
    else:
        print(text if text is not None else _as_text(result))


def _jsonable(value):
    try:
        return value.tolist()
    except AttributeError:
        return str(value)


def _as_text(result: dict, indent: str = "") -> str:
    lines = []
    for key, value in result.items():
        if isinstance(value, dict):
            lines.append(f"{indent}{key}:")
            lines.append(_as_text(value, indent + "  "))
        elif isinstance(value, float):
            lines.append(f"{indent}{key}: {value:.6g}")
        else:
            lines.append(f"{indent}{key}: {value}")
    return "\n".join(lines)
