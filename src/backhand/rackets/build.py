"""A racket preset from a spec sheet: the two-part frame, the nine-mass stringbed, their sources.

The steps (docs/rackets.md gives the reasoning and the sources of every constant):

1. the strings' mass from the pattern, gauge and head size; for a strung sheet it is taken off
   the given mass, balance, swingweight and twistweight to leave the frame's;
2. the frame's mass along its length as four shapes that cannot be negative: the handle
   (uniform over the grip), the shaft (uniform from the grip to the head), the head's hoop (an
   elliptical ring) and the tip (the hoop's top with the bumper). Their masses meet the frame's
   mass, balance and swingweight exactly (three linear equations); of the line of solutions the one
   nearest typical proportions is taken. The hoop's width is set by the twistweight when given;
3. the pin at the fundamental mode's antinode (Table 5.3: 0.509 and 0.504 of the length), and the
   shapes cut there into handle part E and head part F: masses, centres and moments follow in
   closed form;
4. the pin's torsional stiffness from the RA by the rules (rules.py: k = C (RA / 65)^p d^2, d
   the pin to tip) or, when the frequency is given, so that the model's linearised free-free mode has it;
   the in-plane stiffness and both dampings by the thesis's ratios;
5. the stringbed: the listing's layout scaled with the head size, ST0 from the tension after the
   post-stringing loss, spring stiffnesses scaled from the LM 8's identified stringbed by string
   count, gauge and length.

:func:`build` returns the preset values by path, each path's source (with "estimated" and the
uncertainty where a rule stands in for a spec value), the estimated paths and the checks: each
given spec value computed back from the assembled model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from backhand.components.face import GEOMETRY
from backhand.components.stringbed import BASE_STIFFNESS, FRAME_FACTOR
from backhand.errors import InputError
from backhand.rackets import modes
from backhand.rackets.rules import Rules, named_rules
from backhand.rackets.specs import FRAME_WALL_M, INCH_M, LBF_N, SpecSheet

# Step 1: strings.
STRING_DENSITY_KG_M3 = 1150.0  # nylon / synthetic gut; polyester about 1400 (+-15 %)
STRING_END_LOOP_M = 0.025  # string outside the bed per string end: grommet, loop to the next hole
# Step 2: shapes (m from the butt).
GRIP_LENGTH_M = 0.18
TIP_LENGTH_M = 0.04
THROAT_LENGTH_M = 0.04  # the throat bridge and the arms' joints, just above the pin
THROAT_SPAN = 0.6  # the bridge spans +-0.6 of the hoop's half width
TYPICAL_SHARES = np.array([0.33, 0.07, 0.10, 0.45, 0.05])  # handle, shaft, throat, hoop, tip: a typical frame
HANDLE_HALF_WIDTH_M = 0.015  # the octagonal grip, +-15 mm across
SHAFT_HALF_WIDTH_M = 0.012
# Step 3: Table 5.3 out-of-plane antinodes over the lengths of 5.2.3.
PIN_FRACTION = (0.349 / 0.686 + 0.350 / 0.695) / 2
HANDLE_POINT_M = 0.05  # Appendix 1 listing, L13
# Step 4: the RA rule (rules.py: the thesis's C_RA, or the TWU calibration).
IN_PLANE_RATIO = (1650 / 910 + 1800 / 1075) / 2  # Tables 5.8 / 5.7
OUT_DAMPING_S = (0.03 / 910 + 0.04 / 1075) / 2  # damping / stiffness, Table 5.7
IN_DAMPING_S = (0.09 / 1650 + 0.10 / 1800) / 2  # Table 5.8
# Step 5: the listing's layout is the LM 8's, a 112 in2 head (rec-tennis.com); pattern assumed.
REFERENCE_HEAD_IN2 = 112.0
REFERENCE_PATTERN = (16, 19)
REFERENCE_GAUGE_M = 1.30e-3
TENSION_LOSS = 0.10  # post-stringing loss, the commonly quoted first-day relaxation (assumption)
# Table 5.20's ST0 over the nominal tension after that loss (LM 8 57, 75; LM Prestige 57, 70 lbs).
_ST0_RATIOS = [st0 / (lbs * LBF_N * (1 - TENSION_LOSS)) for st0, lbs in
               ((735.8, 57), (967.7, 75), (648.2, 57), (772.9, 70))]
ST0_PER_TENSION = float(np.mean(_ST0_RATIOS))
ST0_SCATTER = float(np.std(_ST0_RATIOS) / ST0_PER_TENSION)
FRICTION = {"mu_centre": (0.35 + 0.26) / 2, "mu_edge": (0.36 + 0.29) / 2, "mu_corner": (0.37 + 0.32) / 2}

_MAINS = ("centre_main_stiffness_n_m", "side_main_stiffness_n_m")


@dataclass(frozen=True)
class Built:
    values: dict
    sources: dict
    estimated: list
    checks: dict
    derived: dict


# -- the shapes ------------------------------------------------------------------------------------

@dataclass(frozen=True)
class _Share:
    """One shape's part inside an interval: fraction of its mass, mean x, variance of x, mean y^2
    per unit b^2 (for the ring, whose width is set later) and absolute mean y^2 (for the rest)."""

    fraction: float
    mean: float
    variance: float
    y2_per_b2: float
    y2: float


def _uniform(a: float, b: float, lo: float, hi: float, half_width: float = 0.0, per_b2: float = 0.0) -> _Share:
    """A uniform rod from a to b, spread across +-half_width (or y^2 = per_b2 b^2 on average)."""
    left, right = max(a, lo), min(b, hi)
    if right <= left:
        return _Share(0.0, 0.0, 0.0, 0.0, 0.0)
    return _Share((right - left) / (b - a), (left + right) / 2, (right - left) ** 2 / 12, per_b2, half_width**2 / 3)


def _ring(centre: float, a: float, lo: float, hi: float, t_limit: float = math.pi) -> _Share:
    """The part of an elliptical ring x = centre + a cos t, y = b sin t (|t| <= t_limit, equal mass
    per step of t) lying in lo <= x <= hi."""
    t1 = math.acos(max(-1.0, min(1.0, (hi - centre) / a)))
    t2 = min(math.acos(max(-1.0, min(1.0, (lo - centre) / a))), t_limit)
    if t2 <= t1:
        return _Share(0.0, 0.0, 0.0, 0.0, 0.0)
    span = t2 - t1
    mean_cos = (math.sin(t2) - math.sin(t1)) / span
    mean_cos2 = (span / 2 + (math.sin(2 * t2) - math.sin(2 * t1)) / 4) / span
    return _Share(span / t_limit, centre + a * mean_cos, a * a * (mean_cos2 - mean_cos**2), 1 - mean_cos2, 0.0)


def _shapes(sheet: SpecSheet, lo: float, hi: float) -> list[_Share]:
    length = sheet.length_m
    # The model's stringbed starts at the pin (its throat anchor is the pin): so does the hoop.
    head_start = PIN_FRACTION * length - FRAME_WALL_M
    a = (length - head_start - FRAME_WALL_M) / 2  # the hoop's centre line
    centre = length - FRAME_WALL_M / 2 - a
    tip_limit = math.acos(1 - TIP_LENGTH_M / a)  # the hoop's top TIP_LENGTH_M, as a ring of its own
    return [_uniform(0.0, GRIP_LENGTH_M, lo, hi, HANDLE_HALF_WIDTH_M),
            _uniform(GRIP_LENGTH_M, head_start, lo, hi, SHAFT_HALF_WIDTH_M),
            _uniform(head_start, head_start + THROAT_LENGTH_M, lo, hi, per_b2=THROAT_SPAN**2 / 3),
            _ring(centre, a, lo, hi),
            _ring(centre, a, lo, hi, tip_limit)]


def _frame_masses(sheet: SpecSheet, mass: float, first: float, second_axis: float) -> np.ndarray:
    """The shapes' masses meeting the frame's mass, first moment about the butt and second moment
    about the swingweight axis (to a part in 1e9), nearest the typical shares and none negative;
    refused when no such masses exist."""
    from scipy import optimize

    axis = modes.SWINGWEIGHT_AXIS_M
    whole = _shapes(sheet, -1.0, sheet.length_m + 1.0)
    a = np.array([[1.0] * len(whole), [s.mean for s in whole], [s.variance + (s.mean - axis) ** 2 for s in whole]])
    target = np.array([mass, first, second_axis])
    weight = 1e5 / target[:, None]  # the three equations, relative, far above the pull to the typical shares
    system = np.vstack([a * weight, np.eye(len(whole)) / mass])
    wanted = np.concatenate([target * weight[:, 0], TYPICAL_SHARES])
    solution = optimize.lsq_linear(system, wanted, bounds=(0.0, np.inf), method="bvls", tol=1e-14)
    masses = solution.x
    if np.max(np.abs(a @ masses / target - 1)) > 1e-6:
        raise InputError("swingweight", f"no frame of handle, shaft and head shapes has {sheet.mass_kg * 1e3:g} g, a "
                         f"balance {sheet.balance_m * 100:.1f} cm and a swingweight {sheet.swingweight_kgm2 * 1e4:.1f} "
                         "kg cm2 with this length", "check the spec values; docs/rackets.md shows the shapes")
    return masses


# -- strings and stringbed -------------------------------------------------------------------------

def string_mass(sheet: SpecSheet) -> float:
    """The strings' mass: mean chords of the elliptical bed (pi/4 of the longest) plus the loops."""
    bed = math.pi / 4 * (sheet.mains * sheet.surface_length_m + sheet.crosses * sheet.surface_width_m)
    loops = 2 * STRING_END_LOOP_M * (sheet.mains + sheet.crosses)
    return STRING_DENSITY_KG_M3 * math.pi / 4 * sheet.gauge_m**2 * (bed + loops)


def layout_scale(sheet: SpecSheet) -> float:
    return math.sqrt(sheet.head_m2 / (REFERENCE_HEAD_IN2 * INCH_M**2))


# -- the build -------------------------------------------------------------------------------------

def _moments(parts: list[_Share], masses: np.ndarray, b2: float) -> tuple[float, float, float, float]:
    """Mass, centre, central variance sum (kg m^2) and sum of m y^2 of the shapes' parts."""
    m = sum(w * s.fraction for w, s in zip(masses, parts, strict=True))
    if m <= 0:
        return 0.0, 0.0, 0.0, 0.0
    first = sum(w * s.fraction * s.mean for w, s in zip(masses, parts, strict=True))
    centre = first / m
    spread = sum(w * s.fraction * (s.variance + (s.mean - centre) ** 2) for w, s in zip(masses, parts, strict=True))
    lateral = sum(w * s.fraction * (s.y2 + s.y2_per_b2 * b2) for w, s in zip(masses, parts, strict=True))
    return m, centre, spread, lateral


def build(sheet: SpecSheet, *, reference=None, rules: str | Rules | None = None) -> Built:
    """The preset values, sources, estimated paths and checks for one spec sheet, by ``rules``
    (:func:`named_rules`: the TWU calibration by default)."""
    from backhand.presets.racket import load_racket

    reference = reference or load_racket("lm8-57")
    rules = named_rules(rules)
    est = sheet.estimated
    values: dict[str, object] = {}
    sources: dict[str, str] = {}
    estimated: list[str] = []

    def put(path: str, value, source: str, depends: tuple[str, ...] = (), rule: bool = False) -> None:
        missing = [f for f in depends if f in est]
        values[path] = value
        note = source
        if missing or rule:
            note = "estimated: " + source + "".join(f"; {f} estimated as {est[f]}" for f in missing)
            estimated.append(path)
        sources[path] = note

    scale = layout_scale(sheet)
    geometry = {n: reference[f"stringbed.geometry.{n}"] * scale for n in GEOMETRY}
    # Step 1: the strings, in the nine particles.
    strings = string_mass(sheet)
    node_mass = strings / 9
    length = sheet.length_m
    pin = PIN_FRACTION * length
    nodes_place = {"stringbed.node_mass_kg": node_mass, "frame.pin_from_butt_m": pin,
                   **{f"stringbed.geometry.{n}": v for n, v in geometry.items()}}
    _, _, nodes = modes.parts(BuildLookup(nodes_place, frame_zero=True))
    node_total = 9 * node_mass
    node_first = node_mass * float(nodes.along.sum())
    node_second = node_mass * float(np.sum((nodes.along - modes.SWINGWEIGHT_AXIS_M) ** 2))
    node_twist = node_mass * float(np.sum(nodes.lateral**2))
    mass, first = sheet.mass_kg, sheet.mass_kg * sheet.balance_m
    swing, twist = sheet.swingweight_kgm2, sheet.twistweight_kgm2
    if not sheet.strung:  # the sheet is the frame's; the strings come on top
        mass, first, swing = mass + node_total, first + node_first, swing + node_second
        twist = None if twist is None else twist + node_twist
    frame_mass = mass - node_total
    if frame_mass <= 0.5 * mass:
        raise InputError("mass_g", f"{sheet.mass_kg * 1e3:g} g leaves {frame_mass * 1e3:.0f} g for the frame after "
                         f"{strings * 1e3:.0f} g of strings", "check the mass and whether it is strung")
    depth = frame_mass * sheet.beam_m**2 / 12  # the beam's depth adds to the transverse and long-axis moments
    masses = _frame_masses(sheet, frame_mass, first - node_first, swing - node_second - depth)

    # The hoop's width: from the twistweight when given, else the head's width.
    fixed = sum(w * s.y2 for w, s in zip(masses, _shapes(sheet, -1, length + 1), strict=True))
    per_b2 = sum(w * s.y2_per_b2 for w, s in zip(masses, _shapes(sheet, -1, length + 1), strict=True))
    if twist is not None:
        b2 = (twist - node_twist - depth - fixed) / per_b2 if per_b2 > 0 else -1.0
        if b2 <= 0:
            raise InputError("twistweight", f"{sheet.twistweight_kgm2 * 1e4:.1f} kg cm2 is less than the handle, "
                             "shaft and strings alone give", "check the twistweight (kg cm2 about the long axis)")
        half = sheet.surface_width_m / 2
        # The hoop surrounds the strings: its centre line cannot run well inside the hitting
        # surface's edge, nor half as wide again.
        if not 0.8 * half <= math.sqrt(b2) <= 1.5 * (half + FRAME_WALL_M):
            width = 2 * math.sqrt(b2) * 100
            raise InputError("twistweight", f"{sheet.twistweight_kgm2 * 1e4:.1f} kg cm2 needs a hoop {width:.0f} cm "
                             f"wide around a hitting surface {2 * half * 100:.0f} cm wide",
                             "check the twistweight (kg cm2 about the long axis) and the head size")
    else:
        b2 = rules.hoop_half_width(sheet) ** 2

    mass_fields = ("mass_g", "balance_cm", "swingweight", "length_in", "head_in2", "pattern", "string_gauge_mm")
    twist_fields = mass_fields + ("twistweight",)
    shape_note = "from the mass, balance, swingweight by the four-shape frame (docs/rackets.md, step 2)"
    put("frame.length_m", length, "spec sheet length", ("length_in",))
    put("frame.pin_from_butt_m", pin, f"antinode rule: {PIN_FRACTION:.4f} x length (Table 5.3 over 5.2.3's lengths, "
        "+-0.003 x length)", ("length_in",))
    put("frame.handle_point_from_butt_m", HANDLE_POINT_M, "Appendix 1 listing, L13 (the grip's handle point)")
    for part, lo, hi in (("handle", -1.0, pin), ("head", pin, length + 1.0)):
        m, centre, spread, lateral = _moments(_shapes(sheet, lo, hi), masses, b2)
        if m <= 1e-4:
            raise InputError("balance_cm", f"the frame shapes leave no mass on the {part} side of the pin",
                             "check the balance and swingweight")
        part_depth = m * sheet.beam_m**2 / 12
        put(f"frame.{part}_mass_kg", m, shape_note, mass_fields)
        if part == "handle":
            put("frame.handle_com_from_butt_m", centre, shape_note, mass_fields)
        else:
            put("frame.head_com_from_pin_m", centre - pin, shape_note, mass_fields)
        put(f"frame.{part}_inertia_transverse_kgm2", spread + part_depth, shape_note + "; beam depth "
            f"{sheet.beam_m * 1e3:g} mm", mass_fields + ("beam_mm",))
        twist_note = ("the hoop's width from the twistweight" if sheet.twistweight_kgm2 is not None
                      else f"the hoop's width by the {rules.name} rule ({rules.source}), no twistweight given")
        put(f"frame.{part}_inertia_longitudinal_kgm2", lateral + part_depth, f"{twist_note}; beam depth",
            twist_fields + ("beam_mm",), rule=sheet.twistweight_kgm2 is None)
        put(f"frame.{part}_inertia_frontal_kgm2", spread + lateral, f"flat frame: transverse plus longitudinal less "
            f"the beam's depth; {twist_note}", twist_fields, rule=sheet.twistweight_kgm2 is None)

    put("stringbed.node_mass_kg", node_mass, f"the strings' mass over nine: {strings * 1e3:.1f} g (pattern, gauge, "
        f"head; density {STRING_DENSITY_KG_M3:g} kg/m3 +-15 %)", ("pattern", "string_gauge_mm", "head_in2"))
    for n, v in geometry.items():
        put(f"stringbed.geometry.{n}", v, f"the listing's layout (LM 8, {REFERENCE_HEAD_IN2:g} in2) x {scale:.4f}, "
            "the square root of the head-size ratio", ("head_in2",))
    strings_ratio = (sheet.mains + sheet.crosses) / sum(REFERENCE_PATTERN)
    st0 = ST0_PER_TENSION * sheet.tension_n * (1 - TENSION_LOSS) * strings_ratio
    put("stringbed.initial_tension_n", st0, f"{ST0_PER_TENSION:.3f} x tension x (1 - {TENSION_LOSS:g} loss) x strings"
        f" / 35 (Table 5.20 over the thesis's tensions, +-{ST0_SCATTER * 100:.0f} %)", ("tension_lbs", "pattern"))
    gauge = (sheet.gauge_m / REFERENCE_GAUGE_M) ** 2
    for name in BASE_STIFFNESS.values():
        count = (sheet.mains / REFERENCE_PATTERN[0]) if name in _MAINS else (sheet.crosses / REFERENCE_PATTERN[1])
        put(f"stringbed.{name}", reference[f"stringbed.{name}"] * count * gauge / scale,
            "LM 8 57 lbs (listing, Table 5.20) x strings / reference count x (gauge / 1.30 mm)^2 / layout scale "
            "(stiffness kept across tension as Table 5.20 did; +-50 %, the LM Prestige's differ 2-7 x)",
            ("pattern", "string_gauge_mm", "head_in2"), rule=True)
    for name in FRAME_FACTOR.values():
        put(f"stringbed.{name}", reference[f"stringbed.{name}"], "LM 8 57 lbs (listing, Table 5.20)", rule=True)
    for name, mu in FRICTION.items():
        put(f"friction.{name}", mu, "mean of the thesis's two stringbeds (Table 5.11, +-0.05)", rule=True)
    put("reference.string_tension_lbs", sheet.tension_n / LBF_N, "spec sheet tension", ("tension_lbs",))

    # Step 4: frame stiffness and damping.
    lever = length - pin
    if sheet.frequency_hz is not None:
        look = BuildLookup({**values, "frame.out_of_plane_stiffness_nm_rad": 1000.0})
        k_out = modes.stiffness_for_frequency(look, sheet.frequency_hz)
        put("frame.out_of_plane_stiffness_nm_rad", k_out, "so that the model's linearised free-free mode is at the "
            f"given {sheet.frequency_hz:g} Hz")
    else:
        k_out = rules.stiffness(sheet.ra, lever)
        put("frame.out_of_plane_stiffness_nm_rad", k_out, f"{rules.name} RA rule k = {rules.ra_constant:.1f} x (RA / "
            f"{rules.ra_reference:g})^{rules.ra_exponent:.3f} x (pin to tip)^2 ({rules.source})", ("ra", "length_in"))
    put("frame.in_plane_stiffness_nm_rad", k_out * IN_PLANE_RATIO, f"{IN_PLANE_RATIO:.3f} x out of plane (Tables 5.7, "
        "5.8: 1.81, 1.67)", rule=True)
    put("frame.out_of_plane_damping_nms_rad", k_out * OUT_DAMPING_S, f"stiffness x {OUT_DAMPING_S * 1e6:.1f} us "
        "(Table 5.7: 33, 37 us)", rule=True)
    put("frame.in_plane_damping_nms_rad", k_out * IN_PLANE_RATIO * IN_DAMPING_S, f"stiffness x {IN_DAMPING_S * 1e6:.1f}"
        " us (Table 5.8: 55, 56 us)", rule=True)

    look = BuildLookup(values)
    props = modes.mass_properties(look)
    frequency = modes.out_of_plane_hz(look)
    checks = {}

    def check(name: str, target: float, model: float) -> None:
        checks[name] = {"target": target, "model": model, "relative_error": (model - target) / target}

    check("mass_kg", sheet.mass_kg, props["mass_kg"] - (0 if sheet.strung else node_total))
    check("balance_m", sheet.balance_m, props["balance_m"] if sheet.strung else
          (props["mass_kg"] * props["balance_m"] - node_first) / (props["mass_kg"] - node_total))
    bare = 0.0 if sheet.strung else 1.0  # an unstrung sheet is checked against the model less its strings
    check("swingweight_kgm2", sheet.swingweight_kgm2, props["swingweight_kgm2"] - bare * node_second)
    if sheet.twistweight_kgm2 is not None:
        check("twistweight_kgm2", sheet.twistweight_kgm2, props["twistweight_kgm2"] - bare * node_twist)
    if sheet.frequency_hz is not None:
        check("frequency_hz", sheet.frequency_hz, frequency)
    if sheet.ra is not None and "ra" not in est:
        check("ra", sheet.ra, rules.ra_of(values["frame.out_of_plane_stiffness_nm_rad"], lever))
    # per_b2: how the twistweight grows with the hoop's squared half width (the calibration's slope)
    derived = {"strung_mass_kg": props["mass_kg"], "string_mass_kg": strings, "frequency_hz": frequency,
               "in_plane_frequency_hz": modes.in_plane_hz(look), "ra": rules.ra_of(k_out, lever),
               "twistweight_kgm2": props["twistweight_kgm2"], "polar_kgm2": props["polar_kgm2"],
               "hoop_half_width_m": math.sqrt(b2), "twistweight_per_b2_kg": per_b2}
    return Built(values, sources, estimated, checks, derived)


class BuildLookup(dict):
    """Preset-like access by path for values being built (``frame_zero`` fills the frame's parts
    with nothing, for the string particles' places alone)."""

    def __init__(self, values: dict, frame_zero: bool = False):
        super().__init__(values)
        if frame_zero:
            for part in ("handle", "head"):
                self.setdefault(f"frame.{part}_mass_kg", 0.0)
                for axis in ("transverse", "frontal", "longitudinal"):
                    self.setdefault(f"frame.{part}_inertia_{axis}_kgm2", 0.0)
            self.setdefault("frame.handle_com_from_butt_m", 0.0)
            self.setdefault("frame.head_com_from_pin_m", 0.0)
