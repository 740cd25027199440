"""The strength check's sign mapping (chain axes -> section 3.4.2's anatomical positives), on
hand-built torques whose expected strength limits are computed from Tables 4.10-4.12 directly."""

import numpy as np
import pytest

from backhand.loads.strength_check import AXES, strength_capacity, strength_check
from backhand.player.strength import load_strength, max_voluntary_torque

STRENGTH = load_strength()
TIME = np.linspace(0.0, 0.01, 5)
ANGLES = sorted({a.angle for a in AXES})
TORQUES = sorted({a.torque for a in AXES})


def _check(angle_name, angle, rate, torque_name, torque):
    angles = {n: np.zeros_like(TIME) for n in ANGLES}
    rates = {n: np.zeros_like(TIME) for n in ANGLES}
    loads = {n: np.zeros_like(TIME) for n in TORQUES}
    angles[angle_name] = np.full_like(TIME, angle)
    rates[angle_name] = np.full_like(TIME, rate)
    loads[torque_name] = torque * np.array([0.2, 0.6, 1.0, 0.6, 0.2])  # peak at the middle sample
    entries, warnings = strength_check(TIME, angles, rates, loads)
    return {(e["joint"], e["movement"]): e for e in entries}, warnings


@pytest.mark.parametrize(
    ("angle_name", "torque_name", "chain_torque", "joint", "movement", "thesis_angle_sign", "concentric_sign"),
    [
        # positive chain flexion torque: elbow flexion, at the chain's flexion angle
        ("elbow_flexion", "elbow_torque_flexion_nm", 30.0, "elbow", "flexion", 1.0, 1.0),
        ("elbow_flexion", "elbow_torque_flexion_nm", -30.0, "elbow", "extension", 1.0, -1.0),
        # positive supination torque: supination strength at the PRONATION angle (minus the chain's)
        ("forearm_supination", "elbow_torque_supination_nm", 10.0, "elbow", "supination", -1.0, 1.0),
        ("forearm_supination", "elbow_torque_supination_nm", -10.0, "elbow", "pronation", -1.0, -1.0),
        ("wrist_flexion", "wrist_torque_flexion_nm", 20.0, "wrist", "flexion", 1.0, 1.0),
        ("wrist_flexion", "wrist_torque_flexion_nm", -20.0, "wrist", "extension", 1.0, -1.0),
        # positive ulnar torque: ulnar-deviation strength at the RADIAL deviation angle
        ("wrist_ulnar_deviation", "wrist_torque_ulnar_deviation_nm", 20.0, "wrist", "ulnar_deviation", -1.0, 1.0),
        ("wrist_ulnar_deviation", "wrist_torque_ulnar_deviation_nm", -20.0, "wrist", "radial_deviation", -1.0, -1.0),
    ],
)
def test_a_pure_torque_is_compared_with_the_matching_movement_at_the_matching_angle(
        angle_name, torque_name, chain_torque, joint, movement, thesis_angle_sign, concentric_sign):
    p = STRENGTH[joint][movement]
    # the joint angle in 3.4.2's sense, a little off the optimum; the chain's angle from the mapping
    thesis_angle = p.theta_opt_rad - 0.3
    chain_angle, chain_rate = thesis_angle_sign * thesis_angle, 2.0
    entries, warnings = _check(angle_name, chain_angle, chain_rate, torque_name, chain_torque)
    # the velocity is positive when the chain moves in `movement`'s sense
    movement_velocity = concentric_sign * chain_rate
    expected = abs(chain_torque) / float(max_voluntary_torque(p, thesis_angle, movement_velocity))
    got = entries[(joint, movement)]
    assert got["peak_ratio"] == pytest.approx(expected, rel=1e-12)
    assert got["time_ms"] == pytest.approx(5.0)
    assert got["angle_rad"] == pytest.approx(thesis_angle)
    assert got["velocity_rad_s"] == pytest.approx(movement_velocity)
    assert got["exceeds"] == (expected > 1)
    # every other movement of every joint sees no torque
    others = [e for key, e in entries.items() if key != (joint, movement)]
    assert all(e["peak_ratio"] == 0.0 and e["time_ms"] is None for e in others)
    assert not warnings


def test_pronation_is_weaker_at_full_supination_than_at_its_optimum():
    """A physical check of the angle sign: the chain's forearm_supination = -theta_opt(pronation)
    is the pronation optimum (Table 4.11, 1.22 rad), so the same torque gives a lower ratio there
    than at the chain's +1.22 rad, i.e. 2.44 rad away from the optimum."""
    p = STRENGTH["elbow"]["pronation"]
    at_optimum, _ = _check("forearm_supination", -p.theta_opt_rad, 0.0, "elbow_torque_supination_nm", -5.0)
    assert at_optimum[("elbow", "pronation")]["peak_ratio"] == pytest.approx(
        5.0 / float(max_voluntary_torque(p, p.theta_opt_rad, 0.0)), rel=1e-12)
    far, warnings = _check("forearm_supination", +p.theta_opt_rad, 0.0, "elbow_torque_supination_nm", -5.0)
    # 1 - q (2 theta_opt)^2 < 0: no pronation strength at all there -> null ratio, flagged, warned
    assert 1 - p.q_per_rad2 * (2 * p.theta_opt_rad) ** 2 < 0
    assert far[("elbow", "pronation")]["peak_ratio"] is None
    assert far[("elbow", "pronation")]["exceeds"]
    assert warnings and "pronation" in warnings[0]


def test_shoulder_torques_use_the_optimum_angle_whatever_the_chain_angle():
    p = STRENGTH["shoulder"]["external_rotation"]
    for angle in (-2.0, 0.0, 2.0):
        entries, _ = _check("shoulder_external_rotation", angle, 0.0, "shoulder_torque_external_rotation_nm", 12.0)
        got = entries[("shoulder", "external_rotation")]
        assert got["peak_ratio"] == pytest.approx(
            12.0 / float(max_voluntary_torque(p, p.theta_opt_rad, 0.0)), rel=1e-12)
        assert got["angle_rad"] == pytest.approx(p.theta_opt_rad)
        assert got["angle_basis"].startswith("optimum")


def test_eccentric_torque_meets_the_eccentric_strength():
    """A flexion torque while the elbow extends (chain rate < 0) is eccentric flexion: above T0."""
    p = STRENGTH["elbow"]["flexion"]
    entries, _ = _check("elbow_flexion", p.theta_opt_rad, -3.0, "elbow_torque_flexion_nm", p.t0_nm)
    got = entries[("elbow", "flexion")]
    assert got["velocity_rad_s"] == pytest.approx(-3.0)
    assert got["max_torque_nm"] > p.t0_nm * p.a_min
    assert got["peak_ratio"] == pytest.approx(p.t0_nm / float(max_voluntary_torque(p, p.theta_opt_rad, -3.0)))


def test_capacities_computed_beforehand_give_the_same_check_and_are_the_ones_used():
    """A run with a prescribed arm computes the maximum voluntary torques while its racket runs:
    the check must come out the same to the bit, and must read the capacities it is given."""
    rng = np.random.default_rng(3)
    time = np.linspace(0.0, 0.05, 41)
    angles = {n: rng.uniform(-1.0, 1.0, time.size) for n in ANGLES}
    rates = {n: rng.uniform(-8.0, 8.0, time.size) for n in ANGLES}
    loads = {n: rng.uniform(-40.0, 40.0, time.size) for n in TORQUES}
    capacity = strength_capacity(angles, rates, STRENGTH)
    plain = strength_check(time, angles, rates, loads)
    assert strength_check(time, angles, rates, loads, capacity=capacity) == plain
    # a torque-driven run has the prescribed joints' beforehand, the free joints' after its run
    prescribed = strength_capacity(angles, rates, STRENGTH, tuple(a for a in AXES if a.joint != "wrist"))
    assert len(prescribed) == 2 * (len(AXES) - 2)
    assert strength_check(time, angles, rates, loads, capacity=prescribed) == plain
    stronger = {key: 2.0 * value for key, value in capacity.items()}
    doubled, _ = strength_check(time, angles, rates, loads, capacity=stronger)
    ratios = [(a["peak_ratio"], b["peak_ratio"]) for a, b in zip(plain[0], doubled, strict=True) if a["peak_ratio"]]
    assert len(ratios) >= len(AXES)  # (some movements get no torque or none is available: null)
    assert all(b == pytest.approx(a / 2, rel=1e-12) for a, b in ratios)
