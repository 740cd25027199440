"""The spec-sheet builder's free constants (:class:`Rules`): the ones no spec value fixes, the RA
rule and the hoop's width without a twistweight; the thesis's (issue 17) and the TWU calibration's,
shipped as presets/measured_rackets/twu-calibration.toml (fitted by
:mod:`backhand.rackets.calibration`)."""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from backhand.errors import InputError
from backhand.presets import PRESET_ROOT
from backhand.rackets.specs import FRAME_WALL_M, INCH_M, SpecSheet

CALIBRATION_TOML = PRESET_ROOT / "measured_rackets" / "twu-calibration.toml"
# The thesis's rule: Table 5.1 RA against Tables 5.7 (k) and 5.3 (pin): LM Prestige, LM 8.
_THESIS_RA = ((57.0, 910.0, 0.686 - 0.349), (61.0, 1075.0, 0.695 - 0.350))
_RA_CONSTANTS = [k / (ra * d**2) for ra, k, d in _THESIS_RA]
C_RA = float(np.mean(_RA_CONSTANTS))  # N m/rad per RA per m^2
C_RA_SCATTER = float(np.ptp(_RA_CONSTANTS) / 2 / C_RA)

# The sheet values a hoop rule may use, and the reference each is taken relative to (the TWU
# set's typical racket: 100 in2, 310 g, 33.4 cm, 317 kg cm2; twu-specs.csv's means, rounded).
HOOP_TERMS = {"head_in2": 100.0, "mass_g": 310.0, "balance_cm": 33.4, "swingweight": 317.0}


def sheet_value(sheet: SpecSheet, name: str) -> float:
    return {"head_in2": sheet.head_m2 / INCH_M**2, "mass_g": sheet.mass_kg * 1e3, "balance_cm": sheet.balance_m * 100,
            "swingweight": sheet.swingweight_kgm2 * 1e4}[name]


@dataclass(frozen=True)
class Rules:
    """The builder's free constants, the ones no spec value fixes: the RA rule, k = constant x
    (RA / reference)^exponent x (pin to tip)^2, and the hoop's half width when no twistweight is
    given: the head's own (surface half width plus half the wall) times factor + sum of
    coefficient x (value / reference - 1) over :data:`HOOP_TERMS`. ``thesis``: issue 17's rule
    from the thesis's two frames, the hoop as wide as the head; ``twu``: calibrated on the Tennis
    Warehouse University set (:mod:`backhand.rackets.calibration`)."""

    name: str
    ra_constant: float  # N m/rad per m^2 at the reference RA
    ra_exponent: float
    hoop_factor: float
    hoop_coefficients: tuple[tuple[str, float], ...]
    source: str
    ra_reference: float = 65.0

    def stiffness(self, ra: float, lever: float) -> float:
        return self.ra_constant * (ra / self.ra_reference) ** self.ra_exponent * lever**2

    def ra_of(self, stiffness: float, lever: float) -> float:
        return self.ra_reference * (stiffness / (self.ra_constant * lever**2)) ** (1 / self.ra_exponent)

    def hoop_ratio(self, sheet: SpecSheet) -> float:
        terms = self.hoop_coefficients
        return self.hoop_factor + sum(c * (sheet_value(sheet, n) / HOOP_TERMS[n] - 1) for n, c in terms)

    def hoop_half_width(self, sheet: SpecSheet) -> float:
        return self.hoop_ratio(sheet) * (sheet.surface_width_m / 2 + FRAME_WALL_M / 2)


THESIS_RULES = Rules("thesis", C_RA * 65.0, 1.0, 1.0, (), f"Table 5.1 RA against Table 5.7 "
                     f"(+-{C_RA_SCATTER * 100:.1f} %); the hoop as wide as the head (+-15 %)")


def named_rules(name: str | Rules | None = None) -> Rules:
    """The named rules (``twu``, the default, or ``thesis``)."""
    if isinstance(name, Rules):
        return name
    if name in (None, "twu"):
        return twu_rules()
    if name == "thesis":
        return THESIS_RULES
    raise InputError("--rules", f"unknown rules {name!r}", "choose twu (calibrated on measured rackets) or thesis")


@lru_cache(maxsize=1)
def twu_rules() -> Rules:
    """The shipped TWU rules (presets/measured_rackets/twu-calibration.toml)."""
    table = tomllib.loads(CALIBRATION_TOML.read_text())["rules"]
    value = {k: v["value"] for k, v in table.items()}
    return Rules("twu", value["ra_constant_nm_rad_m2"], value["ra_exponent"], value["hoop_factor"],
                 tuple((n, value[f"hoop_{n}"]) for n in HOOP_TERMS), table["ra_exponent"]["source"],
                 value["ra_reference"])
