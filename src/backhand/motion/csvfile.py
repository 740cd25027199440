"""The joint-angle CSV format: read, validate, write.

A file is optional ``# key: value`` header lines, then a comma-separated table with one header
row. Required columns: time, then the 14 inputs of :data:`backhand.motion.columns.SIGNALS`, each
named ``<signal>_<unit>``; the suffix declares the unit and is converted to SI on reading:

* time: ``time_s`` or ``time_ms``
* thorax position: ``_m`` or ``_mm``
* angles: ``_rad`` or ``_deg``

Column order does not matter, and other columns (e.g. a frame number) are ignored. Every
problem raises :class:`~backhand.InputError` naming the column.
"""

from __future__ import annotations

import csv
import io
import math
import stat
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from backhand.errors import InputError
from backhand.motion.columns import SIGNALS, UNITS

MIN_SAMPLES = 8  # a quintic spline needs well over its degree in data points
# Physical bounds, in SI after unit conversion: joint angles may be unwrapped past a turn but no
# human joint turns two full turns within a stroke; the thorax stays within a court; a motion
# clip is seconds, not hours. A value beyond these is a unit slip or a corrupt file.
LIMITS = {"time": 3600.0, "length": 50.0, "angle": 4 * math.pi}


@dataclass(frozen=True)
class MotionTable:
    """Validated samples in SI units: ``time_s`` (n,), ``values`` (n, 14) in canonical order."""

    time_s: np.ndarray
    values: np.ndarray
    metadata: dict[str, str] = field(default_factory=dict)
    source: str = ""


def _find(columns: list[str], base: str, kind: str) -> tuple[str, float]:
    """The column for ``base`` and its SI factor; errors name the offending column."""
    accepted = UNITS[kind]
    matches = [c for c in columns if c.startswith(base + "_") and c[len(base) + 1:] in accepted]
    if len(matches) > 1:
        raise InputError(matches[1], f"{base} is given twice ({', '.join(matches)})", "keep one column")
    if matches:
        return matches[0], accepted[matches[0][len(base) + 1:]]
    suffixes = " or ".join(f"_{u}" for u in accepted)
    for c in columns:
        suffix = c[len(base) + 1:]
        if c.startswith(base + "_") and "_" not in suffix:
            raise InputError(c, f"unit suffix '_{suffix}' is not accepted for a {kind} column",
                             f"use {suffixes}")
    raise InputError(f"{base}_{next(iter(accepted))}", "missing column",
                     f"add a column {base} with unit {suffixes}")


def _header(lines: list[str]) -> tuple[dict[str, str], int]:
    metadata = {}
    for i, line in enumerate(lines):
        stripped = line.strip()
        if not stripped.startswith("#"):
            return metadata, i
        key, sep, value = stripped[1:].partition(":")
        if sep:
            metadata[key.strip()] = value.strip()
    return metadata, len(lines)


def read_table(text: str, source: str = "") -> MotionTable:
    """Parse and validate CSV text."""
    lines = text.splitlines()
    metadata, start = _header(lines)
    body = "\n".join(lines[start:])
    if not body.strip():
        raise InputError("motion", f"no table in {source or 'the file'}", "add a header row and samples")
    _check_row_lengths(lines, start, source)
    try:
        frame = pd.read_csv(io.StringIO(body), skipinitialspace=True, dtype=str)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, ValueError) as exc:
        raise InputError("motion", f"{source or 'the file'} is not a readable CSV table ({exc})",
                         "one header row, then one comma-separated row per sample") from None
    frame.columns = [str(c).strip() for c in frame.columns]
    columns = list(frame.columns)
    wanted = [("time", "time")] + [(s.name, s.kind) for s in SIGNALS]
    found = [_find(columns, base, kind) for base, kind in wanted]
    if len(frame) < MIN_SAMPLES:
        raise InputError(found[0][0], f"only {len(frame)} samples", f"give at least {MIN_SAMPLES}")
    data = np.empty((len(frame), len(found)))
    for j, (name, factor) in enumerate(found):
        numbers = pd.to_numeric(frame[name].str.strip(), errors="coerce").to_numpy(dtype=float)
        bad = np.flatnonzero(~np.isfinite(numbers))
        if bad.size:
            row = int(bad[0])
            raw = frame[name].iloc[row]
            empty = raw is None or str(raw).strip().lower() in ("", "nan")
            what = "missing value" if empty else f"not a number: {raw!r}"
            raise InputError(name, f"row {row + 1} of the table: {what}",
                             "fill or interpolate the gap before loading")
        data[:, j] = numbers * factor
        kind = "time" if j == 0 else SIGNALS[j - 1].kind
        limit = LIMITS[kind]
        over = np.flatnonzero(np.abs(data[:, j]) > limit)
        if over.size:
            row = int(over[0])
            raise InputError(name, f"row {row + 1} of the table: {frame[name].iloc[row]} is outside the "
                             f"physical range of a {kind} (|value| <= {limit / factor:g} in this column's unit)",
                             "check the units and the file")
    time = data[:, 0]
    steps = np.diff(time)
    if np.any(steps <= 0):
        row = int(np.flatnonzero(steps <= 0)[0]) + 1
        raise InputError(found[0][0],
                         f"time must increase strictly; row {row + 1} ({time[row]:g} s) does not",
                         "sort the rows and remove duplicate samples")
    return MotionTable(time, data[:, 1:], metadata, source)


def read_csv(path: str | Path) -> MotionTable:
    """Read a joint-angle CSV file (see the module notes for the format)."""
    path = Path(path)
    if not str(path).strip():
        raise InputError("motion", "the file name is empty", "give the path of a motion CSV")
    try:
        mode = path.stat().st_mode
    except OSError:
        raise InputError("motion", f"file {str(path)!r} does not exist", "check the path") from None
    if not stat.S_ISREG(mode):
        raise InputError("motion", f"{str(path)!r} is not a regular file", "give the path of a motion CSV")
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise InputError("motion", f"cannot read {str(path)!r}: {exc.strerror}", "check its permissions") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[:exc.start].count(b"\n") + 1
        raise InputError("motion", f"{path} is not UTF-8 text (line {line})", "save the file as UTF-8") from None
    try:
        return read_table(text, str(path))
    except InputError as exc:  # name the file as well as the column or line
        if str(path) in exc.problem:
            raise
        raise InputError(exc.field, f"{exc.problem} (in {path})", exc.fix) from None


def _check_row_lengths(lines: list[str], start: int, source: str) -> None:
    """Every row has as many fields as the header (pandas would fail with a parser message)."""
    width = None
    for number, row in enumerate(csv.reader(lines[start:]), start=start + 1):
        if not row or not any(cell.strip() for cell in row):
            continue
        if width is None:
            width = len(row)
        elif len(row) != width:
            raise InputError("motion", f"line {number} of {source or 'the file'} has {len(row)} fields, the "
                             f"header {width}", "give every row one value per column")


def write_csv(path: str | Path, time_s, values, metadata: dict[str, str] | None = None,
              angle_unit: str = "deg", digits: int = 9) -> None:
    """Write samples (SI, canonical order) in the CSV format; angles in ``angle_unit``."""
    Path(path).write_text(csv_text(time_s, values, metadata, angle_unit, digits), encoding="utf-8")


def csv_text(time_s, values, metadata: dict[str, str] | None = None, angle_unit: str = "deg",
             digits: int = 9) -> str:
    """The CSV file :func:`write_csv` writes, as text (for a caller that writes it atomically)."""
    if angle_unit not in UNITS["angle"]:
        raise InputError("angle_unit", f"unknown unit {angle_unit!r}", "use rad or deg")
    values = np.asarray(values, dtype=float)
    header = ["time_s"]
    scaled = [np.asarray(time_s, dtype=float)]
    for j, s in enumerate(SIGNALS):
        unit = "m" if s.kind == "length" else angle_unit
        header.append(f"{s.name}_{unit}")
        scaled.append(values[:, j] / UNITS[s.kind][unit])
    out = [f"# {k}: {v}" for k, v in (metadata or {}).items()]
    out.append(",".join(header))
    for row in np.column_stack(scaled):
        out.append(",".join(f"{v:.{digits}g}" for v in row))
    return "\n".join(out) + "\n"
