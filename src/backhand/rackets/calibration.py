"""The spec-sheet builder calibrated on measured rackets, and checked on rackets it never saw.

Two of the builder's rules have constants no spec value fixes (:class:`~backhand.rackets.rules.
Rules`): the RA rule (how stiff the pin is for a given RA) and the hoop's width when
no twistweight is given. Both are fitted here on the calibration part of the Tennis Warehouse
University set (:mod:`backhand.rackets.twu`) by ordinary least squares, in closed
form, so the fit repeats to the bit:

- RA rule: each calibration racket is built from its mass, balance, swingweight, RA, length and head;
  the pin stiffness that puts the model's free-free mode at TWU's measured vibration frequency is
  found (``modes.stiffness_for_frequency``) and log(k / d^2) is fitted on log(RA / 65):
  k = constant x (RA / 65)^exponent x d^2.
- hoop: the model's twistweight is linear in the hoop's squared half width b^2, so the b each racket
  needs for its measured twistweight is exact; b over the head's own half width is fitted on the
  head size, mass, balance and swingweight (rules.HOOP_TERMS). Rackets whose b lies outside
  what the builder accepts for a given twistweight are left out of this fit (counted).

Then every held-out racket is built from the same specs by the fitted rules, and its model
frequency and twistweight are compared with TWU's, beside a plain linear regression on the same
six columns fitted on the same calibration part (the baseline to beat).
"""

from __future__ import annotations

import math

import numpy as np

from backhand.errors import InputError
from backhand.rackets import modes
from backhand.rackets.build import FRAME_WALL_M, BuildLookup, build
from backhand.rackets.rules import (  # noqa: F401 (twu_rules: re-exported)
    HOOP_TERMS,
    THESIS_RULES,
    Rules,
    sheet_value,
    twu_rules,
)
from backhand.rackets.specs import read_specs
from backhand.rackets.twu import HELD_OUT_EVERY, TWU_SOURCE, Measured, spec_fields, twu_rackets

INPUTS = ("mass_g", "balance_cm", "swingweight", "ra", "head_in2", "length_in")  # what a prediction starts from
BASELINE_COLUMNS = ("weight_g", "balance_cm", "swingweight", "flex_rdc", "headsize_in2", "length_in")


def _built(row, rules: Rules):
    """The racket of a TWU row from the six input specs (no twistweight, no frequency), or None
    where the builder refuses it (with why)."""
    try:
        sheet = read_specs(spec_fields(row, leave_out=("twistweight", "frequency_hz")), allow_non_itf=True)
        return sheet, build(sheet, rules=rules), None
    except InputError as exc:
        return None, None, str(exc)


def _needs(table) -> dict[str, np.ndarray]:
    """Per racket: RA, the stiffness and lever its measured frequency needs, the hoop ratio its
    measured twistweight needs (NaN where the builder's bounds exclude it) and the hoop terms."""
    out = {k: [] for k in ("code", "ra", "stiffness", "lever", "hoop_ratio", *HOOP_TERMS)}
    refused = []
    for _, row in table.iterrows():
        sheet, built, why = _built(row, THESIS_RULES)
        if built is None:
            refused.append({"code": row["code"], "error": why})
            continue
        look = BuildLookup(built.values)
        stiffness = modes.stiffness_for_frequency(look, float(row["vibration_hz"]))
        derived = built.derived
        b0 = derived["hoop_half_width_m"]
        b2 = b0**2 + (float(row["twistweight"]) * 1e-4 - derived["twistweight_kgm2"]) / derived["twistweight_per_b2_kg"]
        half = sheet.surface_width_m / 2
        ratio = math.sqrt(b2) / b0 if b2 > 0 and 0.8 * half <= math.sqrt(b2) <= 1.5 * (half + FRAME_WALL_M) \
            else math.nan
        for key, value in (("code", row["code"]), ("ra", sheet.ra), ("stiffness", stiffness),
                           ("lever", built.values["frame.length_m"] - built.values["frame.pin_from_butt_m"]),
                           ("hoop_ratio", ratio), *((n, sheet_value(sheet, n)) for n in HOOP_TERMS)):
            out[key].append(value)
    arrays = {k: np.array(v) if k != "code" else v for k, v in out.items()}
    arrays["refused"] = refused
    return arrays


def fit(measured: Measured | None = None) -> tuple[Rules, dict]:
    """The TWU rules fitted on the calibration part, and what the fit used."""
    measured = measured or twu_rackets()
    needs = _needs(measured.calibration)
    ra_design = np.column_stack([np.ones(len(needs["ra"])), np.log(needs["ra"] / 65.0)])
    (log_c, exponent), *_ = np.linalg.lstsq(ra_design, np.log(needs["stiffness"] / needs["lever"] ** 2), rcond=None)
    keep = np.isfinite(needs["hoop_ratio"])
    terms = (needs[n][keep] / ref - 1 for n, ref in HOOP_TERMS.items())
    hoop_design = np.column_stack([np.ones(int(keep.sum())), *terms])
    (factor, *coefficients), *_ = np.linalg.lstsq(hoop_design, needs["hoop_ratio"][keep], rcond=None)
    n = len(measured.calibration)
    source = (f"fitted on {len(needs['ra'])} of the {n} calibration rackets of the {TWU_SOURCE} (every racket "
              f"but each fifth by code; {len(needs['refused'])} refused by the builder), docs/racket-design.md")
    rules = Rules("twu", float(math.exp(log_c)), float(exponent), float(factor),
                  tuple((n, float(c)) for n, c in zip(HOOP_TERMS, coefficients, strict=True)), source)
    return rules, {"calibration_rackets": n, "used_ra": len(needs["ra"]), "used_hoop": int(keep.sum()),
                   "refused": needs["refused"]}


def _errors(predicted: np.ndarray, measured: np.ndarray) -> dict[str, float]:
    relative = predicted / measured - 1
    size = np.abs(relative) * 100
    return {"mean_percent": float(size.mean()), "p95_percent": float(np.percentile(size, 95)),
            "bias_percent": float(relative.mean() * 100), "max_percent": float(size.max()), "n": int(len(size))}


def _regression(calibration, held_out, target: str) -> np.ndarray:
    """The baseline: target linear in the six input columns, least squares on the calibration part."""
    x = np.column_stack([np.ones(len(calibration)), calibration[list(BASELINE_COLUMNS)].to_numpy()])
    coef, *_ = np.linalg.lstsq(x, calibration[target].to_numpy(), rcond=None)
    return np.column_stack([np.ones(len(held_out)), held_out[list(BASELINE_COLUMNS)].to_numpy()]) @ coef


def held_out_check(rules: Rules | None = None, measured: Measured | None = None) -> dict:
    """Frequency and twistweight of every held-out racket: the model by ``rules`` (the shipped TWU
    rules by default) and the regression baseline, against TWU's measured values."""
    measured = measured or twu_rackets()
    rules = rules or twu_rules()
    held = measured.held_out
    rows, refused = [], []
    for _, row in held.iterrows():
        _, built, why = _built(row, rules)
        if built is None:
            refused.append({"code": row["code"], "error": why})
            continue
        rows.append({"code": row["code"], "frequency_hz": float(row["vibration_hz"]),
                     "model_frequency_hz": built.derived["frequency_hz"], "twistweight": float(row["twistweight"]),
                     "model_twistweight": built.derived["twistweight_kgm2"] * 1e4})
    kept = held[held["code"].isin([r["code"] for r in rows])]
    base_f = _regression(measured.calibration, kept, "vibration_hz")
    base_t = _regression(measured.calibration, kept, "twistweight")
    for row, f, t in zip(rows, base_f, base_t, strict=True):
        row["baseline_frequency_hz"], row["baseline_twistweight"] = float(f), float(t)
    column = {k: np.array([r[k] for r in rows]) for k in rows[0]} if rows else {}
    return {
        "rules": {"ra_constant": rules.ra_constant, "ra_exponent": rules.ra_exponent,
                  "ra_reference": rules.ra_reference, "hoop_factor": rules.hoop_factor,
                  "hoop_coefficients": dict(rules.hoop_coefficients), "name": rules.name},
        "held_out": len(held), "compared": len(rows), "refused": refused,
        "frequency": {"model": _errors(column["model_frequency_hz"], column["frequency_hz"]),
                      "baseline": _errors(column["baseline_frequency_hz"], column["frequency_hz"])},
        "twistweight": {"model": _errors(column["model_twistweight"], column["twistweight"]),
                        "baseline": _errors(column["baseline_twistweight"], column["twistweight"])},
        "rows": rows,
        "data_errors": measured.errors,
        "split": f"rows sorted by TWU code, every {HELD_OUT_EVERY}th held out: "
                 f"{len(measured.calibration)} calibration, {len(held)} held out",
    }


def calibration_text(rules: Rules, facts: dict) -> str:
    """The shipped calibration file: each constant with its source."""
    def line(key: str, value: float) -> str:
        return f"{key} = {{ value = {value!r}, source = \"{rules.source}\" }}"

    return "\n".join([
        # The header's module name is the one of the shipped file, whose bytes are stamped into a design's
        # fingerprint (studies.design.evaluate.rules_stamp): kept as it was written.
        "# The spec-sheet builder's TWU rules (backhand.identification.racket_calibration), written by",
        "# `backhand racket calibrate --out` from the bundled twu-specs.csv; a test refits and compares.",
        f"# Used {facts['used_ra']} rackets for the RA rule and {facts['used_hoop']} for the hoop.",
        "[rules]",
        line("ra_constant_nm_rad_m2", rules.ra_constant),
        line("ra_exponent", rules.ra_exponent),
        f"ra_reference = {{ value = {rules.ra_reference!r}, source = \"the rule's reference RA, the TWU set's middle "
        "(median 66, mean 65.6)\" }",
        line("hoop_factor", rules.hoop_factor),
        *(line(f"hoop_{name}", c) for name, c in rules.hoop_coefficients),
    ]) + "\n"
