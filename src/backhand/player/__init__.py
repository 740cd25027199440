"""The player: segment inertia, wobbling masses and strength of the tennis player (thesis 4.3-4.6).

- :mod:`.measurements`: the 95 anthropometric measurements (Appendix 5), read and checked.
- :mod:`.inertia`: Yeadon's geometric model, mass-matched densities, Table 4.2.
- :mod:`.composition`: skinfolds to body fat; fixed and wobbling masses, Tables 4.4-4.6.
- :mod:`.soft_tissue`: wobbling-mass spring stiffness and damping from marker vibration.
- :mod:`.strength`: the nine-parameter maximum voluntary torque function, its fit, and the
  check of simulated net joint torques against it.

:func:`subject_parameters` gathers what the simulation model needs.
"""

from __future__ import annotations

from pathlib import Path

from backhand.player.composition import body_composition, load_skinfolds
from backhand.player.inertia import GripGeometry, SegmentInertia, segment_inertia
from backhand.player.measurements import Anthropometry, load_measurements
from backhand.player.strength import (
    TorqueParameters,
    fit_torque_parameters,
    load_strength,
    max_voluntary_torque,
    torque_limit_violations,
    torque_parameters,
)

__all__ = [
    "Anthropometry", "GripGeometry", "SegmentInertia", "TorqueParameters", "body_composition",
    "fit_torque_parameters", "load_measurements", "load_skinfolds", "load_strength",
    "max_voluntary_torque", "segment_inertia", "subject_parameters", "torque_limit_violations",
    "torque_parameters",
]


def subject_parameters(measurements: str | Path | Anthropometry | None = None,
                       skinfolds: str | Path | None = None, weight_n: float | None = None,
                       grip: GripGeometry | None = None) -> dict:
    """Inertia parameters of the player's bodies for the simulation (SI units throughout).

    ``measurements`` and ``skinfolds`` are bundled preset names or file paths (default: the
    thesis subject). Distances are from the segment's proximal joint along its long axis;
    inertias are principal moments about the body's own centre of mass, ordered
    (lateral, frontal, longitudinal) as in Table 4.2.

    Keys:

    - ``body_mass_kg``, ``body_fat_percent``
    - ``torso``: ``mass_kg``, ``inertia_kgm2``, ``length_m`` (hip to base of neck),
      ``com_from_hip_m``, ``com_to_right_shoulder_m`` (lateral, frontal, vertical vector)
    - ``upper_arm`` and ``forearm``: ``length_m`` (joint to joint), ``mass_kg``, ``com_m``
      (whole segment), ``fixed_mass_kg``, ``fixed_com_m``, ``fixed_inertia_kgm2``,
      ``fixed_radius_m`` (the bone), ``wobbling_mass_kg``, ``wobbling_com_m``,
      ``wobbling_inertia_kgm2`` (the soft tissue)
    - ``hand`` (gripping the racket): ``mass_kg``, ``com_m`` (wrist to the handle axis),
      ``inertia_kgm2`` (first value about the handle axis), ``grip_inner_radius_m``,
      ``grip_outer_radius_m``, ``grip_length_m``

    The upper arm is lengthened by the motion-capture shoulder offset (4.3.3); its fixed and
    wobbling centres of mass, split on the geometric model's segment (Table 4.6), are moved
    in the same ratio as the segment's centre of mass (the thesis's listing leaves them where
    Table 4.6 has them, L3 = 0.145 and L5 = 0.121 with L4 = 0.347; see docs/player.md).
    """
    body = measurements if isinstance(measurements, Anthropometry) else load_measurements(measurements)
    segments = segment_inertia(body, weight_n=weight_n, grip=grip)
    composition = body_composition(load_skinfolds(skinfolds), segments)

    def limb(name: str, segment: SegmentInertia, stretch: float) -> dict:
        split = composition[name]
        return {
            "length_m": segment.length_m, "mass_kg": segment.mass_kg, "com_m": segment.com_from_proximal_m,
            "fixed_mass_kg": split["fixed_mass_kg"], "fixed_com_m": split["fixed_com_m"] * stretch,
            "fixed_inertia_kgm2": split["fixed_inertia_kgm2"], "fixed_radius_m": split["fixed_radius_m"],
            "wobbling_mass_kg": split["wobbling_mass_kg"],
            "wobbling_com_m": split["wobbling_com_m"] * stretch,
            "wobbling_inertia_kgm2": split["wobbling_inertia_kgm2"],
        }

    upper_arm = segments["upper_arm"]
    stretch = upper_arm.length_m / segments["yeadon_upper_arm"].length_m
    hand, grip_geometry, torso = segments["hand"], segments["grip"], segments["torso"]
    return {
        "body_mass_kg": segments["body_mass_kg"],
        "body_fat_percent": composition["body_fat_percent"],
        "torso": {
            "mass_kg": torso.mass_kg, "inertia_kgm2": list(torso.inertia_kgm2), "length_m": torso.length_m,
            "com_from_hip_m": torso.com_from_proximal_m,
            "com_to_right_shoulder_m": segments["torso_com_to_shoulder_m"],
        },
        "upper_arm": limb("upper_arm", upper_arm, stretch),
        "forearm": limb("forearm", segments["forearm"], 1.0),
        "hand": {
            "mass_kg": hand.mass_kg, "com_m": hand.com_from_proximal_m,
            "inertia_kgm2": list(hand.inertia_kgm2),
            "grip_inner_radius_m": grip_geometry["handle_radius_m"],
            "grip_outer_radius_m": grip_geometry["outer_radius_m"],
            "grip_length_m": grip_geometry["length_m"],
        },
    }
