"""Ball presets: the visco-elastic contact fit (Table 5.9) and friction law, validated, with sources."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from backhand.errors import InputError
from backhand.presets import Preset, Schema, Spec, load

BALL_SCHEMA = Schema(
    kind="balls",
    specs={
        # Bounds well beyond any ball (ITF: 56.0-59.4 g, 65.4-73.0 mm) and Table 5.9's fits.
        "mass_kg": Spec("positive", "kg", maximum=1.0),
        "diameter_m": Spec("positive", "m", maximum=0.5),
        "stiffness_slope_n_m_per_m_s": Spec("real", "N/m per m/s", minimum=-1e5, maximum=1e5),
        "stiffness_intercept_n_m": Spec("real", "N/m", minimum=-1e7, maximum=1e7),
        "damping_slope_ns_m_per_m_s": Spec("real", "Ns/m per m/s", minimum=-1e3, maximum=1e3),
        "damping_intercept_ns_m": Spec("real", "Ns/m", minimum=-1e4, maximum=1e4),
        "valid_speed_min_m_s": Spec("positive", "m/s", maximum=100.0),
        "valid_speed_max_m_s": Spec("positive", "m/s", maximum=100.0),
        # The ball force is ramped in over this time (listing 0.1 ms, text 0.5 ms): a ramp as long
        # as a contact (about 4 ms) would change the impact.
        "force_ramp_s": Spec("positive", "s", maximum=2e-3),
        "fit_data.speed_m_s": Spec("vector", "m/s", length=6),
        "fit_data.stiffness_kn_m": Spec("vector", "kN/m", length=6),
        "fit_data.damping_ns_m": Spec("vector", "Ns/m", length=6),
    },
    optional={"friction_regularisation_m_s": 0.05, "friction_offset_regularisation_m": 1e-4,
              "friction_law": "text"},
    optional_specs={"friction_regularisation_m_s": Spec("positive", "m/s", maximum=1.0),
                    "friction_offset_regularisation_m": Spec("positive", "m", maximum=0.01),
                    "friction_law": Spec("choice", choices=("text", "listing"))},
)


FRICTION_LAWS = ("text", "listing")


def friction_parameters(ball: Preset) -> dict[str, float]:
    """Run-time parameters of the friction law."""
    return {"ball.friction_regularisation_m_s": ball["friction_regularisation_m_s"],
            "ball.friction_offset_regularisation_m": ball["friction_offset_regularisation_m"],
            "ball.friction_law": float(FRICTION_LAWS.index(ball["friction_law"]))}


def load_ball(name_or_path: str = "pro-penn-titanium", overrides: Mapping[str, Any] | None = None) -> Preset:
    """A validated ball preset; ``overrides`` maps paths (with or without ``ball.``) to values."""
    preset = load("balls", name_or_path, BALL_SCHEMA)
    if overrides:
        preset = preset.with_values({k.removeprefix("ball."): v for k, v in overrides.items()}, BALL_SCHEMA, "ball.")
    if preset["valid_speed_max_m_s"] <= preset["valid_speed_min_m_s"]:
        raise InputError("valid_speed_max_m_s", "must exceed valid_speed_min_m_s")
    return preset


def contact_coefficients(ball: Preset, inbound_speed_m_s: float) -> tuple[float, float]:
    """Stiffness (N/m) and damping (Ns/m) of the ball for an impact at this normal speed."""
    speed = abs(float(inbound_speed_m_s))
    k = ball["stiffness_slope_n_m_per_m_s"] * speed + ball["stiffness_intercept_n_m"]
    c = ball["damping_slope_ns_m_per_m_s"] * speed + ball["damping_intercept_ns_m"]
    if k <= 0 or c < 0:
        raise InputError("speed", f"{speed:g} m/s gives a non-physical ball stiffness or damping",
                         f"use a speed near the fitted range {ball['valid_speed_min_m_s']:g}-"
                         f"{ball['valid_speed_max_m_s']:g} m/s")
    return k, c


def speed_in_fitted_range(ball: Preset, speed: float) -> bool:
    return ball["valid_speed_min_m_s"] <= abs(speed) <= ball["valid_speed_max_m_s"]
