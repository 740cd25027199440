"""Body composition and the fixed and wobbling components (4.4.3, 4.4.4; Tables 4.4-4.6)."""

import math

import pytest

from backhand.errors import InputError
from backhand.player.composition import (
    CADAVER_SEGMENTS,
    body_composition,
    body_density_balady,
    body_density_withers,
    body_fat,
    fixed_mass_fraction,
    load_skinfolds,
    siri_body_fat_percent,
    split_segment,
)
from backhand.player.inertia import SegmentInertia


@pytest.fixture(scope="module")
def composition():
    return body_composition()


def test_skinfolds_give_the_thesis_body_fat():
    skinfolds = load_skinfolds()
    assert skinfolds.sum_mm == pytest.approx(55.5)  # Table 4.4 total
    assert skinfolds.sites_mm["abdomen"] == pytest.approx(12.0)
    fat = body_fat(skinfolds)
    assert fat["body_density_balady_g_cm3"] == pytest.approx(1.083210473, abs=1e-9)  # 4.4.3 (1)
    assert fat["body_density_withers_g_cm3"] == pytest.approx(1.0766, abs=1e-12)  # (2)
    assert fat["body_density_g_cm3"] == pytest.approx(1.0799, abs=5e-5)
    assert round(fat["body_fat_percent"], 1) == 8.4


def test_density_equations_and_siri():
    assert body_density_balady(0.0, 0.0) == 1.112
    assert body_density_withers(100.0) == pytest.approx(1.0588)
    # Siri: the density of fat-free tissue is 1.1 g/cm3 and of fat 0.9 g/cm3.
    assert siri_body_fat_percent(1.1) == pytest.approx(0.0, abs=1e-12)
    assert siri_body_fat_percent(0.9) == pytest.approx(100.0, abs=1e-12)


def test_scaling_of_the_cadaver_fractions_follows_4_4_3():
    upper = fixed_mass_fraction(CADAVER_SEGMENTS["upper_arm"], 8.4)
    assert upper["fat_ratio"] == pytest.approx(1.0876, abs=1e-4)
    assert upper["new_fat_mass_kg"] == pytest.approx(0.142, abs=1e-3)  # 0.1426 printed as 0.142
    assert upper["new_segment_mass_kg"] == pytest.approx(1.115, abs=1e-3)
    assert 100 * upper["fixed_fraction"] == pytest.approx(19.55, abs=0.01)
    fore = fixed_mass_fraction(CADAVER_SEGMENTS["forearm"], 8.4)
    assert fore["fat_free_mass_kg"] == pytest.approx(0.583)  # the thesis's line prints 0.973 (a slip)
    assert fore["new_segment_mass_kg"] == pytest.approx(0.627, abs=5e-4)
    assert 100 * fore["fixed_fraction"] == pytest.approx(19.46, abs=0.01)


# Table 4.2's segments on the geometric model's upper arm (COM moved back by 289/338), and
# the Table 4.5-4.6 values they should give; tolerances are the tables' rounding.
THESIS_SEGMENTS = {
    "upper_arm": (SegmentInertia(2.181, 0.289, 0.147 * 289 / 338, (0.01694, 0.01694, 0.00258)), 0.1955),
    "forearm": (SegmentInertia(1.517, 0.296, 0.124, (0.01009, 0.01017, 0.00121)), 0.1946),
}
HALF_LAST_DIGIT = 5e-4 + 1e-12  # the tables' three decimals
TABLE_4_6 = {  # m_f, I_fx, I_wx, x_f, x_w, r
    "upper_arm": (0.426, 0.0030, 0.0140, 0.1450, 0.1210, 0.0196),
    "forearm": (0.295, 0.0020, 0.0080, 0.1480, 0.1180, 0.0156),
}


@pytest.mark.parametrize("name", ["upper_arm", "forearm"])
def test_equations_4_1_to_4_5_reproduce_table_4_6_from_the_thesis_inputs(name):
    segment, fraction = THESIS_SEGMENTS[name]
    split = split_segment(segment, fraction, CADAVER_SEGMENTS[name].bone_density_kg_m3)
    m_f, i_fx, i_wx, x_f, x_w, r = TABLE_4_6[name]
    assert split.fixed_mass_kg == pytest.approx(m_f, abs=HALF_LAST_DIGIT)
    assert split.fixed_com_m == pytest.approx(x_f, abs=HALF_LAST_DIGIT)
    assert split.wobbling_com_m == pytest.approx(x_w, abs=HALF_LAST_DIGIT)
    assert split.fixed_radius_m == pytest.approx(r, abs=5e-5)
    # The tables print these to one significant figure; allow the rounding step.
    assert split.fixed_inertia_kgm2[0] == pytest.approx(i_fx, abs=2e-4)
    assert split.wobbling_inertia_kgm2[0] == pytest.approx(i_wx, abs=5e-4)


def _bookkeeping_closes(segment: SegmentInertia, split) -> None:
    m, x = segment.mass_kg, segment.com_from_proximal_m
    m_f, m_w, x_f, x_w = split.fixed_mass_kg, split.wobbling_mass_kg, split.fixed_com_m, split.wobbling_com_m
    assert split.fixed_mass_kg + split.wobbling_mass_kg == pytest.approx(m, rel=1e-12)
    assert split.fixed_mass_kg * split.fixed_com_m + split.wobbling_mass_kg * split.wobbling_com_m == \
        pytest.approx(m * x, rel=1e-12)
    for axis in (0, 1):
        total = (split.fixed_inertia_kgm2[axis] + m_f * (x_f - x) ** 2
                 + split.wobbling_inertia_kgm2[axis] + m_w * (x_w - x) ** 2)
        assert total == pytest.approx(segment.inertia_kgm2[axis], rel=1e-12)
    assert split.fixed_inertia_kgm2[2] + split.wobbling_inertia_kgm2[2] == pytest.approx(
        segment.inertia_kgm2[2], rel=1e-12)


@pytest.mark.parametrize("name", ["upper_arm", "forearm"])
def test_parallel_axis_bookkeeping_closes(name):
    segment, fraction = THESIS_SEGMENTS[name]
    density = CADAVER_SEGMENTS[name].bone_density_kg_m3
    split = split_segment(segment, fraction, density)
    _bookkeeping_closes(segment, split)
    # the bone is a uniform cylinder of the given density filling the segment's length
    volume = math.pi * split.fixed_radius_m**2 * segment.length_m
    assert volume * density == pytest.approx(split.fixed_mass_kg, rel=1e-12)


def test_subject_split_closes_and_is_close_to_table_4_5(composition):
    from backhand.player.inertia import segment_inertia

    segments = segment_inertia()
    for name, key in (("upper_arm", "yeadon_upper_arm"), ("forearm", "forearm")):
        result = composition[name]
        segment = segments[key]
        split = split_segment(segment, result["scaling"]["fixed_fraction"],
                              CADAVER_SEGMENTS[name].bone_density_kg_m3)
        _bookkeeping_closes(segment, split)
        assert result["fixed_mass_kg"] == pytest.approx(split.fixed_mass_kg)
    assert composition["upper_arm"]["fixed_mass_kg"] == pytest.approx(0.426, rel=0.02)
    assert composition["upper_arm"]["wobbling_mass_kg"] == pytest.approx(1.755, rel=0.02)
    assert composition["forearm"]["fixed_mass_kg"] == pytest.approx(0.295, rel=0.02)
    # Table 4.5's forearm m_w (1.237) does not add up with Table 4.2's mass: 1.517 - 0.295 = 1.222.
    assert composition["forearm"]["wobbling_mass_kg"] == pytest.approx(1.517 - 0.295, rel=0.02)
    assert composition["forearm"]["fixed_radius_m"] == pytest.approx(0.0156, abs=2e-4)
    assert composition["upper_arm"]["fixed_radius_m"] == pytest.approx(0.0196, abs=2e-4)


def test_split_rejects_an_impossible_bone():
    segment = SegmentInertia(1.0, 0.3, 0.15, (0.001, 0.001, 0.0005))
    with pytest.raises(InputError):
        split_segment(segment, 0.9, 1300.0, "forearm")
    with pytest.raises(InputError) as caught:
        split_segment(segment, 1.2, 1300.0, "forearm")
    assert caught.value.field == "forearm.fixed_fraction"


def test_bad_skinfold_files(skinfold_table, write_toml):
    bad = dict(skinfold_table, skinfolds=dict(skinfold_table["skinfolds"]))
    del bad["skinfolds"]["thigh"]
    with pytest.raises(InputError) as caught:
        load_skinfolds(write_toml(bad, "missing.toml"))
    assert caught.value.field == "skinfolds.thigh"

    bad = dict(skinfold_table, skinfolds=dict(skinfold_table["skinfolds"], chest={"value": [8.5, -8.5]}))
    with pytest.raises(InputError) as caught:
        load_skinfolds(write_toml(bad, "negative.toml"))
    assert caught.value.field == "skinfolds.chest"

    with pytest.raises(InputError) as caught:
        load_skinfolds(write_toml(dict(skinfold_table, units="in"), "units.toml"))
    assert caught.value.field == "units"

    spread = dict(skinfold_table, skinfolds=dict(skinfold_table["skinfolds"], thigh={"value": [9.0, 5.0]}))
    with pytest.warns(UserWarning, match="retest"):
        assert load_skinfolds(write_toml(spread, "spread.toml")).sites_mm["thigh"] == pytest.approx(7.0)
