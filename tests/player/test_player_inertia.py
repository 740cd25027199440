"""Segment inertia from Yeadon's model (4.3), against yeadon itself and Table 4.2."""

import copy
import dataclasses

import pytest
import yeadon

from backhand.player.inertia import (
    DENSITY_SET,
    SHOULDER_OFFSET_M,
    hollow_cylinder_inertia,
    segment_inertia,
    yeadon_model,
)
from backhand.player.measurements import LAYOUT, load_measurements

# Table 4.2: mass (kg), COM from proximal joint (m), length (m), I lateral, frontal, longitudinal.
TABLE_4_2 = {
    "upper_arm": (2.1810, 0.1470, 0.3380, (0.01694, 0.01694, 0.00258)),
    "forearm": (1.5170, 0.1240, 0.2960, (0.01009, 0.01017, 0.00121)),
    "hand": (0.4010, 0.0500, 0.098, (0.00045, 0.00054, 0.00054)),
}


@pytest.fixture(scope="module")
def thesis_subject():
    return segment_inertia()


def _with_values(body, values):
    return dataclasses.replace(body, values_mm=values)


def _swap_arms(body):
    values = dict(body.values_mm)
    for path in body.values_mm:
        for this, other in (("left_", "right_"), ("right_", "left_")):
            if path.startswith((this + "arm", this + "hand")):
                values[path] = body.values_mm[other + path[len(this):]]
    return _with_values(body, values)


def test_whole_body_and_segments_reproduce_yeadon_for_a_symmetric_subject():
    body = load_measurements()
    symmetric = dict(body.values_mm)
    for path in LAYOUT:
        if path.startswith(("left_arm", "left_hand")):
            symmetric[path] = body.values_mm["right" + path[4:]]
    body = _with_values(body, symmetric)
    ours = yeadon_model(body)
    reference = yeadon.Human(body.yeadon_metres(), symmetric=False, density_set=DENSITY_SET)
    assert ours.whole_body_mass_kg / ours.density_scale == pytest.approx(reference.mass, rel=1e-12)
    upper_arm = ours.right_arm_segment("upper_arm").mass_kg / ours.density_scale
    forearm_and_hand = sum(ours.right_arm_segment(s).mass_kg for s in ("forearm", "hand"))
    forearm_and_hand /= ours.density_scale
    assert upper_arm == pytest.approx(reference.B1.mass, rel=1e-12)
    assert forearm_and_hand == pytest.approx(reference.B2.mass, rel=1e-12)


def test_right_arm_uses_its_own_measurements():
    # yeadon's left-arm code path, fed the right arm's measurements, must give our right arm.
    body = load_measurements()
    ours = yeadon_model(body)
    reference = yeadon.Human(_swap_arms(body).yeadon_metres(), symmetric=False, density_set=DENSITY_SET)
    assert ours.right_arm_segment("upper_arm").mass_kg / ours.density_scale == pytest.approx(
        reference.A1.mass, rel=1e-12)
    assert ours.right_arm_segment("upper_arm").mass_kg != pytest.approx(
        reference.B1.mass * ours.density_scale, rel=1e-3)  # the left arm is a different arm


def test_density_scaling_hits_the_measured_mass_and_leaves_yeadon_untouched():
    before = copy.deepcopy(yeadon.Human.segmental_densities)
    for weight in (None, 650.0, 900.0):
        result = segment_inertia(weight_n=weight)
        expected = (740.7 if weight is None else weight) / 9.81
        assert result["whole_body_model_mass_kg"] == pytest.approx(expected, rel=1e-12)
        assert result["body_mass_kg"] == pytest.approx(expected, rel=1e-12)
        # one factor for every segment: Chandler's densities times the scale
        chandler = yeadon.Human.segmental_densities["Chandler"]
        for segment, density in result["densities_kg_m3"].items():
            assert density == pytest.approx(chandler[segment] * result["density_scale"], rel=1e-12)
    assert yeadon.Human.segmental_densities == before


def test_masses_lengths_and_forearm_inertia_close_to_table_4_2(thesis_subject):
    for name in ("upper_arm", "forearm"):
        mass, com, length, moments = TABLE_4_2[name]
        segment = thesis_subject[name]
        assert segment.mass_kg == pytest.approx(mass, rel=0.02)
        assert segment.length_m == pytest.approx(length, abs=1e-9)
    forearm = thesis_subject["forearm"]
    assert forearm.com_from_proximal_m == pytest.approx(TABLE_4_2["forearm"][1], abs=0.002)
    assert forearm.inertia_kgm2 == pytest.approx(TABLE_4_2["forearm"][3], rel=0.02)
    assert thesis_subject["upper_arm"].inertia_kgm2[2] == pytest.approx(0.00258, rel=0.02)
    # Known difference (docs/player.md): our upper arm's transverse moment is ~12 % lower.
    assert thesis_subject["upper_arm"].inertia_kgm2[0] == pytest.approx(0.01694, rel=0.15)


def test_upper_arm_offset_moves_the_centre_of_mass_in_proportion(thesis_subject):
    model, adjusted = thesis_subject["yeadon_upper_arm"], thesis_subject["upper_arm"]
    assert adjusted.length_m == pytest.approx(model.length_m + SHOULDER_OFFSET_M)
    assert adjusted.com_from_proximal_m / adjusted.length_m == pytest.approx(
        model.com_from_proximal_m / model.length_m)
    assert adjusted.inertia_kgm2 == model.inertia_kgm2


def test_hollow_cylinder_limits():
    m, r, h = 2.0, 0.05, 0.3
    assert hollow_cylinder_inertia(m, 0.0, r, h) == pytest.approx((m * r**2 / 2, m * (3 * r**2 + h**2) / 12))
    thin = hollow_cylinder_inertia(m, r * (1 - 1e-9), r, h)
    assert thin == pytest.approx((m * r**2, m * (6 * r**2 + h**2) / 12))


def test_gripping_hand_geometry_reproduces_table_4_2_per_unit_mass(thesis_subject):
    hand = thesis_subject["hand"]
    grip = thesis_subject["grip"]
    assert grip["length_m"] == pytest.approx(0.098, abs=1e-9)  # Table 4.2 "depth"
    assert hand.com_from_proximal_m == pytest.approx(0.050, abs=0.003)
    # Table 4.2's hand mass in our cylinder gives Table 4.2's moments (the mass itself differs).
    scaled = [i * 0.401 / hand.mass_kg for i in hand.inertia_kgm2]
    assert scaled == pytest.approx(TABLE_4_2["hand"][3], rel=0.07)
    assert hand.mass_kg == pytest.approx(thesis_subject["hand_anatomical"].mass_kg)


def test_torso_matches_the_listing_thorax_body(thesis_subject):
    torso = thesis_subject["torso"]
    assert torso.mass_kg == pytest.approx(31.884, rel=0.01)  # listing MA
    # listing IA3, IA2, IA1: lateral, frontal, longitudinal
    assert torso.inertia_kgm2 == pytest.approx((1.104, 1.226, 0.321), rel=0.04)
