import numpy as np
import pytest

from backhand import InputError
from backhand.motion import SIGNAL_NAMES, read_csv, write_csv
from backhand.motion.csvfile import read_table
from backhand.trials.trial_file import TRIAL_NUMBERS, load_trial


def _table(n=20, angle_unit="deg"):
    t = np.linspace(0.0, 0.19, n)
    values = np.column_stack([np.sin((j + 1) * t) for j in range(14)])
    return t, values


def _text(tmp_path, **kw):
    t, v = _table()
    path = tmp_path / "m.csv"
    write_csv(path, t, v, {"subject": "synthetic"}, **kw)
    return path.read_text()


@pytest.mark.parametrize("unit", ["deg", "rad"])
def test_round_trip_converts_units(tmp_path, unit):
    t, v = _table()
    path = tmp_path / "m.csv"
    write_csv(path, t, v, {"subject": "synthetic"}, angle_unit=unit)
    table = read_csv(path)
    assert table.metadata == {"subject": "synthetic"}
    np.testing.assert_allclose(table.time_s, t, rtol=1e-9)
    np.testing.assert_allclose(table.values, v, rtol=1e-8, atol=1e-12)


def test_millimetres_milliseconds_and_column_order(tmp_path):
    text = _text(tmp_path, angle_unit="rad")
    lines = [line for line in text.splitlines() if not line.startswith("#")]
    names = lines[0].split(",")
    rows = [[float(x) for x in line.split(",")] for line in lines[1:]]
    scaled = {"time_s": "time_ms", "thorax_x_m": "thorax_x_mm", "thorax_y_m": "thorax_y_mm",
              "thorax_z_m": "thorax_z_mm"}
    for j, name in enumerate(names):
        if name in scaled:
            names[j] = scaled[name]
            for row in rows:
                row[j] *= 1000.0
    order = list(range(len(names)))[::-1]  # columns in any order
    body = [",".join(names[j] for j in order)] + [",".join(repr(r[j]) for j in order) for r in rows]
    table = read_table("\n".join(body))
    reference = read_table(text)
    np.testing.assert_allclose(table.time_s, reference.time_s, rtol=1e-12)
    np.testing.assert_allclose(table.values, reference.values, rtol=1e-9)


def _break(text, old, new):
    assert old in text
    return text.replace(old, new, 1)


def test_missing_column_is_named(tmp_path):
    text = _text(tmp_path).replace(",wrist_flexion_deg", "")
    lines = text.splitlines()
    # Drop the matching value from every row: wrist_flexion is the 14th column of 15.
    fixed = [lines[0], lines[1]] + [",".join(r.split(",")[:13] + r.split(",")[14:]) for r in lines[2:]]
    with pytest.raises(InputError) as err:
        read_table("\n".join(fixed))
    assert err.value.field == "wrist_flexion_rad"
    assert "missing" in err.value.problem


def test_wrong_unit_suffix_is_named(tmp_path):
    text = _break(_text(tmp_path), "elbow_flexion_deg", "elbow_flexion_degrees")
    with pytest.raises(InputError) as err:
        read_table(text)
    assert err.value.field == "elbow_flexion_degrees"
    assert "_rad or _deg" in err.value.fix


def test_angle_unit_on_a_position_is_refused(tmp_path):
    text = _break(_text(tmp_path), "thorax_x_m", "thorax_x_deg")
    with pytest.raises(InputError) as err:
        read_table(text)
    assert err.value.field == "thorax_x_deg"


def test_non_monotonic_time_is_refused(tmp_path):
    t, v = _table()
    t[5] = t[4]
    path = tmp_path / "m.csv"
    write_csv(path, t, v)
    with pytest.raises(InputError) as err:
        read_csv(path)
    assert err.value.field == "time_s"
    assert "increase" in err.value.problem


def test_nan_and_text_are_named_with_the_row(tmp_path):
    t, v = _table()
    v[3, SIGNAL_NAMES.index("forearm_supination")] = np.nan
    path = tmp_path / "m.csv"
    write_csv(path, t, v)
    with pytest.raises(InputError) as err:
        read_csv(path)
    assert err.value.field == "forearm_supination_deg"
    assert "row 4" in err.value.problem
    text = path.read_text().replace("nan", "abc")
    with pytest.raises(InputError) as err:
        read_table(text)
    assert "not a number" in err.value.problem


def test_missing_file_and_too_few_rows(tmp_path):
    with pytest.raises(InputError):
        read_csv(tmp_path / "absent.csv")
    t, v = _table(n=5)
    write_csv(tmp_path / "short.csv", t, v)
    with pytest.raises(InputError) as err:
        read_csv(tmp_path / "short.csv")
    assert err.value.field == "time_s"


@pytest.mark.parametrize("number", TRIAL_NUMBERS)
def test_bundled_trials_are_valid_and_labelled(number):
    table = read_csv(load_trial(number, with_motion=False).motion_path)
    assert table.metadata["reconstructed"] == "true"
    assert "RECONSTRUCTED" in table.metadata["description"]
    assert table.time_s[0] == pytest.approx(-0.1) and table.time_s[-1] == pytest.approx(0.1)
    assert np.allclose(np.diff(table.time_s), 0.002)
