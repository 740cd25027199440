"""A racket's spec sheet: the fields retailers and the RDC publish, read, checked and completed.

Fields come in the units people print (grams, centimetres, kg cm^2, inches, lbs) from the command
line, a TOML file or one row of a CSV table, under the same names everywhere (``mass_g``,
``balance_cm`` ...; a dash may stand for the underscore). :func:`read_specs` turns them into a
:class:`SpecSheet` in SI units, refusing what no racket can be (a swingweight below what the mass
and balance allow for any mass distribution, a balance beyond the length, an RA outside what
rackets have) and, unless ``allow_non_itf``, what the ITF Rules of Tennis, Appendix II, do not
allow. A field left out is filled by the rule in :data:`ESTIMATES`, and remembered as estimated.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from backhand.errors import InputError
from backhand.rackets.modes import SWINGWEIGHT_AXIS_M

INCH_M = 0.0254
LBF_N = 4.4482216152605
POINT_M = INCH_M / 8  # a balance "point" is 1/8 inch

# ITF Rules of Tennis, Appendix II (b): the frame at most 73.7 cm long and 31.7 cm wide overall,
# the hitting surface at most 39.4 cm long and 29.2 cm wide.
ITF_LENGTH_M = 0.737
ITF_WIDTH_M = 0.317
ITF_SURFACE_LENGTH_M = 0.394
ITF_SURFACE_WIDTH_M = 0.292

# The hitting surface is taken as an ellipse of the listing's layout proportions: its string
# anchors span 0.355 m along the racket and 0.275 m across (Appendix 1, L19-L29).
SURFACE_ASPECT = 0.355 / 0.275
FRAME_WALL_M = 0.012  # in-plane width of the head's tube on each side (estimate, +-4 mm)

# RA (Babolat RDC flex) of real rackets: about 60 to the low 70s (tennis.com gear Q&A); the
# thesis's frames 57 and 61 (Table 5.1); the TWU set's softest 43 (Wilson KThree, twu-specs.csv).
# Accepted with a margin; beyond it is not a racket's flex.
RA_RANGE = (40.0, 85.0)
FREQUENCY_RANGE_HZ = (80.0, 250.0)  # free-free first bending of strung rackets: 120-180 Hz typically

FIELDS = ("name", "mass_g", "strung", "unstrung", "balance_cm", "balance_points_hl", "swingweight",
          "twistweight", "ra", "frequency_hz", "head_in2", "head_cm2", "length_in", "beam_mm", "pattern",
          "tension_lbs", "tension_n", "string_gauge_mm")

# Rules for a field that is not given: (value, uncertainty, why). Retailers' common values.
ESTIMATES = {
    "strung": (True, "", "spec sheets mostly print strung values"),
    "length_in": (27.0, "+-0.5 in", "the standard adult length"),
    "head_in2": (100.0, "+-10 in2", "a midplus head, the commonest size"),
    "pattern": ("16x19", "", "the commonest pattern"),
    "beam_mm": (23.0, "+-3 mm", "a typical modern beam"),
    "tension_lbs": (55.0, "+-5 lbs", "the middle of the usual 50-60 lbs"),
    "string_gauge_mm": (1.30, "+-0.05 mm", "16 gauge"),
    "ra": (65.0, "+-5", "the middle of 60 to the low 70s"),
    "balance_cm": (None, "+-1.5 cm", "3 points head light: half the length less 0.95 cm"),
    "swingweight": (None, "+-6 %", "radius of gyration about the centre of mass 0.2247 m x length / 0.69 m "
                                   "(Tables 5.4, 5.5: 0.052 and 0.049 m^2 for I/m)"),
}


@dataclass(frozen=True)
class SpecSheet:
    """One racket's specs in SI units, with which fields were given and which estimated."""

    name: str
    mass_kg: float
    strung: bool
    balance_m: float
    swingweight_kgm2: float
    twistweight_kgm2: float | None
    ra: float | None
    frequency_hz: float | None
    head_m2: float
    length_m: float
    beam_m: float
    mains: int
    crosses: int
    tension_n: float
    gauge_m: float
    given: frozenset = field(default_factory=frozenset)  # field names as the user wrote them (normalised)
    estimated: dict = field(default_factory=dict)  # field -> "value (uncertainty): why"

    @property
    def surface_width_m(self) -> float:
        """Width of the hitting surface, the ellipse of the head's area in the layout's proportions."""
        return math.sqrt(4 * self.head_m2 / (math.pi * SURFACE_ASPECT))

    @property
    def surface_length_m(self) -> float:
        return SURFACE_ASPECT * self.surface_width_m


def _number(name: str, value: Any) -> float:
    if isinstance(value, bool):
        raise InputError(name, f"expected a number, got {value!r}")
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise InputError(name, f"expected a number, got {value!r}") from None
    if not math.isfinite(number):
        raise InputError(name, f"{value!r} is not a finite number")
    return number


def _within(name: str, value: float, low: float, high: float, unit: str, why: str) -> float:
    if not low <= value <= high:
        raise InputError(name, f"{value:g} {unit} is not {why}", f"give {low:g} to {high:g} {unit}")
    return value


def _truth(name: str, value: Any) -> bool:
    if isinstance(value, bool):
        return value
    text = str(value).strip().lower()
    if text in ("true", "yes", "1", "strung"):
        return True
    if text in ("false", "no", "0", "unstrung"):
        return False
    raise InputError(name, f"expected true or false, got {value!r}")


def parse_pattern(text: Any) -> tuple[int, int]:
    """``16x19`` to (mains, crosses)."""
    try:
        mains, crosses = (int(part) for part in str(text).lower().replace(" ", "").split("x"))
    except ValueError:
        raise InputError("pattern", f"cannot read {text!r}", "write mains x crosses, e.g. 16x19") from None
    if not (10 <= mains <= 24 and 10 <= crosses <= 26):
        raise InputError("pattern", f"{text!r} is not a tennis string pattern",
                         "mains 10-24 and crosses 10-26, e.g. 16x19 or 18x20")
    return mains, crosses


def normalise(fields: Mapping[str, Any]) -> dict[str, Any]:
    """Field names with dashes as underscores; blank values (an empty CSV cell) dropped; unknown
    names refused with the closest known one."""
    import difflib

    out = {}
    for key, value in fields.items():
        name = str(key).strip().replace("-", "_").lower()
        if value is None or (isinstance(value, str) and not value.strip()):
            continue
        if name not in FIELDS:
            close = difflib.get_close_matches(name, FIELDS, n=1)
            raise InputError(name, "not a spec-sheet field", f"did you mean {close[0]}?" if close
                             else f"the fields are {', '.join(FIELDS)}")
        out[name] = value
    return out


def _one_of(fields: dict, names: tuple[str, str]) -> str | None:
    present = [n for n in names if n in fields]
    if len(present) > 1:
        raise InputError(present[1], f"give either {names[0]} or {names[1]}, not both")
    return present[0] if present else None


def read_specs(raw: Mapping[str, Any], *, allow_non_itf: bool = False, default_name: str = "racket") -> SpecSheet:
    """Check and complete a spec sheet (see the module's notes)."""
    fields = normalise(raw)
    estimated: dict[str, str] = {}

    def estimate(name: str, value: Any) -> Any:
        _, uncertainty, why = ESTIMATES[name]
        estimated[name] = f"{value:g} ({uncertainty}): {why}" if isinstance(value, float) else f"{value}: {why}"
        return value

    name = str(fields.get("name", default_name)).strip() or default_name
    if "mass_g" not in fields:
        raise InputError("mass_g", "the racket's mass is required", "give --mass-g (grams)")
    mass = _within("mass_g", _number("mass_g", fields["mass_g"]), 150.0, 500.0, "g", "a tennis racket's mass") / 1e3

    state = _one_of(fields, ("strung", "unstrung"))
    if state is None:
        strung = estimate("strung", True)
    else:
        strung = _truth(state, fields[state]) == (state == "strung")

    length_in = (_number("length_in", fields["length_in"]) if "length_in" in fields
                 else estimate("length_in", ESTIMATES["length_in"][0]))
    length = _within("length_in", length_in, 20.0, 35.0, "in", "a racket's length") * INCH_M

    head = _one_of(fields, ("head_in2", "head_cm2"))
    if head == "head_cm2":
        head_m2 = _within("head_cm2", _number("head_cm2", fields["head_cm2"]), 380.0, 1000.0, "cm2",
                          "a racket's head size") * 1e-4
    else:
        head_in2 = (_number("head_in2", fields["head_in2"]) if head else estimate("head_in2", ESTIMATES["head_in2"][0]))
        head_m2 = _within("head_in2", head_in2, 60.0, 155.0, "in2", "a racket's head size") * INCH_M**2

    balance_field = _one_of(fields, ("balance_cm", "balance_points_hl"))
    if balance_field == "balance_cm":
        balance = _number("balance_cm", fields["balance_cm"]) / 100
    elif balance_field == "balance_points_hl":
        balance = length / 2 - _number("balance_points_hl", fields["balance_points_hl"]) * POINT_M
    else:
        balance = estimate("balance_cm", round((length / 2 - 3 * POINT_M) * 100, 2)) / 100
    if not 0 < balance < length:
        raise InputError(balance_field or "balance_cm", f"a balance {balance * 100:.1f} cm from the butt lies beyond "
                         f"the racket's {length * 100:.1f} cm length",
                         "the balance is measured from the butt and must lie inside the racket")

    if "swingweight" in fields:
        swing = _number("swingweight", fields["swingweight"]) * 1e-4
    else:
        gyration2 = 0.0505 * (length / 0.69) ** 2
        swing = estimate("swingweight", round((mass * gyration2 + mass * (balance - SWINGWEIGHT_AXIS_M) ** 2) * 1e4,
                                              1)) * 1e-4
    axis = SWINGWEIGHT_AXIS_M
    lowest = mass * (balance - axis) ** 2  # all the mass at the balance point
    end_mass = mass * balance / length  # all the mass at the two ends, the most the length allows
    highest = (mass - end_mass) * axis**2 + end_mass * (length - axis) ** 2
    if swing <= lowest:
        raise InputError("swingweight", f"{swing * 1e4:.1f} kg cm2 is below {lowest * 1e4:.1f} kg cm2, what "
                         f"{mass * 1e3:g} g balanced {balance * 100:.1f} cm from the butt has even with all its mass "
                         "at the balance point", "check the swingweight (kg cm2 about the axis 10 cm from the butt), "
                         "mass and balance")
    if swing >= highest:
        raise InputError("swingweight", f"{swing * 1e4:.1f} kg cm2 is above {highest * 1e4:.1f} kg cm2, the most "
                         f"{mass * 1e3:g} g balanced at {balance * 100:.1f} cm can have within the length",
                         "check the swingweight, mass, balance and length")

    twist = None
    if "twistweight" in fields:
        twist = _within("twistweight", _number("twistweight", fields["twistweight"]), 5.0, 40.0, "kg cm2",
                        "a racket's twistweight") * 1e-4

    ra = frequency = None  # both may be given: the frequency then sets the stiffness, the RA is checked
    if "ra" in fields:
        ra = _within("ra", _number("ra", fields["ra"]), *RA_RANGE, "RA", "a racket's flex (RA, Babolat RDC)")
    if "frequency_hz" in fields:
        frequency = _within("frequency_hz", _number("frequency_hz", fields["frequency_hz"]), *FREQUENCY_RANGE_HZ,
                            "Hz", "a racket's first free-free bending frequency")
    if "ra" not in fields and "frequency_hz" not in fields:
        ra = estimate("ra", ESTIMATES["ra"][0])

    beam = (_number("beam_mm", fields["beam_mm"]) if "beam_mm" in fields
            else estimate("beam_mm", ESTIMATES["beam_mm"][0]))
    beam = _within("beam_mm", beam, 15.0, 40.0, "mm", "a racket's beam (frame depth)") / 1e3
    mains, crosses = parse_pattern(fields["pattern"] if "pattern" in fields
                                   else estimate("pattern", ESTIMATES["pattern"][0]))
    tension_field = _one_of(fields, ("tension_lbs", "tension_n"))
    if tension_field == "tension_n":
        tension = _within("tension_n", _number("tension_n", fields["tension_n"]), 90.0, 400.0, "N",
                          "a stringing tension")
    else:
        lbs = (_number("tension_lbs", fields["tension_lbs"]) if tension_field
               else estimate("tension_lbs", ESTIMATES["tension_lbs"][0]))
        tension = _within("tension_lbs", lbs, 20.0, 90.0, "lbs", "a stringing tension") * LBF_N
    gauge = (_number("string_gauge_mm", fields["string_gauge_mm"]) if "string_gauge_mm" in fields
             else estimate("string_gauge_mm", ESTIMATES["string_gauge_mm"][0]))
    gauge = _within("string_gauge_mm", gauge, 1.0, 1.5, "mm", "a tennis string's gauge") / 1e3

    sheet = SpecSheet(name, mass, strung, balance, swing, twist, ra, frequency, head_m2, length, beam, mains,
                      crosses, tension, gauge, frozenset(set(fields) - set(estimated)), estimated)
    if not allow_non_itf:
        check_itf(sheet)
    return sheet


# The rules a design is held to, by name: the ITF Rules of Tennis, Rule 4 and Appendix II.
ITF_RULES = {
    "itf-length": "Appendix II (b): the frame at most 73.7 cm (29 in) long overall",
    "itf-width": "Appendix II (b): the frame at most 31.7 cm wide overall",
    "itf-surface": "Appendix II (b): the hitting surface at most 39.4 cm long and 29.2 cm wide",
    "itf-uniform-pattern": "Appendix II (a): the stringing pattern generally uniform",
}
# Appendix II (a) asks a "generally uniform" pattern; the model's strings are evenly spaced by
# construction, so what a spec can break is the balance between the two: read here as the mains'
# and the crosses' spacing within a factor 1.5 of each other (16x15 on 100 in2: 1.36).
UNIFORM_SPACING_RATIO = 1.5


def uniform_pattern_problem(mains: int, crosses: int, head_in2: float) -> str | None:
    """Why a pattern on a head of this size is not generally uniform (None when it is)."""
    width = math.sqrt(4 * head_in2 * INCH_M**2 / (math.pi * SURFACE_ASPECT))
    across, along = width / mains, SURFACE_ASPECT * width / crosses
    ratio = max(across, along) / min(across, along)
    if ratio > UNIFORM_SPACING_RATIO:
        return (f"breaks itf-uniform-pattern: mains {across * 1e3:.1f} mm and crosses {along * 1e3:.1f} mm apart "
                f"({ratio:.2f} x; read as at most {UNIFORM_SPACING_RATIO:g} x), against the ITF Rules of Tennis, "
                f"{ITF_RULES['itf-uniform-pattern']}")
    return None


def check_itf(sheet: SpecSheet) -> None:
    """Refuse a racket the ITF Rules of Tennis, Appendix II, do not allow, naming the rule."""
    fix = "give a racket within the rules, or --allow-non-itf to build it anyway"
    if sheet.length_m > ITF_LENGTH_M + 1e-9:
        raise InputError("length_in", f"breaks itf-length: {sheet.length_m / INCH_M:g} in is longer than the 73.7 cm "
                         "(29 in) overall length the ITF Rules of Tennis, Appendix II (b), allow", fix)
    width, surface = sheet.surface_width_m, sheet.surface_length_m
    if width > ITF_SURFACE_WIDTH_M or surface > ITF_SURFACE_LENGTH_M:
        raise InputError("head_in2", f"breaks itf-surface: a {sheet.head_m2 / INCH_M**2:.0f} in2 head has a hitting "
                         f"surface about {surface * 100:.1f} x {width * 100:.1f} cm (the layout's proportions), beyond "
                         "the 39.4 x 29.2 cm of the ITF Rules of Tennis, Appendix II (b)", fix)
    if width + 2 * FRAME_WALL_M > ITF_WIDTH_M:
        raise InputError("head_in2", f"breaks itf-width: a {sheet.head_m2 / INCH_M**2:.0f} in2 head makes the frame "
                         f"about {(width + 2 * FRAME_WALL_M) * 100:.1f} cm wide, beyond the 31.7 cm of the ITF Rules "
                         "of Tennis, Appendix II (b)", fix)
    problem = uniform_pattern_problem(sheet.mains, sheet.crosses, sheet.head_m2 / INCH_M**2)
    if problem:
        raise InputError("pattern", problem, fix)
