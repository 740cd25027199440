"""Reading and checking the 95 anthropometric measurements (Appendix 5)."""

import pytest

from backhand.errors import InputError
from backhand.player.measurements import LAYOUT, load_measurements


def test_bundled_subject_is_appendix_5():
    body = load_measurements()
    assert len(body.values_mm) == 95 == len(set(LAYOUT.values()))
    assert body.weight_n == 740.7 and body.age_years == 22 and body.height_mm == 1860
    assert body.body_mass_kg == pytest.approx(75.5, abs=0.01)  # 4.4.3 quotes 75.5 kg
    # Table 4.6 gives the upper arm as 0.289 m and Table 4.2 the forearm as 0.296 m.
    assert body.mm("right_arm.length.elbow") == 289
    assert body.mm("right_arm.length.wrist") - body.mm("right_arm.length.elbow") == 296
    assert body.yeadon_metres()["Lb2L"] == pytest.approx(0.289)


@pytest.mark.parametrize("path, value, fragment", [
    ("right_arm.perimeter.elbow", -265, "positive"),
    ("right_hand.width.nails", 0, "positive"),
    ("right_arm.length.forearm", 250, "not beyond right_arm.length.elbow"),
    ("torso.length.neck", 500, "not beyond torso.length.shoulder"),
    ("right_hand.width.knuckle", 120, "cannot go with right_hand.perimeter.knuckle"),
    ("left_foot.depth.heel", 200, "cannot go with left_foot.perimeter.heel"),
    ("torso.depth.shoulder", 400, "exceeds the shoulder width"),
    ("head.length.top", "tall", "expected a number"),
])
def test_bad_values_are_named(subject_table, write_toml, path, value, fragment):
    part, kind, level = path.split(".")
    subject_table[part][kind][level] = value
    with pytest.raises(InputError, match=fragment) as caught:
        load_measurements(write_toml(subject_table))
    assert caught.value.field == path


def test_missing_measurement_is_named(subject_table, write_toml):
    del subject_table["right_arm"]["width"]
    with pytest.raises(InputError, match="missing") as caught:
        load_measurements(write_toml(subject_table))
    assert caught.value.field == "right_arm.width.wrist"


def test_unknown_measurement_is_rejected(subject_table, write_toml):
    subject_table["right_arm"]["length"]["midarm"] = 150
    with pytest.raises(InputError) as caught:
        load_measurements(write_toml(subject_table))
    assert caught.value.field == "right_arm.length.midarm"


def test_wrong_units_are_rejected(subject_table, write_toml):
    subject_table["units"] = "cm"
    with pytest.raises(InputError, match="millimetres") as caught:
        load_measurements(write_toml(subject_table))
    assert caught.value.field == "units"


def test_values_in_metres_are_caught(subject_table, write_toml):
    body_parts = [part for part in subject_table if part not in ("units", "meta", "subject")]
    for part in body_parts:
        for levels in subject_table[part].values():
            for level in levels:
                levels[level] = levels[level] / 1000
    with pytest.raises(InputError, match="too small") as caught:
        load_measurements(write_toml(subject_table))
    assert caught.value.field in LAYOUT


def test_weight_override_is_checked():
    body = load_measurements()
    assert body.with_weight(800.0).body_mass_kg == pytest.approx(800 / 9.81)
    with pytest.raises(InputError) as caught:
        body.with_weight(-1.0)
    assert caught.value.field == "--weight-n"
