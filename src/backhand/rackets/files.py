"""Spec sheets in and racket presets out: one sheet, a spec TOML file, or a CSV table of many.

A converted racket is written as a preset file of the bundled presets' shape (``{value, source}``
leaves), so ``--racket my-racket.toml`` works wherever a preset name does. Before anything is
written the values pass the same schema and physical checks as a bundled preset.
"""

from __future__ import annotations

import csv
import json
import re
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from backhand.errors import InputError
from backhand.presets import Preset
from backhand.rackets.build import Built, build
from backhand.rackets.specs import FIELDS, SpecSheet, read_specs

SECTIONS = ("frame", "stringbed", "stringbed.geometry", "friction", "reference")


@dataclass(frozen=True)
class Converted:
    sheet: SpecSheet
    built: Built
    preset: Preset

    def as_json(self, file: str | None = None) -> dict:
        return {
            "racket": {"name": self.sheet.name, "file": file, "values": dict(self.built.values),
                       "sources": dict(self.built.sources)},
            "estimated": list(self.built.estimated),
            "checks": self.built.checks,
            "derived": self.built.derived,
            "specs": specs_summary(self.sheet),
            "estimated_specs": dict(self.sheet.estimated),
        }


def specs_summary(sheet: SpecSheet) -> dict[str, Any]:
    """The sheet back in its own units (what was given and what was estimated)."""
    return {"name": sheet.name, "mass_g": sheet.mass_kg * 1e3, "strung": sheet.strung,
            "balance_cm": sheet.balance_m * 100, "swingweight": sheet.swingweight_kgm2 * 1e4,
            "twistweight": None if sheet.twistweight_kgm2 is None else sheet.twistweight_kgm2 * 1e4,
            "ra": sheet.ra, "frequency_hz": sheet.frequency_hz, "head_in2": sheet.head_m2 / 0.0254**2,
            "length_in": sheet.length_m / 0.0254, "beam_mm": sheet.beam_m * 1e3,
            "pattern": f"{sheet.mains}x{sheet.crosses}", "tension_lbs": sheet.tension_n / 4.4482216152605,
            "string_gauge_mm": sheet.gauge_m * 1e3}


def validated(name: str, description: str, built: Built) -> Preset:
    """The built values as a preset, checked by the racket schema and the physical checks."""
    from backhand.presets.racket import RACKET_SCHEMA, racket_with

    values = {}
    for path, value in built.values.items():
        values[path] = RACKET_SCHEMA.check(path, value, f"racket.{path}")
    for path, default in RACKET_SCHEMA.optional.items():
        values.setdefault(path, default)
    missing = sorted(set(RACKET_SCHEMA.specs) - set(values))
    if missing:
        raise RuntimeError(f"the conversion left {missing[0]} unset")
    return racket_with(Preset(name, "rackets", values, dict(built.sources), description, "from-specs"), None)


def convert(fields: dict[str, Any], *, allow_non_itf: bool = False, default_name: str = "racket",
            rules=None) -> Converted:
    """A spec sheet to a checked preset; ``rules``: the builder's free constants (``twu``, the
    default, or ``thesis``; :func:`~backhand.rackets.rules.named_rules`)."""
    sheet = read_specs(fields, allow_non_itf=allow_non_itf, default_name=default_name)
    built = build(sheet, rules=rules)
    return Converted(sheet, built, validated(sheet.name, description(sheet), built))


def description(sheet: SpecSheet) -> str:
    state = "strung" if sheet.strung else "unstrung"
    return (f"{sheet.name}: built by backhand racket from-specs from {sheet.mass_kg * 1e3:g} g {state}, balance "
            f"{sheet.balance_m * 100:.1f} cm, swingweight {sheet.swingweight_kgm2 * 1e4:.1f} kg cm2, "
            f"{sheet.head_m2 / 0.0254**2:.0f} in2, {sheet.mains}x{sheet.crosses}, "
            f"{sheet.tension_n / 4.4482216152605:.0f} lbs")


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(float(f"{value:.10g}"))
    if isinstance(value, int):
        return str(value)
    return json.dumps(str(value))  # a TOML basic string: JSON's escapes are TOML's


def preset_text(converted: Converted) -> str:
    """The preset file: sections as the bundled presets, every value with its source."""
    sheet, built = converted.sheet, converted.built
    lines = [f"# {sheet.name}: a racket built from its spec sheet by `backhand racket from-specs`.",
             "# Sources starting 'estimated:' stand in for a spec value by a stated rule (docs/rackets.md).",
             "[meta]", f"name = {_toml_value(slug(sheet.name))}", f"description = {_toml_value(description(sheet))}"]
    for section in SECTIONS:
        head = section + "."
        rows = [(path[len(head):], value) for path, value in built.values.items()
                if path.startswith(head) and "." not in path[len(head):]]
        if not rows:
            continue
        lines += ["", f"[{section}]"]
        for key, value in rows:
            source = built.sources.get(f"{section}.{key}", "")
            lines.append(f"{key} = {{ value = {_toml_value(value)}, source = {_toml_value(source)} }}")
    return "\n".join(lines) + "\n"


def slug(name: str) -> str:
    """A file-safe name: letters, digits, dots and dashes."""
    text = re.sub(r"[^A-Za-z0-9.]+", "-", name.strip()).strip("-.").lower()
    return text or "racket"


def read_spec_file(path: str | Path) -> dict[str, Any]:
    """A spec sheet in TOML: the field names as keys, at the top or under ``[specs]``."""
    from backhand.presets import check_regular_file, decode_preset

    text = str(path)
    if not text.endswith(".toml"):
        raise InputError("--from", f"{text!r} is not a .toml file", "give a spec sheet as FILE.toml")
    check_regular_file("--from", text, Path(text))
    table = decode_preset("--from", text, Path(text).read_bytes())
    table = table.get("specs", table)
    table.pop("meta", None)
    nested = [key for key, value in table.items() if isinstance(value, dict)]
    if nested:
        raise InputError(f"--from {nested[0]}", "is a table, not a spec field",
                         f"write the fields ({', '.join(FIELDS[:4])} ...) as plain keys")
    return table


def read_spec_table(path: str | Path) -> list[dict[str, str]]:
    """The rows of a CSV table of spec sheets (one racket a row, the field names as columns)."""
    from backhand.presets import check_regular_file

    text = str(path)
    check_regular_file("--csv", text, Path(text))
    try:
        with open(text, newline="", encoding="utf-8-sig") as handle:
            rows = list(csv.DictReader(handle))
    except (UnicodeDecodeError, csv.Error) as exc:
        raise InputError("--csv", f"cannot read {text!r} as a CSV table: {exc}", "save it as UTF-8 CSV") from None
    if not rows:
        raise InputError("--csv", f"{text!r} has no rows", "give a header line and one racket a row")
    if None in rows[0]:
        raise InputError("--csv", "a row has more cells than the header has names", "check the commas")
    return rows


def convert_table(rows: list[dict[str, str]], *, allow_non_itf: bool = False,
                  skip_bad_rows: bool = False, rules=None) -> tuple[list[Converted], list[dict], float]:
    """Every row converted (a bad row refused, naming it, unless ``skip_bad_rows``); the
    conversions, the rows refused with why, and the seconds it took."""
    started = time.perf_counter()
    done, refused, names = [], [], set()
    for number, row in enumerate(rows, start=2):  # line numbers as an editor shows them (the header is 1)
        try:
            converted = convert(row, allow_non_itf=allow_non_itf, default_name=f"row-{number}", rules=rules)
            name = slug(converted.sheet.name)
            if name in names:
                raise InputError("name", f"{converted.sheet.name!r} is the name of an earlier row",
                                 "give every row its own name")
            names.add(name)
            done.append(converted)
        except InputError as exc:
            if not skip_bad_rows:
                raise InputError(f"--csv line {number}", str(exc), "fix the row, or --skip-bad-rows") from None
            refused.append({"line": number, "name": row.get("name", ""), "error": str(exc)})
    return done, refused, time.perf_counter() - started


def summary_row(converted: Converted, file: str | None) -> dict[str, Any]:
    sheet, built = converted.sheet, converted.built
    worst = max((abs(c["relative_error"]) for c in built.checks.values()), default=0.0)
    return {"name": sheet.name, "file": file, "mass_g": round(sheet.mass_kg * 1e3, 2),
            "balance_cm": round(sheet.balance_m * 100, 2), "swingweight": round(sheet.swingweight_kgm2 * 1e4, 1),
            "frequency_hz": round(built.derived["frequency_hz"], 1), "ra": round(built.derived["ra"], 1),
            "handle_mass_g": round(built.values["frame.handle_mass_kg"] * 1e3, 1),
            "head_mass_g": round(built.values["frame.head_mass_kg"] * 1e3, 1),
            "out_of_plane_stiffness_nm_rad": round(built.values["frame.out_of_plane_stiffness_nm_rad"], 1),
            "initial_tension_n": round(built.values["stringbed.initial_tension_n"], 1),
            "estimated_specs": ";".join(sorted(sheet.estimated)), "worst_check_relative_error": worst}
