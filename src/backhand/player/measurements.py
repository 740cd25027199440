"""The 95 anthropometric measurements of Yeadon's (1990) inertia model, read and checked.

Measurements live in a TOML file in millimetres, as taken with tape and anthropometer (the
bundled ``glynn-2007`` preset is Appendix 5 of the thesis; see that file's header for the
format). Every measurement is addressed by ``part.kind.level``, e.g.
``right_arm.perimeter.elbow``; :data:`LAYOUT` maps each one to Yeadon's name (``Lb2p``) so that
the model can be built with the ``yeadon`` package, which wants metres.

Validation names the offending measurement: missing, unknown, non-positive or non-numeric
values, a file not in millimetres, lengths that do not increase along a body part, and
width/perimeter pairs that no stadium (Yeadon's cross-section) can have.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from backhand.errors import InputError
from backhand.presets import Schema, Spec, in_file, load

STANDARD_GRAVITY = 9.81  # m/s^2, as in the thesis's listing (G = -9.81)
DEFAULT_SUBJECT = "glynn-2007"

_ARM = {"length": ("elbow", "forearm", "wrist"),
        "perimeter": ("shoulder", "midarm", "elbow", "forearm", "wrist"),
        "width": ("wrist",)}
_HAND = {"length": ("thumb", "knuckle", "nails"),
         "perimeter": ("thumb", "knuckle", "nails"),
         "width": ("thumb", "knuckle", "nails")}
_LEG = {"length": ("crotch", "knee", "calf", "ankle"),
        "perimeter": ("crotch", "midthigh", "knee", "calf", "ankle")}
_FOOT = {"length": ("heel", "ball", "nails"),
         "perimeter": ("heel", "arch", "ball", "nails"),
         "width": ("ball", "nails"),
         "depth": ("heel",)}

# Yeadon's level numbers for each landmark, per kind of body part.
_LEVEL_NUMBER = {
    "arm": {"shoulder": 0, "midarm": 1, "elbow": 2, "forearm": 3, "wrist": 4},
    "hand": {"thumb": 5, "knuckle": 6, "nails": 7},
    "leg": {"crotch": 1, "midthigh": 2, "knee": 3, "calf": 4, "ankle": 5},
    "foot": {"heel": 6, "arch": 7, "ball": 8, "nails": 9},
}
_KIND_LETTER = {"length": "L", "perimeter": "p", "width": "w", "depth": "d"}


def _limb_layout(part: str, kind_of_part: str, levels: dict, side_letter: str) -> dict[str, str]:
    numbers = _LEVEL_NUMBER[kind_of_part]
    return {f"{part}.{kind}.{level}": f"L{side_letter}{numbers[level]}{_KIND_LETTER[kind]}"
            for kind, names in levels.items() for level in names}


def _build_layout() -> dict[str, str]:
    layout = {
        **{f"torso.length.{lv}": f"Ls{i}L" for i, lv in
           enumerate(("umbilicus", "ribcage", "nipple", "shoulder", "neck"), start=1)},
        **{f"torso.perimeter.{lv}": code for lv, code in
           zip(("hip", "umbilicus", "ribcage", "nipple", "neck"),
               ("Ls0p", "Ls1p", "Ls2p", "Ls3p", "Ls5p"), strict=True)},
        **{f"torso.width.{lv}": f"Ls{i}w" for i, lv in
           enumerate(("hip", "umbilicus", "ribcage", "nipple", "shoulder"))},
        "torso.depth.shoulder": "Ls4d",
        **{f"head.length.{lv}": f"Ls{i}L" for i, lv in enumerate(("nose", "ear", "top"), start=6)},
        "head.perimeter.nose": "Ls6p",
        "head.perimeter.ear": "Ls7p",
    }
    for side, arm_letter, leg_letter in (("left", "a", "j"), ("right", "b", "k")):
        layout |= _limb_layout(f"{side}_arm", "arm", _ARM, arm_letter)
        layout |= _limb_layout(f"{side}_hand", "hand", _HAND, arm_letter)
        layout |= _limb_layout(f"{side}_leg", "leg", _LEG, leg_letter)
        layout |= _limb_layout(f"{side}_foot", "foot", _FOOT, leg_letter)
    return layout


LAYOUT: dict[str, str] = _build_layout()
"""Measurement path (``right_arm.perimeter.elbow``) to Yeadon's name (``Lb2p``): all 95."""

# Levels whose lengths must increase, in order, along each body part.
_LENGTH_ORDER = {
    "torso": ("umbilicus", "ribcage", "nipple", "shoulder", "neck"),
    "head": ("nose", "ear", "top"),
    **{f"{side}_{part}": levels["length"] for side in ("left", "right")
       for part, levels in (("arm", _ARM), ("hand", _HAND), ("leg", _LEG), ("foot", _FOOT))},
}

# (perimeter path, width-or-depth path) pairs that define one stadium cross-section.
_STADIA = [
    *[(f"torso.perimeter.{lv}", f"torso.width.{lv}") for lv in ("hip", "umbilicus", "ribcage", "nipple")],
    *[(f"{side}_arm.perimeter.wrist", f"{side}_arm.width.wrist") for side in ("left", "right")],
    *[(f"{side}_hand.perimeter.{lv}", f"{side}_hand.width.{lv}")
      for side in ("left", "right") for lv in _HAND["width"]],
    *[(f"{side}_foot.perimeter.{lv}", f"{side}_foot.width.{lv}")
      for side in ("left", "right") for lv in _FOOT["width"]],
    *[(f"{side}_foot.perimeter.heel", f"{side}_foot.depth.heel") for side in ("left", "right")],
]

# Ranges: a living adult or child; 100-5000 N is about 10-510 kg, beyond any recorded body weight
# either way, 1-130 years any age, and 300-3000 mm any height, so only slips of units (or
# exponents) are refused.
WEIGHT_SPEC = Spec("real", "N", description="body weight from the scales", minimum=100.0, maximum=5000.0)
AGE_SPEC = Spec("real", "years", minimum=1.0, maximum=130.0)
SCHEMA = Schema(
    kind="subjects",
    specs={
        **{path: Spec("positive", "mm") for path in LAYOUT},
        "subject.weight_n": WEIGHT_SPEC,
        "subject.age_years": AGE_SPEC,
    },
    optional={"units": None, "subject.height_mm": None},
    optional_specs={"subject.height_mm": Spec("real", "mm", minimum=300.0, maximum=3000.0)},
)

# A measurement under this many millimetres is no human dimension: the file is likely in metres.
_SMALLEST_PLAUSIBLE_MM = 5.0
_LARGEST_PLAUSIBLE_MM = 3000.0


@dataclass(frozen=True)
class Anthropometry:
    """One subject's validated measurements (millimetres) and body weight."""

    name: str
    values_mm: dict[str, float]
    weight_n: float
    age_years: float
    height_mm: float | None = None
    origin: str = ""

    @property
    def body_mass_kg(self) -> float:
        return self.weight_n / STANDARD_GRAVITY

    def mm(self, path: str) -> float:
        return self.values_mm[path]

    def yeadon_metres(self) -> dict[str, float]:
        """The 95 values under Yeadon's names, in metres (what ``yeadon.Human`` accepts)."""
        return {code: self.values_mm[path] / 1000.0 for path, code in LAYOUT.items()}

    def with_weight(self, weight_n: float | None) -> Anthropometry:
        if weight_n is None:
            return self
        weight_n = WEIGHT_SPEC.check("--weight-n", weight_n)
        return Anthropometry(self.name, self.values_mm, weight_n, self.age_years, self.height_mm, self.origin)


def load_measurements(name_or_path: str | Path | None = None) -> Anthropometry:
    """Read and check a measurement file (a bundled name such as ``glynn-2007`` or a path)."""
    preset = load("subjects", name_or_path or DEFAULT_SUBJECT, SCHEMA)
    units = preset["units"]
    if units != "mm":
        raise InputError("units", f"measurements must be in millimetres as measured, got units = {units!r} "
                         f"(in {preset.origin})",
                         'convert every value to mm and set units = "mm" at the top of the file')
    values = {path: preset[path] for path in LAYOUT}
    try:
        check_measurements(values)
    except InputError as exc:
        raise in_file(exc, preset.origin) from None
    height = preset["subject.height_mm"]
    return Anthropometry(preset.name, values, preset["subject.weight_n"], preset["subject.age_years"],
                         None if height is None else float(height), preset.origin)


def check_measurements(values_mm: dict[str, float]) -> None:
    """Plausible magnitudes, increasing lengths, and realisable stadium cross-sections."""
    for path, value in values_mm.items():
        if value < _SMALLEST_PLAUSIBLE_MM:
            raise InputError(path, f"{value:g} mm is too small for a body measurement",
                             "the file must be in millimetres; were these metres or centimetres?")
        if value > _LARGEST_PLAUSIBLE_MM:
            raise InputError(path, f"{value:g} mm is too large for a body measurement", "check the units")
    for part, levels in _LENGTH_ORDER.items():
        for before, after in zip(levels, levels[1:], strict=False):
            near, far = values_mm[f"{part}.length.{before}"], values_mm[f"{part}.length.{after}"]
            if far <= near:
                raise InputError(f"{part}.length.{after}",
                                 f"{far:g} mm is not beyond {part}.length.{before} ({near:g} mm)",
                                 "lengths are distances from the part's origin and must increase "
                                 f"in the order {', '.join(levels)}")
    for perimeter_path, width_path in _STADIA:
        perimeter, width = values_mm[perimeter_path], values_mm[width_path]
        # A stadium of perimeter p has a width between p/pi (a circle) and p/2 (a flat strip).
        if not perimeter / math.pi <= width < perimeter / 2:
            raise InputError(width_path,
                             f"{width:g} mm cannot go with {perimeter_path} = {perimeter:g} mm",
                             f"a cross-section of that perimeter is between {perimeter / math.pi:.0f} "
                             f"and {perimeter / 2:.0f} mm across")
    depth, width = values_mm["torso.depth.shoulder"], values_mm["torso.width.shoulder"]
    if depth > width:
        raise InputError("torso.depth.shoulder", f"{depth:g} mm exceeds the shoulder width ({width:g} mm)",
                         "depth is front-to-back, width side-to-side; are they swapped?")
