"""One vocabulary for a player's level across the package: how a player holds into impact (the
presets ``presets/players/levels.toml``, chosen by ``options.player_level``) and where a player hits
the face (the session's impact distributions). ``elite`` and ``recreational``, the session's older
names, are aliases of ``skilled`` and ``intermediate``."""

from __future__ import annotations

from functools import lru_cache

from backhand.errors import InputError
from backhand.presets import Preset, load
from backhand.presets.spec import Schema, Spec

LEVELS = ("skilled", "intermediate", "novice")
ALIASES = {"elite": "skilled", "recreational": "intermediate"}
TRIAL = "trial"  # the trial's own swing and the defaults' preparation
PLAYER_LEVEL_CHOICES = (TRIAL, *LEVELS, *ALIASES)

# The preparation's kinds of value (its parameters in parameters/run_defaults.py share them).
ONSET_MS = Spec("real", "ms", minimum=-2000.0, maximum=0.0,
                description="when the rise starts, ms from impact: at or before it (<= 0)")
RISE_MS = Spec("positive", "ms", maximum=2000.0)
GRIP_FORCE_N = Spec("positive", "N", minimum=0.5, maximum=1000.0)

_LEVEL_SPECS = {
    "co_contraction": Spec("fraction"),
    "co_contraction_onset_ms": ONSET_MS,
    "co_contraction_rise_ms": RISE_MS,
    "grip_force_n": GRIP_FORCE_N,
    "wrist_flexion_deg": Spec("real", "deg", minimum=-70.0, maximum=80.0),
    "wrist_flexion_rate_rad_s": Spec("real", "rad/s", minimum=-30.0, maximum=30.0),
    "impact_distribution": Spec("choice", choices=("elite", "recreational")),
}
SCHEMA = Schema("player levels", {f"{level}.{name}": spec for level in LEVELS for name, spec in _LEVEL_SPECS.items()})
# Each level's values as the run's parameter paths.
PARAMETER_PATHS = {"co_contraction": "options.co_contraction",
                   "co_contraction_onset_ms": "preparation.co_contraction_onset_ms",
                   "co_contraction_rise_ms": "preparation.co_contraction_rise_ms",
                   "grip_force_n": "preparation.grip_force_n"}


def canonical(level: str, field: str = "options.player_level") -> str:
    """The level's own name (an alias resolved); ``trial`` stays ``trial``."""
    name = ALIASES.get(level, level)
    if name not in (TRIAL, *LEVELS):
        raise InputError(field, f"unknown player level {level!r}", f"choose one of {', '.join(PLAYER_LEVEL_CHOICES)}")
    return name


@lru_cache(maxsize=1)
def _presets() -> Preset:
    return load("players", "levels", SCHEMA)


def level_values(level: str) -> dict[str, object]:
    """A level's values by their names in the preset (``co_contraction``, ``wrist_flexion_deg``...)."""
    name = canonical(level)
    if name == TRIAL:
        return {}
    return _presets().section(name)


def level_sources(level: str) -> dict[str, str]:
    name = canonical(level)
    preset = _presets()
    return {key: preset.sources.get(f"{name}.{key}", "") for key in _LEVEL_SPECS} if name != TRIAL else {}
