"""The spec-sheet builder against Tennis Warehouse University's measured rackets: the bundled set,
its fixed split, the fit (repeated to the bit and equal to the shipped rules), the held-out errors
against the aims, and the builder giving back the TWU specs it is handed."""

import dataclasses

import numpy as np
import pytest

from backhand.rackets import calibration, modes, twu
from backhand.rackets.files import convert


@pytest.fixture(scope="module")
def fitted():
    return calibration.fit()


def test_the_set_is_bundled_and_its_data_errors_are_named():
    measured = twu.twu_rackets()
    assert twu.TWU_CSV.is_file() and twu.TWU_CSV.with_name("twu-specs.source.txt").is_file()
    assert {e["code"] for e in measured.errors} == {"DS81", "PHNX5"}  # a head of 11 in2, a 23 in racket
    assert len(measured.table) == 1103 and list(measured.table["code"]) == sorted(measured.table["code"])


def test_the_split_is_a_fixed_rule():
    twu.twu_rackets.cache_clear()
    first = twu.twu_rackets()
    twu.twu_rackets.cache_clear()
    again = twu.twu_rackets()
    assert list(first.held_out["code"]) == list(again.held_out["code"])
    assert list(first.held_out["code"]) == list(first.table["code"])[4::5]
    assert not set(first.held_out["code"]) & set(first.calibration["code"])
    assert len(first.held_out) + len(first.calibration) == len(first.table)


def test_the_fit_repeats_to_the_bit_and_is_the_shipped_one(fitted):
    rules, facts = fitted
    again, _ = calibration.fit()
    assert dataclasses.astuple(again) == dataclasses.astuple(rules)
    shipped = calibration.twu_rules()
    assert shipped.ra_constant == pytest.approx(rules.ra_constant, rel=1e-12)
    assert shipped.ra_exponent == pytest.approx(rules.ra_exponent, rel=1e-12)
    assert shipped.hoop_factor == pytest.approx(rules.hoop_factor, rel=1e-12)
    for (name, value), (shipped_name, shipped_value) in zip(rules.hoop_coefficients, shipped.hoop_coefficients,
                                                            strict=True):
        assert name == shipped_name and shipped_value == pytest.approx(value, rel=1e-12)
    assert facts["used_ra"] == facts["calibration_rackets"]


def test_held_out_errors_meet_the_aims():
    check = calibration.held_out_check()
    assert check["compared"] == check["held_out"] == 220
    assert check["frequency"]["model"]["mean_percent"] <= 4.0
    assert check["twistweight"]["model"]["mean_percent"] <= 6.0
    # Unbiased on rackets it never saw (the thesis's rule ran 13 % high in frequency, 12 % low in twistweight).
    assert abs(check["frequency"]["model"]["bias_percent"]) < 1.5
    assert abs(check["twistweight"]["model"]["bias_percent"]) < 1.5
    thesis = calibration.held_out_check(calibration.THESIS_RULES)
    assert thesis["frequency"]["model"]["bias_percent"] > 8


@pytest.mark.parametrize("rules", ["twu", "thesis"])
def test_the_builder_gives_back_the_twu_specs_it_is_given(rules):
    table = twu.twu_rackets().table
    for _, row in table.iloc[::97].iterrows():
        converted = convert(twu.spec_fields(row), allow_non_itf=True, rules=rules)
        props = modes.mass_properties(converted.preset)
        assert props["mass_kg"] * 1e3 == pytest.approx(row["weight_g"], rel=1e-6)
        assert props["balance_m"] * 100 == pytest.approx(row["balance_cm"], rel=1e-6)
        assert props["swingweight_kgm2"] * 1e4 == pytest.approx(row["swingweight"], rel=1e-6)
        assert props["twistweight_kgm2"] * 1e4 == pytest.approx(row["twistweight"], rel=1e-6)
        assert modes.out_of_plane_hz(converted.preset) == pytest.approx(row["vibration_hz"], rel=1e-4)
        assert all(abs(c["relative_error"]) < 1e-4 for name, c in converted.built.checks.items() if name != "ra")


def test_the_twu_ra_rule_reads_back_its_ra():
    rules = calibration.twu_rules()
    for ra in (43.0, 65.0, 76.0):
        assert rules.ra_of(rules.stiffness(ra, 0.34), 0.34) == pytest.approx(ra, rel=1e-12)
    assert np.isclose(rules.stiffness(65.0, 1.0), rules.ra_constant)
