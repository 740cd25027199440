"""The forearm's muscle-tendon units as a run uses them: their architecture and groups from the
parameter set (``muscles.<unit>.*``, from ``presets/muscles/forearm.toml``), their paths from the
fitted path file (``presets/muscle_paths/``) or their constant moment arms, lengths scaled to the
player's forearm and maximal forces to the player's strength."""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from functools import cached_property, lru_cache
from pathlib import Path

import numpy as np

from backhand.errors import InputError
from backhand.muscles.paths import COORDINATES, PolynomialPath, constant_arm_path, design, exponents
from backhand.presets import PRESET_ROOT, Preset, load
from backhand.presets.parameter_set import Parameter, ParameterSet
from backhand.presets.spec import Schema, Spec

BUNDLED = "forearm"
GROUPS = ("extensors", "flexors", "pronators", "supinators", "elbow_flexors")
MOVEMENTS = ("wrist.extension", "wrist.flexion", "elbow.pronation", "elbow.supination", "none")
UNIT_SPECS = {
    "max_isometric_force_n": Spec("positive", "N", maximum=5000.0),
    "optimal_fibre_length_m": Spec("positive", "m", maximum=0.5),
    "tendon_slack_length_m": Spec("positive", "m", maximum=1.0),
    "pennation_rad": Spec("nonnegative", "rad", maximum=1.0),
    "group": Spec("choice", choices=GROUPS),
}
ARM_SPEC = Spec("real", "m", minimum=-0.1, maximum=0.1)
SETTING_SPECS = {
    "settings.tendon_strain_at_max_force": Spec("positive", "", maximum=0.2),
    "settings.max_contraction_velocity_lopt_s": Spec("positive", "1/s", maximum=50.0),
    "settings.activation_time_constant_ms": Spec("positive", "ms", maximum=500.0),
    "settings.deactivation_time_constant_ms": Spec("positive", "ms", maximum=1000.0),
    "settings.reference_elbow_flexion_rad": Spec("real", "rad", minimum=-0.5, maximum=3.0),
    "settings.reference_forearm_supination_rad": Spec("real", "rad", minimum=-3.5, maximum=1.5),
    **{f"groups.{g}": Spec("choice", choices=MOVEMENTS) for g in GROUPS},
}


def _units(name: str) -> dict[str, list[str]]:
    """The bundled file's units and the moment arms each gives (the schema follows the file)."""
    table = tomllib.loads((PRESET_ROOT / "muscles" / f"{name}.toml").read_text(encoding="utf-8"))
    return {k: [a for a in v if a.startswith("moment_arm_")] for k, v in table.items()
            if isinstance(v, dict) and k not in ("meta", "settings", "groups")}


def schema(units: dict[str, list[str]]) -> Schema:
    specs = dict(SETTING_SPECS) | {f"{u}.{name}": spec for u in units for name, spec in UNIT_SPECS.items()}
    arms = {f"{u}.{a}": ARM_SPEC for u, given in units.items() for a in given
            if a in {f"moment_arm_{c}_m" for c in COORDINATES}}
    return Schema("muscles", specs | arms)


def load_muscles(name: str = BUNDLED) -> tuple[Preset, Schema]:
    """A bundled muscle preset, validated by the schema its own units make."""
    preset_schema = schema(_units(name))
    return load("muscles", name, preset_schema), preset_schema


def read_path_file(text: str) -> tuple[dict[str, PolynomialPath], dict[str, dict], float]:
    """A path file's paths, their fit errors, and the fitted model's forearm length."""
    table = tomllib.loads(text)
    meta = table.pop("meta")
    paths, errors = {}, {}
    for unit, entry in table.items():
        crossed = tuple(COORDINATES.index(c) for c in entry["crossed"])
        paths[unit] = PolynomialPath(crossed, int(entry["degree"]), np.array(entry["coefficients"], dtype=float))
        errors[unit] = {k: float(v) for k, v in entry.items() if k.endswith("_mm")}
    return paths, errors, float(meta["forearm_length_m"])


@lru_cache(maxsize=4)
def fitted_paths(name: str = BUNDLED) -> tuple[dict[str, PolynomialPath], dict[str, dict], float]:
    """The bundled path file's paths (``presets/muscle_paths/NAME.toml``)."""
    return read_path_file((PRESET_ROOT / "muscle_paths" / f"{name}.toml").read_text(encoding="utf-8"))


def model_muscles(name: str = BUNDLED) -> dict[str, str]:
    """Our unit -> the fitted OpenSim model's muscle, as the path file records it."""
    table = tomllib.loads((PRESET_ROOT / "muscle_paths" / f"{name}.toml").read_text(encoding="utf-8"))
    return {unit: entry["model_muscle"] for unit, entry in table.items() if unit != "meta"}


def check_model(value: str) -> None:
    """``muscles.model``: the bundled units, or an OpenSim model file that OpenSim can read here."""
    if value == BUNDLED:
        return
    if not value.endswith(".osim"):
        raise InputError("muscles.model", f"{value!r} is neither {BUNDLED!r} nor an OpenSim .osim file",
                         f"give {BUNDLED} or PATH.osim")
    if not Path(value).is_file():
        raise InputError("muscles.model", f"no file {value}", "give the path of an OpenSim .osim model")
    from backhand.muscles.osim import opensim

    opensim()  # refused here, before the run, when the extra is missing


@dataclass(frozen=True)
class Unit:
    name: str
    group: str
    max_force_n: float
    optimal_fibre_m: float
    tendon_slack_m: float
    pennation_rad: float
    path: PolynomialPath

    @property
    def fibre_height_m(self) -> float:
        """The fibres' constant thickness across the pennation (the parallelogram model)."""
        return self.optimal_fibre_m * np.sin(self.pennation_rad)


@dataclass(frozen=True, eq=False)
class MuscleSet:
    units: tuple[Unit, ...]
    settings: dict
    groups: dict
    length_scale: float
    path_errors: dict

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(u.name for u in self.units)

    @cached_property
    def _basis(self) -> tuple[np.ndarray, np.ndarray]:
        """Every unit's path on one set of monomials: the exponents and an (terms, units) matrix of
        coefficients, so that the whole set's geometry is two matrix products."""
        degree = max(u.path.degree for u in self.units)
        powers = exponents(tuple(range(len(COORDINATES))), degree)
        index = {tuple(row): k for k, row in enumerate(powers)}
        matrix = np.zeros((len(powers), len(self.units)))
        for m, unit in enumerate(self.units):
            for row, c in zip(unit.path.powers, unit.path.coefficients, strict=True):
                matrix[index[tuple(row)], m] = unit.path.scale * c
        return powers, matrix

    def geometry(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Lengths (n, units) and moment arms (n, 4, units) at the postures ``q`` (n, 4)."""
        powers, matrix = self._basis
        values, grads = design(q, powers)
        return values @ matrix, -grads @ matrix

    def with_forces(self, factors: dict[str, float]) -> MuscleSet:
        units = tuple(Unit(u.name, u.group, u.max_force_n * factors.get(u.group, 1.0), u.optimal_fibre_m,
                           u.tendon_slack_m, u.pennation_rad, u.path) for u in self.units)
        return MuscleSet(units, self.settings, self.groups, self.length_scale, self.path_errors)


def muscle_set(values: dict, forearm_length_m: float, fitted: tuple | None = None) -> MuscleSet:
    """The units of a run's ``muscles.*`` values (keyed without the prefix), scaled to a forearm of
    ``forearm_length_m``: every length (paths, optimal fibre and tendon slack) by its ratio to the
    wrist model's forearm. ``fitted``: paths of another model (:func:`read_path_file`'s triple)."""
    paths, errors, model_forearm = fitted or fitted_paths()
    scale = forearm_length_m / model_forearm
    settings = {k.removeprefix("settings."): v for k, v in values.items() if k.startswith("settings.")}
    groups = {k.removeprefix("groups."): v for k, v in values.items() if k.startswith("groups.")}
    units = []
    reference = np.zeros(len(COORDINATES))
    reference[0] = settings["reference_elbow_flexion_rad"]
    reference[1] = settings["reference_forearm_supination_rad"]
    for name in _in_file_order(values):
        get = {k.removeprefix(f"{name}."): v for k, v in values.items() if k.startswith(f"{name}.")}
        arms = {j: get[f"moment_arm_{c}_m"] for j, c in enumerate(COORDINATES) if f"moment_arm_{c}_m" in get}
        if name in paths and arms:
            raise InputError(f"muscles.{name}", "has both a fitted path and moment arms", "give one of them")
        if name in paths:
            path = paths[name]
        elif arms:
            rest = get["tendon_slack_length_m"] + get["optimal_fibre_length_m"] * np.cos(get["pennation_rad"])
            path = constant_arm_path(reference, rest, arms)  # model size: scaled below, as the fitted paths
        else:
            raise InputError(f"muscles.{name}", "has no path (not in the fitted path file, no moment_arm_* values)",
                             "give its moment arms, e.g. moment_arm_wrist_flexion_m")
        units.append(Unit(name, get["group"], get["max_isometric_force_n"], get["optimal_fibre_length_m"] * scale,
                          get["tendon_slack_length_m"] * scale, get["pennation_rad"], path.scaled(scale)))
    return MuscleSet(tuple(units), settings, groups, scale, {u.name: errors[u.name] for u in units if u.name in errors})


def _in_file_order(values: dict) -> list[str]:
    seen = []
    for key in values:
        head = key.split(".")[0]
        if head not in ("settings", "groups") and head not in seen:
            seen.append(head)
    return seen


MODEL_SPEC = Spec("text", choices=(BUNDLED, "PATH.osim"),
                  description="forearm (the bundled units), or an OpenSim .osim model (the opensim extra)")


@lru_cache(maxsize=1)
def muscle_parameters() -> ParameterSet:
    """The bundled units as the run's ``muscles.*`` parameters, with ``muscles.model``."""
    preset, preset_schema = load_muscles(BUNDLED)
    model = Parameter("muscles.model", BUNDLED, MODEL_SPEC,
                      "the bundled units (presets/muscles/forearm.toml, paths fitted to Gonzalez et al. 1997)")
    return ParameterSet([model]).merged(ParameterSet.from_preset("muscles.", preset, preset_schema))
