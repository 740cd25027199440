"""The measured rackets of Tennis Warehouse University (presets/measured_rackets/twu-specs.csv; its
source in twu-specs.source.txt beside it): read, rid of data errors, split once into a calibration
part and a held-out part, and turned into spec sheets of the builder's fields.

Data errors: a row with a value outside :data:`PLAUSIBLE` (a head of 11 in2, a 23 in racket) is
left out, and listed. The split is a fixed rule on the rows sorted by TWU code: every fifth (the
5th, 10th, ...) is held out. Nothing random, nothing fitted: the same rows on every machine.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from backhand.presets import PRESET_ROOT

TWU_CSV = PRESET_ROOT / "measured_rackets" / "twu-specs.csv"
TWU_SOURCE = ("Tennis Warehouse University racquet database, measured strung specs (presets/measured_rackets/"
              "twu-specs.csv; source in twu-specs.source.txt)")
# Outside these a value is not a racket's but a data error (the README of the set warns of some):
# the builder's own ranges narrowed to adult frames, which the rest of the set fills.
PLAUSIBLE = {
    "headsize_in2": (85.0, 140.0),
    "length_in": (26.0, 29.5),
    "weight_g": (200.0, 420.0),
    "balance_cm": (28.0, 42.0),
    "swingweight": (250.0, 420.0),
    "flex_rdc": (40.0, 85.0),
    "twistweight": (7.0, 26.0),
    "vibration_hz": (80.0, 250.0),
}
HELD_OUT_EVERY = 5
NUMERIC = ("headsize_in2", "length_in", "weight_g", "balance_cm", "swingweight", "flex_rdc", "power_acor",
           "twistweight", "vibration_hz", "sweet")
# Builder field -> TWU column.
FIELD_COLUMNS = {"mass_g": "weight_g", "balance_cm": "balance_cm", "swingweight": "swingweight",
                 "twistweight": "twistweight", "ra": "flex_rdc", "head_in2": "headsize_in2", "length_in": "length_in",
                 "frequency_hz": "vibration_hz"}


@dataclass(frozen=True)
class Measured:
    """The clean rackets (a table sorted by code), the rows left out as data errors, and the split."""

    table: object  # pandas.DataFrame
    errors: list[dict]

    @property
    def held_out(self):
        return self.table[np.arange(len(self.table)) % HELD_OUT_EVERY == HELD_OUT_EVERY - 1]

    @property
    def calibration(self):
        return self.table[np.arange(len(self.table)) % HELD_OUT_EVERY != HELD_OUT_EVERY - 1]


@lru_cache(maxsize=1)
def twu_rackets() -> Measured:
    import pandas as pd

    raw = pd.read_csv(TWU_CSV, dtype={"code": str, "brand": str, "model": str})
    raw[list(NUMERIC)] = raw[list(NUMERIC)].astype(float)
    bad = np.zeros(len(raw), dtype=bool)
    errors = []
    for column, (low, high) in PLAUSIBLE.items():
        out = ~raw[column].between(low, high)
        for row in raw[out & ~bad].itertuples():
            errors.append({"code": row.code, "racket": f"{row.brand} {row.model}", "column": column,
                           "value": float(getattr(row, column)), "plausible": [low, high]})
        bad |= out.to_numpy()
    table = raw[~bad].sort_values("code", kind="stable").reset_index(drop=True)
    return Measured(table, errors)


def spec_fields(row, leave_out: tuple[str, ...] = ()) -> dict:
    """One TWU row (a pandas row or mapping) as a builder spec sheet, strung, without ``leave_out``."""
    fields = {"name": str(row["code"]), "strung": True}
    for field, column in FIELD_COLUMNS.items():
        if field not in leave_out:
            fields[field] = float(row[column])
    return fields
