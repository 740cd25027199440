"""Body composition and the fixed (bone) and wobbling (soft tissue) masses (thesis 4.4.3, 4.4.4).

1. Seven skinfolds give body density by two regression equations, for men (Balady et al.
   2000, i.e. Jackson and Pollock) and for male athletes (Withers et al. 1987); their mean
   gives per cent fat by Siri's equation.
2. The cadaver fat and bone of Clarys & Marfell-Jones (1986) are scaled to this subject: the
   segment's fat fraction relative to the cadavers' whole-body fat (34.6 %, Clarys et al.
   1984) is kept, applied to the subject's body fat, and the bone's share of the resulting
   segment mass is the fixed-mass fraction. This is 4.4.3's procedure, step for step.
3. Each Yeadon segment is split by that fraction (Table 4.5). The fixed part is a uniform
   cylinder of bone density over the segment's length (Eqs. 4.2-4.4); the wobbling part's
   centre of mass and moments follow from the segment's by the parallel-axis theorem
   (Eqs. 4.5, 4.1). The longitudinal moment is shared in the ratio of the transverse ones.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import asdict, dataclass
from pathlib import Path

from backhand.errors import InputError
from backhand.player.inertia import SegmentInertia, segment_inertia
from backhand.player.measurements import AGE_SPEC
from backhand.presets import Schema, Spec, load

SKINFOLD_SITES = ("chest", "midaxillary", "triceps", "subscapular", "abdomen", "suprailiac", "thigh")
DEFAULT_SKINFOLDS = "glynn-2007-skinfolds"
# Balady et al. (2000): duplicate readings more than 2 mm apart call for a retest.
RETEST_SPREAD_MM = 2.0

SKINFOLD_SCHEMA = Schema(
    kind="subjects",
    specs={**{f"skinfolds.{site}": Spec("vector", "mm", maximum=100.0) for site in SKINFOLD_SITES},
           "subject.age_years": AGE_SPEC},
    optional={"units": None},
)


@dataclass(frozen=True)
class CadaverSegment:
    """Mean segment data of the cadavers of Clarys & Marfell-Jones (1986), as 4.4.3 quotes them."""

    mass_kg: float
    fat_kg: float
    bone_kg: float
    bone_density_kg_m3: float  # 4.4.4 (printed as "mg/m^3"; kg/m^3 is meant)


CADAVER_SEGMENTS = {
    "upper_arm": CadaverSegment(mass_kg=1.560, fat_kg=0.587, bone_kg=0.218, bone_density_kg_m3=1224.0),
    "forearm": CadaverSegment(mass_kg=0.764, fat_kg=0.181, bone_kg=0.122, bone_density_kg_m3=1308.0),
}
CADAVER_BODY_FAT_PERCENT = 34.6  # Clarys et al. (1984), 4.4.3


@dataclass(frozen=True)
class Skinfolds:
    """Site means of the seven skinfolds (mm) and the subject's age."""

    name: str
    sites_mm: dict[str, float]
    age_years: float

    @property
    def sum_mm(self) -> float:
        return sum(self.sites_mm.values())


def load_skinfolds(name_or_path: str | Path | None = None) -> Skinfolds:
    """Read a skinfold file (bundled name or path); each site's repeats are averaged."""
    preset = load("subjects", name_or_path or DEFAULT_SKINFOLDS, SKINFOLD_SCHEMA)
    if preset["units"] != "mm":
        raise InputError("units", f"skinfolds must be in millimetres, got units = {preset['units']!r} "
                         f"(in {preset.origin})",
                         'set units = "mm" at the top of the file')
    sites = {}
    for site in SKINFOLD_SITES:
        path = f"skinfolds.{site}"
        readings = preset[path]
        if not readings:
            raise InputError(path, f"no readings given (in {preset.origin})",
                             "list the repeated measurements, e.g. [8.5, 8.5]")
        for reading in readings:
            if reading <= 0:
                raise InputError(path, f"a skinfold must be positive, got {reading:g} mm (in {preset.origin})")
            if reading > 100:
                raise InputError(path, f"{reading:g} mm is not a plausible skinfold (in {preset.origin})",
                                 "the file must be in mm")
        if max(readings) - min(readings) > RETEST_SPREAD_MM:
            warnings.warn(f"{path}: repeats differ by more than {RETEST_SPREAD_MM:g} mm; the protocol "
                          "calls for a retest", stacklevel=2)
        sites[site] = sum(readings) / len(readings)
    return Skinfolds(preset.name, sites, preset["subject.age_years"])


def body_density_balady(sum_of_seven_mm: float, age_years: float) -> float:
    """Body density (g/cm^3) of men from seven skinfolds (Balady et al. 2000)."""
    s = sum_of_seven_mm
    return 1.112 - 0.00043499 * s + 0.00000055 * s**2 - 0.00028826 * age_years


def body_density_withers(sum_of_seven_mm: float) -> float:
    """Body density (g/cm^3) of male athletes from seven skinfolds (Withers et al. 1987)."""
    return 1.0988 - 0.0004 * sum_of_seven_mm


def siri_body_fat_percent(body_density_g_cm3: float) -> float:
    """Per cent body fat from body density (Siri's equation)."""
    return (4.95 / body_density_g_cm3 - 4.5) * 100


def body_fat(skinfolds: Skinfolds) -> dict:
    """Both density equations, their mean, and per cent fat (4.4.3)."""
    balady = body_density_balady(skinfolds.sum_mm, skinfolds.age_years)
    withers = body_density_withers(skinfolds.sum_mm)
    density = (balady + withers) / 2
    return {"sum_of_skinfolds_mm": skinfolds.sum_mm, "body_density_balady_g_cm3": balady,
            "body_density_withers_g_cm3": withers, "body_density_g_cm3": density,
            "body_fat_percent": siri_body_fat_percent(density)}


def fixed_mass_fraction(cadaver: CadaverSegment, body_fat_percent: float) -> dict:
    """4.4.3's scaling of a cadaver segment to the subject; returns the steps and the fraction."""
    fat_free = cadaver.mass_kg - cadaver.fat_kg
    fat_ratio = (cadaver.fat_kg / cadaver.mass_kg) / (CADAVER_BODY_FAT_PERCENT / 100)
    new_fat_fraction = fat_ratio * body_fat_percent / 100
    # As in the thesis, the new fat fraction is taken of the cadaver segment's mass.
    new_fat = cadaver.mass_kg * new_fat_fraction
    new_mass = fat_free + new_fat
    fixed = cadaver.bone_kg / new_mass
    return {"fat_free_mass_kg": fat_free, "fat_ratio": fat_ratio, "new_fat_percent": 100 * new_fat_fraction,
            "new_fat_mass_kg": new_fat, "new_segment_mass_kg": new_mass, "fixed_fraction": fixed}


@dataclass(frozen=True)
class WobblingSplit:
    """A segment divided into a fixed (bone) cylinder and a wobbling mass (Table 4.6).

    Centres of mass are distances from the proximal joint along the segment; moments are about
    each component's own centre of mass, (lateral, frontal, longitudinal)."""

    length_m: float
    fixed_mass_kg: float
    wobbling_mass_kg: float
    fixed_com_m: float
    wobbling_com_m: float
    fixed_inertia_kgm2: tuple[float, float, float]
    wobbling_inertia_kgm2: tuple[float, float, float]
    fixed_radius_m: float

    def as_dict(self) -> dict:
        out = asdict(self)
        for key in ("fixed_inertia_kgm2", "wobbling_inertia_kgm2"):
            out[key] = list(out[key])
        return out


def split_segment(segment: SegmentInertia, fixed_fraction: float, bone_density_kg_m3: float,
                  name: str = "segment") -> WobblingSplit:
    """Eqs. 4.1-4.5: fixed bone cylinder and wobbling remainder of one segment."""
    if not 0 < fixed_fraction < 1:
        raise InputError(f"{name}.fixed_fraction",
                         f"must lie strictly between 0 and 1, got {fixed_fraction:g}")
    m, length, x = segment.mass_kg, segment.length_m, segment.com_from_proximal_m
    m_f = fixed_fraction * m
    m_w = m - m_f
    radius = math.sqrt(m_f / bone_density_kg_m3 / (math.pi * length))  # Eq. 4.2
    i_f = m_f * length**2 / 12 + m_f * radius**2 / 4  # Eq. 4.3, about a diameter
    x_f = length / 2  # Eq. 4.4
    x_w = (m * x - m_f * x_f) / m_w  # Eq. 4.5
    transfer = m_f * (x_f - x) ** 2 + m_w * (x_w - x) ** 2
    i_wx, i_wy = (i_g - i_f - transfer for i_g in segment.inertia_kgm2[:2])  # Eq. 4.1
    if min(i_wx, i_wy) <= 0:
        raise InputError(name, "the bone cylinder leaves no inertia for the wobbling mass",
                         "check the segment's inertia and the bone fraction")
    # Both centres lie on the long axis, so the longitudinal moments simply add.
    share = i_f / (i_f + i_wx)
    i_z = segment.inertia_kgm2[2]
    return WobblingSplit(length, m_f, m_w, x_f, x_w, (i_f, i_f, share * i_z), (i_wx, i_wy, (1 - share) * i_z),
                         radius)


def body_composition(skinfolds: Skinfolds | None = None, segments: dict | None = None) -> dict:
    """Body fat and Tables 4.5-4.6 for the upper arm and forearm.

    ``segments`` is the result of :func:`backhand.player.inertia.segment_inertia`; the upper arm
    is split as the geometric model gives it (length from the model, not lengthened by the
    motion-capture offset), as Table 4.6 does. Returns ``body_density_g_cm3``,
    ``body_fat_percent`` (and the two equations' densities), and ``upper_arm`` and ``forearm``
    each with :class:`WobblingSplit`'s fields plus the scaling steps of 4.4.3.
    """
    skinfolds = skinfolds or load_skinfolds()
    segments = segments or segment_inertia()
    fat = body_fat(skinfolds)
    out = dict(fat)
    for name, segment in (("upper_arm", segments["yeadon_upper_arm"]), ("forearm", segments["forearm"])):
        cadaver = CADAVER_SEGMENTS[name]
        steps = fixed_mass_fraction(cadaver, fat["body_fat_percent"])
        split = split_segment(segment, steps["fixed_fraction"], cadaver.bone_density_kg_m3, name)
        out[name] = {**split.as_dict(), "segment_mass_kg": segment.mass_kg,
                     "segment_com_m": segment.com_from_proximal_m, "scaling": steps}
    return out
