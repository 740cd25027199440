"""The six bundled trials (1, 8, 24, 31, 36, 56): impact conditions, grip and RECONSTRUCTED motion.

Each trial is a preset ``presets/trials/trial-NN.toml`` (every value with its table as source)
plus ``trial-NN-motion.csv``, joint-angle histories in the format of
:mod:`backhand.motion.csvfile`. The histories are reconstructed, not measured: the document's
joint-angle graphs did not survive, so :mod:`backhand.trials.reconstruct` rebuilt them from the
impact conditions (docs/trials.md). Every trial says so in ``reconstructed`` and its description.

    >>> trial = load_trial(36)
    >>> trial.racket, trial.reconstructed
    ('lm8-75', True)
    >>> values, rates, accelerations = trial.motion.evaluate([0.0, 0.01])
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from functools import cached_property
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from backhand import presets
from backhand.errors import InputError
from backhand.motion.chain import ChainParameters, ChainState, chain_state_from_motion
from backhand.presets.racket import RACKETS

if TYPE_CHECKING:
    from backhand.motion.spline import JointAngleHistory

# The splines (scipy) and the reconstruction (scipy.optimize, the chain's loads) are imported where
# they are used: loading a trial's values, as the command line does to check its input, needs neither.

TRIAL_NUMBERS = (1, 8, 24, 31, 36, 56)
IMPACT_POINTS = tuple(f"{r},{c}" for r in (-1, 0, 1) for c in (-1, 0, 1))

_S = presets.Spec
# Bounds far beyond the listing's 3.5 m/s and 3.1 rad/s: a racket slipping or turning faster than this
# in a closed hand is a slip of units.
IN_HAND_SPEEDS = {
    "racket_in_hand.handle_velocity_m_s": _S("vector", "m/s", length=3, minimum=-10.0, maximum=10.0,
                                             description="U17..U19: rates of the handle point's measure numbers "
                                                         "from the hand point P9 in handle axes E"),
    "racket_in_hand.angle_rates_rad_s": _S("vector", "rad/s", length=3, minimum=-50.0, maximum=50.0,
                                           description="U20..U22: rates of the handle's body-321 angles in the "
                                                       "hand"),
}
# The preparation a trial file may carry (checked as the parameter set checks them).
TRIAL_PREPARATION = {"preparation.grip_force_n": _S("positive", "N", minimum=0.5, maximum=1000.0),
                     "preparation.grip_rise_ms": _S("positive", "ms", maximum=2000.0)}
SCHEMA = presets.Schema(
    "trials",
    {
        "reconstructed": _S("bool"),
        "trial.number": _S("positive"),
        "trial.racket": _S("choice", choices=RACKETS),
        "trial.string_tension_lbs": _S("positive", "lbs"),
        "trial.groundstroke": _S("choice", choices=("topspin", "slice")),
        "trial.impact_point": _S("choice", choices=IMPACT_POINTS),
        "trial.impact_location_code": _S("positive"),
        "impact.ball_inbound_velocity_m_s": _S("vector", "m/s", length=3),
        "impact.relative_velocity_m_s": _S("vector", "m/s", length=3),
        "impact.racket_velocity_m_s": _S("vector", "m/s", length=3),
        "impact.racket_angles_deg": _S("vector", "deg", length=3),
        "impact.ball_position_m": _S("vector", "m", length=3),
        "performance.ball_outbound_velocity_m_s": _S("vector", "m/s", length=3),
        "performance.contact_time_ms": _S("positive", "ms"),
        "grip.hypothenar_stiffness_n_m": _S("nonnegative", "N/m"),
        "grip.thenar_stiffness_n_m": _S("nonnegative", "N/m"),
        "grip.hypothenar_damping_ns_m2": _S("nonnegative", "N s/m^2"),
        "grip.thenar_damping_ns_m2": _S("nonnegative", "N s/m^2"),
        "grip.handle_torsion_stiffness_nm_rad": _S("nonnegative", "N m/rad"),
        "grip.handle_torsion_damping_nms_rad2": _S("nonnegative", "N m s/rad^2"),
        "grip.hypothenar_preload_n": _S("real", "N"),
        "grip.thenar_preload_n": _S("real", "N"),
        "grip.match_score_percent": _S("nonnegative", "%"),
        "racket_in_hand.orientation_rad": _S("vector", "rad", length=3),
        "reconstruction.face_tilt_deg": _S("real", "deg"),
        "reconstruction.face_yaw_deg": _S("real", "deg"),
        "reconstruction.wrist_flexion_after_impact_deg": _S("real", "deg"),
    },
    # A user's trial file names its motion CSV (relative to the TOML); a bundled one has its own beside it.
    # The racket's speeds relative to the hand at impact (the listing's U17..U22, 3.5, 4.5.3) may be
    # left out: the racket then starts at rest in the hand.
    # A technique written by `optimise technique` carries its grip into impact (preparation.*).
    optional={"motion.file": None, "subject.file": None, "capture.warnings": [],
              **{path: [0.0, 0.0, 0.0] for path in IN_HAND_SPEEDS}, **{path: None for path in TRIAL_PREPARATION}},
    optional_specs=IN_HAND_SPEEDS | TRIAL_PREPARATION,
)


@dataclass(frozen=True)
class GripParameters:
    """Hand-racket interface of one trial (Table 4.7), listing names in brackets."""

    hypothenar_stiffness_n_m: float  # KH
    thenar_stiffness_n_m: float  # KT
    hypothenar_damping_ns_m2: float  # CH
    thenar_damping_ns_m2: float  # CT
    handle_torsion_stiffness_nm_rad: float  # KTORE
    handle_torsion_damping_nms_rad2: float  # CTORE
    hypothenar_preload_n: float  # RH0
    thenar_preload_n: float  # RT0
    match_score_percent: float  # S_GRIP


@dataclass(frozen=True)
class Trial:
    """One bundled trial. Vectors are in the global frame N (x, y, z; z up, y the outbound
    ball direction), SI units unless the name says otherwise."""

    number: int
    name: str
    description: str
    reconstructed: bool
    racket: str
    string_tension_lbs: float
    groundstroke: str
    impact_point: str
    impact_location_code: int
    ball_inbound_velocity_m_s: np.ndarray
    relative_velocity_m_s: np.ndarray
    racket_velocity_m_s: np.ndarray
    racket_angles_deg: np.ndarray
    ball_position_m: np.ndarray
    ball_outbound_velocity_m_s: np.ndarray
    contact_time_ms: float
    grip: GripParameters
    racket_in_hand_orientation_rad: np.ndarray
    racket_in_hand_handle_velocity_m_s: np.ndarray  # U17..U19, m/s (backhand.motion.racket_in_hand)
    racket_in_hand_angle_rates_rad_s: np.ndarray  # U20..U22, rad/s
    face_tilt_deg: float
    face_yaw_deg: float
    wrist_flexion_after_impact_deg: float
    motion_path: Path
    sources: dict[str, str] = field(repr=False)
    preset: presets.Preset = field(repr=False)
    bundled: bool = False  # one of the thesis's six (load_trial), not a user's file (load_trial_file)
    file: Path | None = None  # the user's trial file (None for a bundled trial)
    subject_file: Path | None = None  # the player the trial file names ([subject] file), if any
    capture_warnings: tuple[str, ...] = ()  # what from-c3d found doubtful in the capture
    _with_motion: bool = field(default=True, repr=False)

    @property
    def label(self) -> str:
        """How a user sees the trial: its number for the thesis's six, its name for a user's file."""
        return str(self.number) if self.bundled else self.name

    @property
    def ref(self) -> int | str:
        """The trial in a JSON result: its number for the thesis's six, its name for a user's file."""
        return self.number if self.bundled else self.name

    @property
    def borrowed(self) -> list[str]:
        """Paths whose value was not measured for this trial but carried over from the template trial
        of ``motion from-c3d`` (their source says so). Empty for the bundled trials."""
        if self.bundled:
            return []
        # reconstruction.* only steer the rebuilding of a reconstructed motion: a measured one ignores them.
        return sorted(path for path, source in self.sources.items()
                      if is_borrowed(source) and not (path.startswith("reconstruction.") and not self.reconstructed))

    @cached_property
    def motion(self) -> JointAngleHistory:
        """The reconstructed joint-angle histories, fitted by interpolating quintic splines (the
        samples are noise-free)."""
        if not self._with_motion:
            raise InputError("trial.motion", "loaded without motion", "call load_trial(n) to read it")
        from backhand.motion.spline import JointAngleHistory

        return JointAngleHistory.from_csv(self.motion_path, noise_sd=0.0)

    def with_motion(self, motion: JointAngleHistory, description: str | None = None) -> Trial:
        """This trial driven by another joint-angle history (an ensemble member, a user's data)."""
        copy = replace(self, description=description or self.description, _with_motion=True)
        copy.__dict__["motion"] = motion  # fills the cached property
        return copy

    def chain_state(self, time_s, params: ChainParameters | None = None) -> ChainState:
        """The prescribed chain's kinematics at ``time_s`` (s, impact at 0)."""
        return chain_state_from_motion(self.motion, time_s, params)


def toml_value(v) -> str:
    """A value as TOML (numbers written back exactly; no TOML null, so None is refused)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list | tuple | np.ndarray):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    value = float(v)
    if not math.isfinite(value):
        raise InputError("trial file", f"value {v!r} is not finite")
    return repr(int(value)) if value.is_integer() and abs(value) < 1e15 else repr(value)


def trial_file_text(values: dict, sources: dict, name: str, description: str, header: str) -> str:
    """A trial file of the bundled shape: ``values`` and ``sources`` by dotted path (None skipped)."""
    sections: dict[str, list[str]] = {}
    top = []
    for k, v in values.items():
        if v is None:  # an optional field left unset: TOML has no null
            continue
        head, _, rest = k.rpartition(".")
        line = f"{rest} = {{ value = {toml_value(v)}, source = {toml_value(sources.get(k, ''))} }}"
        (sections.setdefault(head, []) if head else top).append(line)
    out = [f"# {header}", "", *top, "", "[meta]", f"name = {toml_value(name)}",
           f"description = {toml_value(description)}"]
    for head, lines in sections.items():
        out += ["", f"[{head}]", *lines]
    return "\n".join(out) + "\n"


TEMPLATE_PREFIX = "template "  # how write_trial_file marks a value carried over from its template trial
BORROWED_DIRECTION = "direction borrowed from template"  # a measured speed along the template's direction


def is_borrowed(source: str) -> bool:
    return source.startswith(TEMPLATE_PREFIX) or BORROWED_DIRECTION in source


def trial_name(number: int) -> str:
    return f"trial-{number:02d}"


def _folder() -> Path:
    return Path(str(resources.files("backhand.presets") / "data" / "trials"))


def load_trial(number: int | str, *, with_motion: bool = True) -> Trial:
    """A bundled trial by number (1, 8, 24, 31, 36, 56) or name (``"trial-36"``)."""
    text = str(number).strip().lower().removeprefix("trial-").removeprefix("trial")
    try:
        n = int(text)
    except ValueError:
        n = -1
    if n not in TRIAL_NUMBERS:
        raise InputError("trial", f"unknown trial {number!r}",
                         f"choose one of {', '.join(str(t) for t in TRIAL_NUMBERS)}")
    p = presets.load("trials", trial_name(n), SCHEMA)
    if int(p.values["trial.number"]) != n:
        raise InputError("trial.number", f"file {trial_name(n)} holds trial {p.values['trial.number']:g}")
    return _trial(p, _folder() / f"{trial_name(n)}-motion.csv", with_motion, bundled=True)


def load_trial_file(path: str | Path, *, with_motion: bool = True) -> Trial:
    """A user's own trial: a TOML file of the bundled ``trial-NN.toml`` shape whose ``[motion] file``
    names the joint-angle CSV (backhand.motion.csvfile format), relative to the TOML file."""
    path = Path(path)
    if path.suffix != ".toml":
        raise InputError("--trial-file", f"{str(path)!r} is not a .toml file", "give a trial file like trial-36.toml")
    p = presets.load("trials", path, SCHEMA)
    motion = p.values.get("motion.file")
    if not isinstance(motion, str) or not motion:
        raise InputError("motion.file", f"{path.name} names no motion file",
                         'add [motion] file = "my-motion.csv" (relative to the trial file)')
    motion_path = (path.parent / motion).resolve()
    if with_motion and not motion_path.is_file():
        raise InputError("motion.file", f"{motion_path} does not exist", "give the CSV's path relative to the TOML")
    subject = p.values.get("subject.file")
    subject_path = None
    if subject:
        subject_path = (path.parent / str(subject)).resolve()
        if not subject_path.is_file():
            raise InputError("subject.file", f"{subject_path} does not exist",
                             "give the subject file's path relative to the trial file, or remove [subject]")
    return _trial(p, motion_path, with_motion, file=path.resolve(), subject_file=subject_path)


def _trial(p: presets.Preset, motion_path: Path, with_motion: bool, *, bundled: bool = False, file: Path | None = None,
           subject_file: Path | None = None) -> Trial:
    v = p.values

    def vec(path):
        return np.array(v[path], dtype=float)

    grip = GripParameters(**{k: float(x) for k, x in p.section("grip").items()})
    return Trial(
        number=int(v["trial.number"]), name=p.name, description=p.description, reconstructed=bool(v["reconstructed"]),
        racket=v["trial.racket"], string_tension_lbs=v["trial.string_tension_lbs"],
        groundstroke=v["trial.groundstroke"], impact_point=v["trial.impact_point"],
        impact_location_code=int(v["trial.impact_location_code"]),
        ball_inbound_velocity_m_s=vec("impact.ball_inbound_velocity_m_s"),
        relative_velocity_m_s=vec("impact.relative_velocity_m_s"),
        racket_velocity_m_s=vec("impact.racket_velocity_m_s"),
        racket_angles_deg=vec("impact.racket_angles_deg"), ball_position_m=vec("impact.ball_position_m"),
        ball_outbound_velocity_m_s=vec("performance.ball_outbound_velocity_m_s"),
        contact_time_ms=v["performance.contact_time_ms"], grip=grip,
        racket_in_hand_orientation_rad=vec("racket_in_hand.orientation_rad"),
        racket_in_hand_handle_velocity_m_s=vec("racket_in_hand.handle_velocity_m_s"),
        racket_in_hand_angle_rates_rad_s=vec("racket_in_hand.angle_rates_rad_s"),
        face_tilt_deg=v["reconstruction.face_tilt_deg"], face_yaw_deg=v["reconstruction.face_yaw_deg"],
        wrist_flexion_after_impact_deg=v["reconstruction.wrist_flexion_after_impact_deg"],
        motion_path=motion_path, sources=dict(p.sources), preset=p, bundled=bundled, file=file,
        subject_file=subject_file, capture_warnings=tuple(str(w) for w in v.get("capture.warnings") or ()),
        _with_motion=with_motion,
    )


def face_angles_from_table(racket_angles_deg) -> tuple[float, float]:
    """Our reading of Table 6.3's racket angles as (face tilt, face yaw) in degrees: the face opens
    by minus the y angle, and turns about the vertical by the z angle plus 90 deg (docs/trials.md)."""
    _, y, z = (float(a) for a in racket_angles_deg)
    return -y, z + 90.0


def trial_targets(trial: Trial):
    """What the reconstruction must meet at impact, from a trial's file."""
    from backhand.trials.reconstruct import GRIP_ORIENTATION_RAD, ImpactTargets

    if not np.allclose(trial.racket_in_hand_orientation_rad, GRIP_ORIENTATION_RAD):
        raise InputError("racket_in_hand.orientation_rad", "the reconstruction uses the listing's grip frame",
                         f"set it to {list(GRIP_ORIENTATION_RAD)}")
    return ImpactTargets(
        racket=trial.racket, impact_point=trial.impact_point,
        racket_velocity_m_s=tuple(trial.racket_velocity_m_s),
        face_tilt_rad=math.radians(trial.face_tilt_deg), face_yaw_rad=math.radians(trial.face_yaw_deg),
        groundstroke=trial.groundstroke, ball_position_m=tuple(trial.ball_position_m),
        wrist_flexion_after_impact_rad=math.radians(trial.wrist_flexion_after_impact_deg),
        in_hand_handle_velocity_m_s=tuple(float(v) for v in trial.racket_in_hand_handle_velocity_m_s),
        in_hand_angle_rates_rad_s=tuple(float(v) for v in trial.racket_in_hand_angle_rates_rad_s),
    )
