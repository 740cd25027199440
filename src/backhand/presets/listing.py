"""The one table of the Autolev listing's names (Glynn 2007, Appendix 1).

The package names everything by its role; the listing's symbols live only here, so that code and
listing can be read side by side (docs/listing-input.md and docs/backhand.md show these tables,
and a test checks them against this module)."""

from __future__ import annotations

from backhand.components.face import POINT_NAMES

# Prescribed chain: parameter path -> listing INPUT symbol.
CHAIN = {
    "chain.thorax_mass_kg": "MA", "chain.upper_arm_mass_kg": "MB", "chain.forearm_mass_kg": "MC",
    "chain.hand_mass_kg": "MD",
    **{f"chain.{body}_inertia_{i}_kg_m2": f"I{letter}{i}" for body, letter in
       (("thorax", "A"), ("upper_arm", "B"), ("forearm", "C"), ("hand", "D")) for i in (1, 2, 3)},
    "chain.thorax_to_shoulder_m": "L2", "chain.shoulder_to_upper_arm_com_m": "L3", "chain.upper_arm_length_m": "L4",
    "chain.elbow_to_forearm_com_m": "L6", "chain.forearm_length_m": "L7", "chain.wrist_to_hand_com_m": "L9",
    "chain.hand_com_offset_m": "L35", "chain.gravity_m_s2": "G",
}
# Grip geometry and instrument.
GRIP = {"grip.radius_m": "L10", "grip.hypothenar_offset_2_m": "L11", "grip.hypothenar_offset_3_m": "L12",
        "grip.half_eminence_spacing_m": "L14", "grip.natural_length_m": "L9H0..L20T0",
        "grip.hypothenar_stiffness_n_m": "KH", "grip.thenar_stiffness_n_m": "KT",
        "grip.hypothenar_damping_ns_m2": "CH", "grip.thenar_damping_ns_m2": "CT",
        "grip.torsion_stiffness_nm_rad": "KTORE", "grip.torsion_damping_nms_rad": "CTORE",
        "grip.hypothenar_preload_n": "RH0", "grip.thenar_preload_n": "RT0",
        "instrument.accelerometer_from_pin_m": "L34"}
WOBBLING = {**{f"wobbling.upper_arm.{k}": v for k, v in (("mass_kg", "MWB"), ("inertia_1_kgm2", "IWB1"),
                                                          ("inertia_2_kgm2", "IWB2"), ("inertia_3_kgm2", "IWB3"),
                                                          ("com_from_proximal_m", "L5"), ("stiffness_n_m3", "KB"),
                                                          ("damping_ns_m", "CB"))},
            **{f"wobbling.forearm.{k}": v for k, v in (("mass_kg", "MWC"), ("inertia_1_kgm2", "IWC1"),
                                                        ("inertia_2_kgm2", "IWC2"), ("inertia_3_kgm2", "IWC3"),
                                                        ("com_from_proximal_m", "L8"), ("stiffness_n_m3", "KC"),
                                                        ("damping_ns_m", "CC"))}}
# Stringbed points: role name -> listing point.
STRINGBED_POINTS = {name: f"P{n}" for n, name in sorted(POINT_NAMES.items())}
# Joint loads: output column -> listing variable.
JOINT_LOADS = {
    "elbow_force_x_n": "FEX", "elbow_force_y_n": "FEY", "elbow_force_z_n": "FEZ", "elbow_force_n": "FE",
    "wrist_force_x_n": "FWX", "wrist_force_y_n": "FWY", "wrist_force_z_n": "FWZ", "wrist_force_n": "FW",
    "shoulder_torque_external_rotation_nm": "TORB1", "shoulder_torque_horizontal_adduction_nm": "TORB2",
    "shoulder_torque_flexion_nm": "TORB3",
    "elbow_torque_supination_nm": "TORC1", "elbow_torque_adduction_nm": "TORC2", "elbow_torque_flexion_nm": "TORC3",
    "wrist_torque_ulnar_deviation_nm": "TORD2", "wrist_torque_flexion_nm": "TORD3",
}
ALL = {**CHAIN, **GRIP, **WOBBLING, **{f"stringbed point {k}": v for k, v in STRINGBED_POINTS.items()},
       **JOINT_LOADS}
