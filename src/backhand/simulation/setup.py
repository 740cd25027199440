"""One run's inputs, resolved and validated: the trial, its equipment presets and the one parameter
set (every path ``backhand parameters`` lists), and the time grid of the arm's motion."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from backhand.components import face
from backhand.components.face import Impact
from backhand.errors import InputError
from backhand.motion.chain import BodyKinematics, ChainParameters, ChainState, PointKinematics
from backhand.muscles.model import check_model as check_muscle_model
from backhand.muscles.model import muscle_parameters
from backhand.player.subject_file import SubjectFiles, load_subject_files, subject_segments
from backhand.presets.ball import BALL_SCHEMA, load_ball
from backhand.presets.parameter_set import Parameter, ParameterSet
from backhand.presets.players import PARAMETER_PATHS, TRIAL, canonical, level_sources, level_values
from backhand.presets.racket import (
    RACKET_SCHEMA,
    load_racket,
    split_overrides,
    stringbed_geometry,
)
from backhand.presets.run_defaults import LISTING_WOBBLING_SPRINGS, SEGMENTS, SPECS, defaults
from backhand.trials.player_swing import level_swing
from backhand.trials.trial_file import IN_HAND_SPEEDS, TRIAL_PREPARATION, Trial, load_trial

INPUT_DT = 5e-5  # s: grid of the tabulated arm motion (linear interpolation inside the integrator)


# A trial file's grip section (Table 4.7) -> the parameter paths.
TRIAL_GRIP_PATHS = {"hypothenar_stiffness_n_m": "grip.hypothenar_stiffness_n_m",
                    "thenar_stiffness_n_m": "grip.thenar_stiffness_n_m",
                    "hypothenar_damping_ns_m2": "grip.hypothenar_damping_ns_m2",
                    "thenar_damping_ns_m2": "grip.thenar_damping_ns_m2",
                    "handle_torsion_stiffness_nm_rad": "grip.torsion_stiffness_nm_rad",
                    "handle_torsion_damping_nms_rad2": "grip.torsion_damping_nms_rad",
                    "hypothenar_preload_n": "grip.hypothenar_preload_n", "thenar_preload_n": "grip.thenar_preload_n"}


# The trial's racket speeds in the hand at impact (listing U17..U22) -> Trial fields; the parameter
# paths are the trial file's own.
TRIAL_IN_HAND_FIELDS = {"racket_in_hand.handle_velocity_m_s": "racket_in_hand_handle_velocity_m_s",
                        "racket_in_hand.angle_rates_rad_s": "racket_in_hand_angle_rates_rad_s"}


def time_grid(end_s: float) -> np.ndarray:
    return np.arange(0.0, end_s + 5 * INPUT_DT, INPUT_DT)


def grid_rows(times: np.ndarray) -> np.ndarray | None:
    """The rows of :func:`time_grid` at ``times``, or None where some of them fall between rows."""
    rows = np.rint(np.asarray(times, dtype=float) / INPUT_DT).astype(int)
    return rows if np.allclose(rows * INPUT_DT, times, rtol=0.0, atol=1e-12) else None


def base_inputs(body, origin, gravity_m_s2: float) -> dict[str, np.ndarray]:
    """Moving-base inputs for a prescribed body: its angular velocity and origin velocity in body
    components, their time derivatives, and gravity in body components."""
    rot = body.rotation
    to_body = lambda v: np.einsum("kji,kj->ki", rot, v)  # noqa: E731
    w = to_body(body.angular_velocity)
    v = to_body(origin.velocity)
    columns = {}
    for i, axis in enumerate("xyz"):
        columns[f"base.angular_velocity_{axis}"] = w[:, i]
        columns[f"base.angular_acceleration_{axis}"] = to_body(body.angular_acceleration)[:, i]
        columns[f"base.origin_velocity_{axis}"] = v[:, i]
    rate = to_body(origin.acceleration) - np.cross(w, v)
    gravity = to_body(np.broadcast_to([0.0, 0.0, -gravity_m_s2], w.shape))
    for i, axis in enumerate("xyz"):
        columns[f"base.origin_velocity_rate_{axis}"] = rate[:, i]
        columns[f"gravity.{axis}"] = gravity[:, i]
    return columns


def prescribed_base(chain: ChainState, name: str, gravity_m_s2: float,
                    base: Callable[[], tuple[BodyKinematics, PointKinematics]]) -> dict[str, np.ndarray]:
    """:func:`base_inputs` of a body the chain prescribes (``base()``: the body and the point its
    inputs are taken at; ``name`` says which), made once per kept chain (:meth:`ChainState.derived`)
    and handed out as a new mapping of read-only arrays."""
    def make() -> dict[str, np.ndarray]:
        columns = base_inputs(*base(), gravity_m_s2)
        for values in columns.values():
            values.flags.writeable = False
        return columns

    return dict(chain.derived(("base_inputs", name, gravity_m_s2), make))


@dataclass
class Setup:
    """Everything a run needs, resolved and validated: the trial, the equipment presets and the
    one parameter set (``parameters``: every path ``backhand parameters`` lists, with sources)."""

    trial: Trial
    point: tuple[int, int]
    racket: Any
    ball: Any
    parameters: ParameterSet
    chain: ChainParameters
    end_s: float
    sample_s: float
    rtol: float
    atol: float
    impact: Impact | None = None  # where the ball lands; None: on the particle ``point``
    subject: SubjectFiles | None = None  # a user's player (--subject or the trial file's [subject])
    swing: dict = field(default_factory=dict)  # what rebuilding the swing for a player level said

    def __post_init__(self):
        if self.impact is None:
            self.impact = face.at_node(self.point)

    @property
    def strength(self) -> str | None:
        """The strength preset of the strength check and the torque generators (None: the thesis's)."""
        return self.subject.strength if self.subject is not None else None

    @property
    def options(self) -> dict[str, Any]:
        return {f"options.{k}": v for k, v in self.parameters.section("options").items()}

    @property
    def grip(self) -> dict[str, Any]:
        return self.parameters.section("grip")

    @property
    def wobbling(self) -> dict[str, dict[str, float]]:
        return {segment: self.parameters.section(f"wobbling.{segment}") for segment in SEGMENTS}


def trial_parameters(trial: Trial, racket, ball) -> ParameterSet:
    """The parameter set of one trial with these presets, before any override."""
    grip = ParameterSet(Parameter(path, float(getattr(trial.grip, field_name)), SPECS[path],
                                  trial.sources.get(f"grip.{field_name}", ""))
                        for field_name, path in TRIAL_GRIP_PATHS.items())
    in_hand = ParameterSet(Parameter(path, [float(x) for x in getattr(trial, field_name)], IN_HAND_SPEEDS[path],
                                     trial.sources.get(path, ""))
                           for path, field_name in TRIAL_IN_HAND_FIELDS.items())
    return (defaults().merged(grip).merged(in_hand).merged(ParameterSet.from_preset("racket.", racket, RACKET_SCHEMA))
            .merged(ParameterSet.from_preset("ball.", ball, BALL_SCHEMA)).merged(muscle_parameters()))


def prepare(trial: int | Trial, *, racket: str | None = None, point: str | tuple | Impact | None = None,
            impact_mm=None, overrides: dict[str, Any] | None = None, end_ms: float = 50.0, sample_ms: float = 0.5,
            rtol: float = 1e-7, atol: float = 1e-8, subject: str | Path | SubjectFiles | None = None) -> Setup:
    """Resolve a trial, its racket and every parameter override into a :class:`Setup`.
    ``overrides`` maps any path of :func:`trial_parameters` to a value (validated by its spec).
    ``point`` names a string particle (``R,C``); ``impact_mm`` (``ALONG,ACROSS``) any place between
    them (:mod:`backhand.components.face`); neither: the trial's own point. ``subject``: a user's
    player (a subject or measurement file, :mod:`backhand.player.subject_file`); without it the
    player the trial file names, if any; with one the chain and the wobbling masses are that
    player's (``options.body`` becomes ``subject``) and so is the strength."""
    trial = trial if isinstance(trial, Trial) else load_trial(trial)
    subject = resolve_subject(subject, trial)
    if not (math.isfinite(end_ms) and 0 < end_ms <= 100):
        raise InputError("--end-ms", f"{end_ms:g} ms is outside the simulated window", "give 0 < end <= 100 ms")
    if not (math.isfinite(sample_ms) and 0 < sample_ms <= 5):
        raise InputError("--sample-ms", f"{sample_ms:g} ms is not a sampling interval", "give 0 < dt <= 5 ms")
    overrides = dict(overrides or {})
    equipment = {k: overrides.pop(k) for k in list(overrides) if k.startswith(("racket.", "ball."))}
    racket_overrides, ball_overrides = split_overrides(equipment)
    racket_preset = load_racket(racket or trial.racket, racket_overrides)
    ball_preset = load_ball("pro-penn-titanium", ball_overrides)
    geometry = stringbed_geometry(racket_preset)
    impact = face.resolve(geometry, point, impact_mm, default=trial.impact_point)
    parameters = trial_parameters(trial, racket_preset, ball_preset).with_overrides(overrides)
    parameters, trial, swing = _player_level(parameters, trial, overrides)
    held = {path: trial.preset.values.get(path) for path in TRIAL_PREPARATION if path not in overrides}
    held = {path: value for path, value in held.items() if value is not None}
    if held:  # a technique's grip (optimise technique), unless --set gives another
        parameters = parameters.with_values(held, f"the trial file {trial.name}")
    check_muscle_model(parameters["muscles.model"])
    if parameters["options.wobbling_springs"] == "listing":
        parameters = parameters.with_overrides(
            {f"wobbling.{s}.{name}": v for s, (k, c) in LISTING_WOBBLING_SPRINGS.items()
             for name, v in (("stiffness_n_m3", k), ("damping_ns_m", c))})
    if subject is not None and "options.body" in overrides and overrides["options.body"] != "subject":
        raise InputError("--subject", f"a player's file cannot go with options.body={overrides['options.body']}",
                         "drop --set options.body=... or the subject")
    if subject is not None:
        parameters = parameters.with_values({"options.body": "subject"}, f"the player of {subject.origin}")
    if parameters["options.body"] == "subject":
        parameters = parameters.with_values(subject_values(subject), lambda path: _subject_source(subject, path))
    chain_values = parameters.section("chain")
    if not parameters["options.gravity"]:
        chain_values["gravity_m_s2"] = 0.0
    chain = ChainParameters(**chain_values)
    return Setup(trial, impact.nearest, racket_preset, ball_preset, parameters, chain, end_ms * 1e-3,
                 sample_ms * 1e-3, rtol, atol, impact, subject, swing)


def _player_level(parameters: ParameterSet, trial: Trial, overrides: dict[str, Any]
                  ) -> tuple[ParameterSet, Trial, dict]:
    """A player level's preparation (where ``--set`` gave no value of its own) and swing."""
    level = canonical(parameters["options.player_level"])
    if level == TRIAL:
        return parameters, trial, {}
    values, sources = level_values(level), level_sources(level)
    unset = {name: path for name, path in PARAMETER_PATHS.items() if path not in overrides}
    parameters = parameters.with_values({path: values[name] for name, path in unset.items()},
                                        {path: f"player level {level}: {sources[name]}"
                                         for name, path in unset.items()}.get)
    trial, swing = level_swing(trial, level)
    return parameters, trial, swing


def player_rows(parameters: ParameterSet, subject: SubjectFiles | None) -> list[dict]:
    """The rows ``backhand parameters`` lists: the set with a player's chain and wobbling masses in
    it (with their sources), and, with a player, the strength functions the check and the torque
    generators use."""
    from backhand.player.strength import NINE, SCHEMA, load_strength

    if subject is None:
        return parameters.rows()
    parameters = parameters.with_values({"options.body": "subject"}, f"the player of {subject.origin}")
    rows = parameters.with_values(subject_values(subject), lambda path: _subject_source(subject, path)).rows()
    source = subject.source("strength")
    for joint, movements in load_strength(subject.strength).items():
        for movement, p in movements.items():
            for name in NINE:
                path = f"{joint}.{movement}.{name}"
                spec = SCHEMA.spec(path)
                rows.append({"path": f"strength.{path}", "value": getattr(p, name), "unit": spec.unit if spec else "",
                             "source": source, "range": spec.range if spec else None})
    return rows


def resolve_subject(subject: str | Path | SubjectFiles | None, trial: Trial | None = None) -> SubjectFiles | None:
    """The player of a run: the one given, else the one the trial file names, else None (thesis)."""
    if isinstance(subject, SubjectFiles):
        return subject
    if subject is not None:
        return load_subject_files(subject)
    if trial is not None and trial.subject_file is not None:
        return load_subject_files(trial.subject_file, "subject.file")
    return None


def _subject_source(subject: SubjectFiles | None, path: str) -> str:
    if subject is None:
        return "bundled subject (options.body = subject): backhand.player, Yeadon inertia, Table 4.2 lengths, " \
               "Eqs. 4.1-4.5"
    return subject.source("chain" if path.startswith("chain.") else "wobbling")


def subject_values(subject: SubjectFiles | None = None) -> dict[str, float]:
    """The player's chain and wobbling-mass values by parameter path (gravity is not the player's)."""
    chain, tissue = subject_body(ChainParameters.listing().gravity_m_s2, subject)
    values = {f"chain.{name}": getattr(chain, name) for name in SUBJECT_CHAIN_FIELDS}
    values |= {f"wobbling.{s}.{k}": v for s, part in tissue.items() for k, v in part.items()}
    return values


# The chain values a player's measurements give (the rest, thorax-to-shoulder and the hand's
# offset, stay the listing's: the trial's geometry places them).
SUBJECT_CHAIN_FIELDS = (
    *(f"{b}_mass_kg" for b in ("thorax", "upper_arm", "forearm", "hand")),
    *(f"{b}_inertia_{i}_kg_m2" for b in ("thorax", "upper_arm", "forearm", "hand") for i in (1, 2, 3)),
    "shoulder_to_upper_arm_com_m", "upper_arm_length_m", "elbow_to_forearm_com_m", "forearm_length_m",
    "wrist_to_hand_com_m")


def subject_body(gravity_m_s2: float, subject: SubjectFiles | None = None
                 ) -> tuple[ChainParameters, dict[str, dict[str, float]]]:
    """The bundled subject's segments (backhand.player: yeadon inertia, Table 4.2 lengths, bone
    and soft tissue split by Eqs. 4.1-4.5) as chain parameters and wobbling masses. Inertia
    axes: the listing's axis 1 is each segment's long axis. The reconstructed trials were built
    on the listing's lengths, so with this body the ball starts a few millimetres from the
    trial's ball position (it is always placed on the struck particle). ``subject``: a user's
    player (default: the bundled subject)."""
    s = subject_segments(subject)
    torso, arm, fore, hand = s["torso"], s["upper_arm"], s["forearm"], s["hand"]
    longest_first = lambda i: (i[2], i[0], i[1])  # noqa: E731  (lateral, frontal, long) -> listing 1, 2, 3
    ia, ib, ic = longest_first(torso["inertia_kgm2"]), longest_first(arm["fixed_inertia_kgm2"]), longest_first(
        fore["fixed_inertia_kgm2"])
    chain = ChainParameters.listing(
        thorax_mass_kg=torso["mass_kg"], upper_arm_mass_kg=arm["fixed_mass_kg"], forearm_mass_kg=fore["fixed_mass_kg"],
        hand_mass_kg=hand["mass_kg"],
        thorax_inertia_1_kg_m2=ia[0], thorax_inertia_2_kg_m2=ia[1], thorax_inertia_3_kg_m2=ia[2],
        upper_arm_inertia_1_kg_m2=ib[0], upper_arm_inertia_2_kg_m2=ib[1], upper_arm_inertia_3_kg_m2=ib[2],
        forearm_inertia_1_kg_m2=ic[0], forearm_inertia_2_kg_m2=ic[1], forearm_inertia_3_kg_m2=ic[2],
        hand_inertia_1_kg_m2=hand["inertia_kgm2"][0], hand_inertia_2_kg_m2=hand["inertia_kgm2"][1],
        hand_inertia_3_kg_m2=hand["inertia_kgm2"][2],
        shoulder_to_upper_arm_com_m=arm["fixed_com_m"], upper_arm_length_m=arm["length_m"],
        elbow_to_forearm_com_m=fore["fixed_com_m"], forearm_length_m=fore["length_m"],
        wrist_to_hand_com_m=hand["com_m"], gravity_m_s2=gravity_m_s2)
    tissue = {}
    for name, segment in (("upper_arm", arm), ("forearm", fore)):
        i1, i2, i3 = longest_first(segment["wobbling_inertia_kgm2"])
        tissue[name] = {"mass_kg": segment["wobbling_mass_kg"], "com_from_proximal_m": segment["wobbling_com_m"],
                        "inertia_1_kgm2": i1, "inertia_2_kgm2": i2, "inertia_3_kgm2": i3}
    return chain, tissue


def gravity_magnitude(setup: Setup) -> float:
    return setup.chain.gravity_m_s2
