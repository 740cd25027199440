"""Every column a run writes has a readable label whose unit is the model's own."""

import math

import pytest

from backhand.errors import InputError
from backhand.report.labels import SUMMARY_LABELS, find_label, label

# The models declare units in their own spelling; the label table writes them for people.
SPELLING = {"m/s^2": "m/s²"}


def test_every_model_output_has_a_label_with_the_models_unit():
    from backhand.loads.chain_loads import COLUMNS
    from backhand.models.backhand import model

    checked = 0
    for key, prefixes in (("backhand-racket", ("",)), ("backhand-wobbling-mass", ("upper_arm_", "forearm_"))):
        m = model(key)
        for name, unit in zip(m.outputs, m.output_units, strict=True):
            for prefix in prefixes:
                if prefix and not name.startswith("wobbling_"):
                    continue  # the series keeps only the tissue's own columns (the bone forces become joint loads)
                found = find_label(prefix + name)
                assert found is not None, prefix + name
                assert found.unit == SPELLING.get(unit, unit), (prefix + name, found.unit, unit)
                checked += 1
    for column, _ in COLUMNS:
        assert label(column).unit == ("N" if column.endswith("_n") else "N m")
    assert checked > 80


def test_display_units_convert_exactly():
    bend = label("frame_bend_in_plane_rad")
    assert bend.shown_unit == "deg" and bend.scale * math.pi == pytest.approx(180.0)
    assert label("string_deflection_0_1_m").scale == pytest.approx(1e3)
    assert label("time_s").axis() == "time since impact (ms)"


def test_point_families_name_the_point_and_unknown_columns_are_refused():
    assert "-1,1" in label("ball_force_-1_1_n").name
    assert find_label("ball_force_2_0_n") is None  # not a stringbed point
    with pytest.raises(InputError, match="no readable label"):
        label("elbow_torque_flexion")


def test_every_summary_key_has_a_label(short_run):
    _, result = short_run
    assert set(result.summary) <= set(SUMMARY_LABELS)
