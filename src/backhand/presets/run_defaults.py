"""The full backhand's own parameters (chain, grip geometry, wobbling masses, instrument, options):
their specs, and the bundled defaults ``presets/defaults/backhand.toml`` (the listing's INPUT block,
Table 4.3 and the model options). Racket, ball and trial parameters have their own presets."""

from __future__ import annotations

from functools import lru_cache

from backhand.presets import load
from backhand.presets.parameter_set import ParameterSet
from backhand.presets.players import GRIP_FORCE_N, ONSET_MS, PLAYER_LEVEL_CHOICES, RISE_MS
from backhand.presets.spec import Schema, Spec

SEGMENTS = ("upper_arm", "forearm")

# Ranges: an adult arm and torso with generous margins (de Leva 1996 segment masses; the bundled
# subject's 2.2 kg upper arm), so that a slip of units is refused rather than simulated.
_KG, _M, _MOI = Spec("positive", "kg", maximum=200.0), Spec("positive", "m", maximum=2.0), Spec(
    "positive", "kg m^2", maximum=50.0)
_CHAIN = {f"chain.{name}": spec for name, spec in {
    **{f"{b}_mass_kg": _KG for b in ("thorax", "upper_arm", "forearm", "hand")},
    **{f"{b}_inertia_{i}_kg_m2": _MOI for b in ("thorax", "upper_arm", "forearm", "hand") for i in (1, 2, 3)},
    **{n: _M for n in ("thorax_to_shoulder_m", "shoulder_to_upper_arm_com_m", "upper_arm_length_m",
                       "elbow_to_forearm_com_m", "forearm_length_m", "wrist_to_hand_com_m")},
    "hand_com_offset_m": Spec("real", "m", minimum=-0.2, maximum=0.2),
    "gravity_m_s2": Spec("nonnegative", "m/s^2", maximum=30.0),
}.items()}
# Grip: Table 4.7's stiffnesses are 1e4-1e5 N/m; the geometry is a hand around a handle.
_GRIP = {
    "grip.radius_m": Spec("positive", "m", maximum=0.1),
    "grip.hypothenar_offset_2_m": Spec("real", "m", minimum=-0.2, maximum=0.2),
    "grip.hypothenar_offset_3_m": Spec("real", "m", minimum=-0.2, maximum=0.2),
    "grip.half_eminence_spacing_m": Spec("positive", "m", maximum=0.2),
    "grip.natural_length_m": Spec("positive", "m", maximum=0.1),
    "grip.ramp_s": Spec("positive", "s", maximum=0.05),
    "grip.damping_as_printed": Spec("bool"),
    "grip.hypothenar_stiffness_n_m": Spec("nonnegative", "N/m", maximum=1e8),
    "grip.thenar_stiffness_n_m": Spec("nonnegative", "N/m", maximum=1e8),
    "grip.hypothenar_damping_ns_m2": Spec("nonnegative", "N s/m^2", maximum=1e9),
    "grip.thenar_damping_ns_m2": Spec("nonnegative", "N s/m^2", maximum=1e9),
    "grip.torsion_stiffness_nm_rad": Spec("nonnegative", "N m/rad", maximum=1e5),
    "grip.torsion_damping_nms_rad": Spec("nonnegative", "N m s/rad^2", maximum=1e5),
    "grip.hypothenar_preload_n": Spec("real", "N", minimum=-1e3, maximum=1e3),
    "grip.thenar_preload_n": Spec("real", "N", minimum=-1e3, maximum=1e3),
}
# Wobbling masses: Table 4.6's 1.2-1.8 kg; Table 4.3 and the listing's springs 2e7-3e8 N/m^3.
_WOBBLING = {f"wobbling.{s}.{name}": spec for s in SEGMENTS for name, spec in {
    "mass_kg": Spec("positive", "kg", maximum=20.0),
    **{f"inertia_{i}_kgm2": Spec("positive", "kg m^2", maximum=1.0) for i in (1, 2, 3)},
    "com_from_proximal_m": Spec("positive", "m", maximum=1.0),
    "stiffness_n_m3": Spec("positive", "N/m^3", maximum=1e12),
    "damping_ns_m": Spec("nonnegative", "N s/m", maximum=1e5),
}.items()}
_OPTIONS = {
    "options.grip_torque_ramp": Spec("choice", choices=("linear", "quintic")),
    "options.forearm_tissue_anchor": Spec("choice", choices=("upper_arm", "forearm")),
    "options.contact_couple_on_head": Spec("bool"),
    "options.wobbling_springs": Spec("choice", choices=("table-4.3", "listing")),
    "options.joint_load_method": Spec("choice", choices=("kane", "newton-euler")),
    "options.body": Spec("choice", choices=("listing", "subject")),
    "options.racket": Spec("bool"),
    "options.ball": Spec("bool"),
    "options.gravity": Spec("bool"),
    "options.grip_initial_forces": Spec("bool"),
    "options.formulation": Spec("choice", choices=("lean", "reference")),
}
# The torque-driven distal arm (options.arm = torque-driven; docs/arm.md): per joint, the range of
# motion beyond which the passive torque acts, that torque's size and growth, and a joint damping.
ARM_JOINTS = ("forearm_supination", "wrist_flexion", "wrist_ulnar_deviation")
_ANGLE = Spec("real", "rad", minimum=-3.5, maximum=3.5)
_ARM = {f"arm.{j}.{name}": spec for j in ARM_JOINTS for name, spec in {
    "lower_limit_rad": _ANGLE, "upper_limit_rad": _ANGLE,
    "passive_stiffness_nm": Spec("nonnegative", "N m", maximum=100.0),
    "passive_exponent_per_rad": Spec("positive", "1/rad", maximum=200.0),
    "damping_nms_rad": Spec("nonnegative", "N m s/rad", maximum=10.0),
    # Short-range stiffness per unit isometric torque, and its elastic limit (a few degrees at most).
    "short_range_stiffness_per_rad": Spec("nonnegative", "1/rad", maximum=200.0),
    "short_range_limit_rad": Spec("positive", "rad", maximum=0.5),
}.items()}
_OPTIONS |= {
    "options.arm": Spec("choice", choices=("angle-driven", "torque-driven")),
    "options.torque_driven_joints": Spec("subset", choices=ARM_JOINTS),
    "options.co_contraction": Spec("fraction"),
    "options.reaction_ms": Spec("nonnegative", "ms", maximum=1000.0),
    "options.after_reaction": Spec("choice", choices=("swing-plan", "held")),
    "options.activation_rise_ms": Spec("positive", "ms", maximum=1000.0),
    "options.grip_tightness": Spec("choice", choices=("preparation", "loose", "normal", "tight")),
    "options.tissue_couple": Spec("bool"),
    "options.short_range_stiffness": Spec("bool"),
    "options.player_level": Spec("choice", choices=PLAYER_LEVEL_CHOICES),
    "options.muscles": Spec("bool"),
}
# The preparation for impact: times in ms from impact (onsets at or before it), levels, grip forces.
_PREPARATION = {
    "preparation.co_contraction_baseline": Spec("fraction"),
    "preparation.co_contraction_onset_ms": ONSET_MS,
    "preparation.co_contraction_rise_ms": RISE_MS,
    "preparation.grip_force_n": GRIP_FORCE_N,
    "preparation.grip_force_baseline_n": GRIP_FORCE_N,
    "preparation.grip_onset_ms": ONSET_MS,
    "preparation.grip_rise_ms": RISE_MS,
    "preparation.grip_reference_force_n": GRIP_FORCE_N,
}
SPECS = {**_CHAIN, **_GRIP, **_WOBBLING, "instrument.accelerometer_from_pin_m": Spec("positive", "m", maximum=0.5),
         **_ARM, **_OPTIONS, **_PREPARATION}
# The grip values a trial file holds (Table 4.7); the rest of grip.* is the listing's geometry.
TRIAL_GRIP = ("grip.hypothenar_stiffness_n_m", "grip.thenar_stiffness_n_m", "grip.hypothenar_damping_ns_m2",
              "grip.thenar_damping_ns_m2", "grip.torsion_stiffness_nm_rad", "grip.torsion_damping_nms_rad",
              "grip.hypothenar_preload_n", "grip.thenar_preload_n")
DEFAULTS_SCHEMA = Schema("defaults", {path: spec for path, spec in SPECS.items() if path not in TRIAL_GRIP})
# The listing's wobbling springs (KB, CB; KC, CC), used with options.wobbling_springs = listing.
LISTING_WOBBLING_SPRINGS = {"upper_arm": (0.5e8, 35.0), "forearm": (3.0e8, 60.0)}


@lru_cache(maxsize=1)
def defaults() -> ParameterSet:
    """The bundled defaults, read and validated once per process."""
    return ParameterSet.from_preset("", load("defaults", "backhand", DEFAULTS_SCHEMA), DEFAULTS_SCHEMA)
