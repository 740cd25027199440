"""Racket presets: frame, stringbed and friction parameters, validated, with their sources.

The bundled presets are the four racket/string combinations of the thesis (``lm-prestige-57``,
``lm-prestige-70``, ``lm8-57``, ``lm8-75``) and the 11-parameter stringbed fits of the two high
tensions (``-all11``). Users may pass their own ``.toml`` file of the same shape.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from backhand.components.face import FRICTION_REGION, GEOMETRY
from backhand.components.stringbed import BASE_STIFFNESS, FRAME_FACTOR, check_geometry, stringbed_parameters
from backhand.errors import InputError
from backhand.presets import Preset, Schema, Spec, load

RACKETS = ("lm-prestige-57", "lm-prestige-70", "lm8-57", "lm8-75")

# Ranges: generous bounds around real rackets (ITF: at most 0.737 m long; frames 0.2-0.4 kg), so
# that a typing slip (grams for kilograms, a lost exponent) is refused, not simulated.
_MASS = Spec("positive", "kg", maximum=1.0)
_LEN = Spec("positive", "m", maximum=1.0)
_MOI = Spec("positive", "kg m^2", maximum=0.1)
RACKET_SCHEMA = Schema(
    kind="rackets",
    specs={
        "frame.length_m": _LEN,
        "frame.pin_from_butt_m": _LEN,
        "frame.handle_point_from_butt_m": _LEN,
        "frame.handle_mass_kg": _MASS,
        "frame.handle_com_from_butt_m": _LEN,
        "frame.handle_inertia_transverse_kgm2": _MOI,
        "frame.handle_inertia_frontal_kgm2": _MOI,
        "frame.handle_inertia_longitudinal_kgm2": _MOI,
        "frame.head_mass_kg": _MASS,
        "frame.head_com_from_pin_m": _LEN,
        "frame.head_inertia_transverse_kgm2": _MOI,
        "frame.head_inertia_frontal_kgm2": _MOI,
        "frame.head_inertia_longitudinal_kgm2": _MOI,
        # Tables 5.7, 5.8 fit 500-2500 N m/rad and 0.01-0.2 N m s/rad; bounds a decade beyond.
        "frame.out_of_plane_stiffness_nm_rad": Spec("positive", "N m/rad", maximum=1e6),
        "frame.out_of_plane_damping_nms_rad": Spec("nonnegative", "N m s/rad", maximum=100.0),
        "frame.in_plane_stiffness_nm_rad": Spec("positive", "N m/rad", maximum=1e6),
        "frame.in_plane_damping_nms_rad": Spec("nonnegative", "N m s/rad", maximum=100.0),
        "stringbed.node_mass_kg": Spec("positive", "kg", maximum=0.1),
        # Table 5.20: ST0 500-1100 N, stiffnesses 1e4-3e5 N/m, factors 0.3-1.6.
        "stringbed.initial_tension_n": Spec("nonnegative", "N", maximum=1e4),
        **{f"stringbed.{n}": Spec("positive", "N/m", maximum=1e8) for n in BASE_STIFFNESS.values()},
        **{f"stringbed.{n}": Spec("positive", maximum=100.0) for n in FRAME_FACTOR.values()},
        **{f"stringbed.geometry.{n}": Spec("positive", "m", maximum=0.5) for n in GEOMETRY},
        # Table 5.11: 0.2-0.4; Coulomb coefficients above 2 are not a string surface.
        "friction.mu_centre": Spec("nonnegative", maximum=2.0),
        "friction.mu_edge": Spec("nonnegative", maximum=2.0),
        "friction.mu_corner": Spec("nonnegative", maximum=2.0),
    },
    optional={
        "reference.unstrung_mass_kg": None, "reference.unstrung_com_from_butt_m": None,
        "reference.unstrung_inertia_transverse_kgm2": None, "reference.unstrung_inertia_frontal_kgm2": None,
        "reference.unstrung_inertia_longitudinal_kgm2": None, "reference.brdc_mass_kg": None,
        "reference.brdc_stringbed_stiffness_percent": None, "reference.brdc_frame_stiffness_percent": None,
        "reference.brdc_balance_from_butt_m": None, "reference.string_tension_lbs": None,
        "stringbed.pretension_variant": "equation",
        "frame.torque_axes": "listing",
    },
    optional_specs={
        "reference.unstrung_mass_kg": _MASS, "reference.unstrung_com_from_butt_m": _LEN,
        "reference.unstrung_inertia_transverse_kgm2": _MOI, "reference.unstrung_inertia_frontal_kgm2": _MOI,
        "reference.unstrung_inertia_longitudinal_kgm2": _MOI, "reference.brdc_mass_kg": _MASS,
        "reference.brdc_stringbed_stiffness_percent": Spec("positive", "%", maximum=100.0),
        "reference.brdc_frame_stiffness_percent": Spec("positive", "%", maximum=100.0),
        "reference.brdc_balance_from_butt_m": _LEN,
        "reference.string_tension_lbs": Spec("positive", "lbs", maximum=150.0),
        "stringbed.pretension_variant": Spec("choice", choices=("equation", "listing")),
        "frame.torque_axes": Spec("choice", choices=("listing", "joint")),
    },
)
PRETENSION_VARIANTS = ("equation", "listing")


def _check_physical(racket: Preset) -> None:
    v = racket.values
    length, pin = v["frame.length_m"], v["frame.pin_from_butt_m"]
    if pin >= length:
        raise InputError("racket.frame.pin_from_butt_m", f"{pin:g} m is not inside the {length:g} m racket")
    if v["frame.handle_com_from_butt_m"] >= pin:
        raise InputError("racket.frame.handle_com_from_butt_m", "the handle part's centre must lie below the pin")
    if pin + v["frame.head_com_from_pin_m"] >= length:
        raise InputError("racket.frame.head_com_from_pin_m", "the head part's centre must lie inside the racket")
    if v["frame.handle_point_from_butt_m"] >= pin:
        raise InputError("racket.frame.handle_point_from_butt_m", "the handle point must lie on the handle")
    for part in ("handle", "head"):
        t, f, lo = (v[f"frame.{part}_inertia_{a}_kgm2"] for a in ("transverse", "frontal", "longitudinal"))
        # Principal moments of a rigid body obey the triangle inequality.
        if t > f + lo or f > t + lo or lo > t + f:
            raise InputError(f"racket.frame.{part}_inertia_frontal_kgm2",
                             "these principal moments of inertia violate the triangle inequality")
    if v["stringbed.pretension_variant"] not in PRETENSION_VARIANTS:
        raise InputError("racket.stringbed.pretension_variant", f"unknown {v['stringbed.pretension_variant']!r}",
                         f"choose one of {', '.join(PRETENSION_VARIANTS)}")
    if v["frame.torque_axes"] not in ("listing", "joint"):
        raise InputError("racket.frame.torque_axes", f"unknown {v['frame.torque_axes']!r}",
                         "choose listing or joint")
    check_geometry(stringbed_geometry(v))


def stringbed_geometry(racket) -> dict[str, float]:
    """The stringbed layout lengths of a racket preset (or its values), by the names
    ``components.face.layout`` takes."""
    return {n: racket[f"stringbed.geometry.{n}"] for n in GEOMETRY}


def load_racket(name_or_path: str | Path, overrides: Mapping[str, Any] | None = None) -> Preset:
    """A validated racket preset; ``overrides`` maps paths (with or without ``racket.``) to values."""
    return racket_with(load("rackets", name_or_path, RACKET_SCHEMA), overrides)


def racket_with(racket: Preset, overrides: Mapping[str, Any] | None) -> Preset:
    """A racket preset with some values replaced, validated as the file's own (no file read)."""
    if overrides:
        racket = racket.with_values({k.removeprefix("racket."): v for k, v in overrides.items()}, RACKET_SCHEMA,
                                    "racket.")
    _check_physical(racket)
    return racket


def split_overrides(overrides: Mapping[str, Any] | None) -> tuple[dict, dict]:
    """Equipment overrides by path into the racket's (``racket.*``) and the ball's (``ball.*``)."""
    racket, ball = {}, {}
    for path, value in (overrides or {}).items():
        head, _, rest = path.partition(".")
        if head == "racket" and rest:
            racket[rest] = value
        elif RACKET_SCHEMA.spec(path) is not None or path in RACKET_SCHEMA.optional:
            racket[path] = value  # a racket preset path without its prefix (as load_racket takes)
        elif head == "ball" and rest:
            ball[rest] = value
        else:
            raise InputError(path, "not a parameter of this experiment",
                             "give racket.* or ball.* paths; `backhand parameters --json` lists them")
    return racket, ball


def racket_parameters(racket: Preset) -> dict[str, float]:
    """The run-time model parameters of a racket (frame and stringbed)."""
    from backhand.components.frame import frame_parameters  # a sympy model: not needed to check a preset

    return {**frame_parameters(racket),
            **stringbed_parameters(racket, racket["stringbed.pretension_variant"])}


def friction_coefficient(racket: Preset, region: str) -> float:
    return racket[f"friction.mu_{region}"]


def particle_friction(racket: Preset) -> dict[str, float]:
    """Each string particle's friction coefficient, its region's (``ball.friction_mu.R_C``)."""
    return {f"ball.friction_mu.{r}_{c}": friction_coefficient(racket, region)
            for (r, c), region in FRICTION_REGION.items()}
