"""Printing a command's result: one strict JSON object with ``--json``, readable text otherwise.

No NaN or infinity ever reaches the output: a non-finite number (an undefined quantity) is
printed as ``null`` and named in the result's ``warnings`` list, so strict JSON parsers accept
every result.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import sys


def emit(result: dict, as_json: bool, text: str | None = None) -> None:
    """Print a command's result: one JSON object with --json, readable text otherwise."""
    clean, undefined = finite_or_null(result)
    if undefined:
        warnings = list(clean.get("warnings") or [])
        warnings += [f"{path} is undefined (not a finite number); reported as null" for path in undefined]
        clean["warnings"] = warnings
        for line in warnings:
            print(f"backhand: warning: {line}", file=sys.stderr)
    if as_json:
        sys.stdout.write(json.dumps(clean, allow_nan=False) + "\n")
    else:
        print(text if text is not None and not undefined else _as_text(clean))


def finite_or_null(value, path: str = "") -> tuple[object, list[str]]:
    """``value`` made JSON-safe (arrays to lists, numpy numbers to Python numbers, other objects
    to text) with every non-finite number replaced by None; also the paths that were replaced."""
    undefined: list[str] = []

    def walk(item, where):
        if isinstance(item, dict):
            return {str(k): walk(v, f"{where}.{k}" if where else str(k)) for k, v in item.items()}
        if isinstance(item, list | tuple):
            return [walk(v, f"{where}[{i}]") for i, v in enumerate(item)]
        if item is None or isinstance(item, bool | str | int):
            return item
        if isinstance(item, float):
            if math.isfinite(item):
                return item
            undefined.append(where)
            return None
        if hasattr(item, "tolist"):  # numpy arrays and scalars
            return walk(item.tolist(), where)
        return str(item)

    return walk(value, path), undefined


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


@contextlib.contextmanager
def native_stdout_to_stderr():
    """While a command runs, what compiled libraries print on file descriptor 1 (LAPACK's "On
    entry to DLASCL ...", say) goes to standard error, so standard output holds only the result.
    Python's ``sys.stdout`` keeps writing to the real standard output."""
    try:
        out_fd, err_fd = sys.stdout.fileno(), sys.stderr.fileno()
    except (AttributeError, OSError, ValueError):  # captured streams (tests): no descriptor to protect
        yield
        return
    original = sys.stdout
    original.flush()
    kept = os.dup(out_fd)
    os.dup2(err_fd, out_fd)
    sys.stdout = open(os.dup(kept), "w", encoding=original.encoding, errors=original.errors)  # noqa: SIM115
    try:
        yield
    finally:
        sys.stdout.flush()
        sys.stdout.close()
        sys.stdout = original
        os.dup2(kept, out_fd)
        os.close(kept)
