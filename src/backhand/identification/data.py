"""Reading the measurement CSV files of the identification procedures (units in the column names)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from backhand.errors import InputError
from backhand.simulation import s_mod_score


def read_table(path: str | Path, option: str, columns: list[str], optional: tuple[str, ...] = (),
               integer: tuple[str, ...] = ()) -> pd.DataFrame:
    """A CSV with the named numeric columns (any order, extra columns ignored), checked finite."""
    path = Path(path)
    if not path.is_file():
        raise InputError(option, f"file {str(path)!r} does not exist", "give the path of a CSV file")
    try:
        table = pd.read_csv(path)
    except (ValueError, pd.errors.ParserError) as exc:
        raise InputError(option, f"{path.name} is not a readable CSV file ({exc})") from None
    table.columns = [str(c).strip() for c in table.columns]
    missing = [c for c in columns if c not in table.columns]
    if missing:
        raise InputError(option, f"{path.name} has no column {missing[0]!r}",
                         f"the columns are {', '.join(columns + [f'{c} (optional)' for c in optional])}")
    if table.empty:
        raise InputError(option, f"{path.name} has no data rows")
    keep = columns + [c for c in optional if c in table.columns]
    out = table[keep].copy()
    for column in keep:
        values = pd.to_numeric(out[column], errors="coerce")
        bad = ~np.isfinite(values.to_numpy(float))
        if bad.any():
            line = int(np.argmax(bad)) + 2  # the header is line 1
            raise InputError(option, f"{path.name} line {line}: {column} is not a finite number",
                             "fill every cell with a number")
        out[column] = values
    for column in integer:
        if not np.all(out[column] == np.round(out[column])):
            raise InputError(option, f"{path.name}: {column} must hold whole numbers")
        out[column] = out[column].astype(int)
    return out


def points_of(table: pd.DataFrame, option: str, name: str) -> list[tuple[int, int]]:
    """Stringbed points (row, column) of a table, each in -1, 0, 1."""
    rows, cols = table["row"].to_numpy(), table["column"].to_numpy()
    bad = ~(np.isin(rows, (-1, 0, 1)) & np.isin(cols, (-1, 0, 1)))
    if bad.any():
        line = int(np.argmax(bad)) + 2
        raise InputError(option, f"{name} line {line}: point {rows[bad][0]},{cols[bad][0]} is not on the stringbed",
                         "row and column are each -1, 0 or 1 (as --point R,C)")
    return [(int(r), int(c)) for r, c in zip(rows, cols, strict=True)]


def read_performance(path: str | Path) -> pd.DataFrame:
    """Racket kinematics relative to the hand (4.5.2), in :mod:`backhand.simulation.s_mod_score`'s format."""
    table = read_table(path, "--performance", list(s_mod_score.COLUMNS))
    if len(table) < 2 or not np.all(np.diff(table["time_s"].to_numpy()) > 0):
        raise InputError("--performance", f"{Path(path).name}: time_s must increase over two or more rows",
                         "give the racket kinematics every 1 ms from impact")
    return table
