"""A racket from its spec sheet: round trips, the thesis's rackets rebuilt from Table 5.1 alone,
the refusals, and a table of a few hundred rackets."""

import csv
import json
import math

import numpy as np
import pytest

from backhand.errors import InputError
from backhand.presets.racket import RACKET_SCHEMA, load_racket
from backhand.rackets import modes
from backhand.rackets.build import build
from backhand.rackets.files import convert, convert_table, preset_text, read_spec_table
from backhand.rackets.rules import named_rules
from backhand.rackets.specs import read_specs
from backhand.simulation.experiments import two_body_modes

CONTRACT = dict(mass_g=318, strung=True, balance_cm=32.5, swingweight=325, ra=63, length_in=27, head_in2=98,
                pattern="16x19", tension_lbs=55)
SHEETS = {
    "contract": CONTRACT,
    "twist and frequency": dict(mass_g=305, balance_cm=32.0, swingweight=318, twistweight=14.2, frequency_hz=152,
                                length_in=27, head_in2=100, pattern="16x19", tension_lbs=52),
    "unstrung, points, metric": dict(mass_g=300, unstrung=True, balance_points_hl=4, swingweight=290, twistweight=13,
                                     ra=66, length_in=27, head_cm2=632, pattern="18x20", tension_n=245,
                                     string_gauge_mm=1.25),
    "head heavy oversize": dict(mass_g=265, balance_cm=37.5, swingweight=330, frequency_hz=165, length_in=27.5,
                                head_in2=112, pattern="16x20", tension_lbs=58),
}
# Table 5.1 (BRDC) of the thesis: mass kg, RA ("frame stiffness"), MOI about X and Y (kg m^2 at the
# 10 cm axis), balance m; tension from the heading, length from 5.2.3.
TABLE_5_1 = {
    "lm-prestige-57": (0.323, 57, 0.0326, 0.0341, 0.325, 57, 0.686),
    "lm-prestige-70": (0.318, 57, 0.0322, 0.0337, 0.331, 70, 0.686),
    "lm8-57": (0.266, 61, 0.0331, 0.0351, 0.380, 57, 0.695),
    "lm8-75": (0.270, 61, 0.0334, 0.0354, 0.380, 75, 0.695),
}


def table_5_1_sheet(name: str) -> dict:
    mass, ra, x, y, balance, lbs, length = TABLE_5_1[name]
    # A flat frame's moment about the face normal is the sum of the other two: Y - X is the twistweight.
    return dict(name=name, mass_g=mass * 1e3, strung=True, balance_cm=balance * 100, swingweight=x * 1e4,
                twistweight=(y - x) * 1e4, ra=ra, length_in=length / 0.0254, tension_lbs=lbs)


@pytest.mark.parametrize("label", list(SHEETS))
def test_round_trip_through_the_written_file(label, tmp_path):
    converted = convert(SHEETS[label])
    path = tmp_path / "racket.toml"
    path.write_text(preset_text(converted), encoding="utf-8")
    racket = load_racket(str(path))  # the file as every command reads it
    props = modes.mass_properties(racket)
    sheet = converted.sheet
    strings = 9 * racket["stringbed.node_mass_kg"]
    if not sheet.strung:  # the sheet is the bare frame's: compare the model less its strings
        _, _, nodes = modes.parts(racket)
        mass = props["mass_kg"] - strings
        assert mass == pytest.approx(sheet.mass_kg, rel=5e-3)
        balance = (props["mass_kg"] * props["balance_m"] - racket["stringbed.node_mass_kg"] * nodes.along.sum()) / mass
        assert balance == pytest.approx(sheet.balance_m, rel=5e-3)
        swing = props["swingweight_kgm2"] - racket["stringbed.node_mass_kg"] * np.sum((nodes.along - 0.1) ** 2)
        assert swing == pytest.approx(sheet.swingweight_kgm2, rel=5e-3)
        twist = props["twistweight_kgm2"] - racket["stringbed.node_mass_kg"] * np.sum(nodes.lateral**2)
    else:
        assert props["mass_kg"] == pytest.approx(sheet.mass_kg, rel=5e-3)
        assert props["balance_m"] == pytest.approx(sheet.balance_m, rel=5e-3)
        assert props["swingweight_kgm2"] == pytest.approx(sheet.swingweight_kgm2, rel=5e-3)
        twist = props["twistweight_kgm2"]
    if sheet.twistweight_kgm2 is not None:
        assert twist == pytest.approx(sheet.twistweight_kgm2, rel=5e-3)
    if sheet.frequency_hz is not None:
        assert modes.out_of_plane_hz(racket) == pytest.approx(sheet.frequency_hz, rel=1e-2)
    else:  # the RA rule, read back from the file's stiffness
        lever = racket["frame.length_m"] - racket["frame.pin_from_butt_m"]
        stiffness = racket["frame.out_of_plane_stiffness_nm_rad"]
        assert named_rules().ra_of(stiffness, lever) == pytest.approx(sheet.ra, rel=1e-3)
    # The checks the command reports say the same.
    for check in converted.built.checks.values():
        assert abs(check["relative_error"]) < 1e-3


def test_a_wrong_rule_would_fail_the_round_trip():
    """The check can fail: the same racket with its head part moved 1 cm misses the balance."""
    racket = convert(CONTRACT).preset
    moved = racket.with_values({"frame.head_com_from_pin_m": racket["frame.head_com_from_pin_m"] + 0.01},
                               RACKET_SCHEMA)
    got = modes.mass_properties(moved)["balance_m"]
    assert abs(got / 0.325 - 1) > 5e-3


def test_estimated_fields_are_marked_with_their_rule():
    converted = convert(dict(mass_g=300, balance_cm=32, swingweight=320))
    estimated = converted.sheet.estimated
    for field in ("length_in", "head_in2", "pattern", "tension_lbs", "ra", "strung"):
        assert field in estimated
    assert "frame.out_of_plane_stiffness_nm_rad" in converted.built.estimated
    assert converted.built.sources["stringbed.initial_tension_n"].startswith("estimated:")
    assert "tension_lbs estimated as 55" in converted.built.sources["stringbed.initial_tension_n"]
    # A given RA is not an estimate.
    given = convert(CONTRACT)
    assert "frame.out_of_plane_stiffness_nm_rad" not in given.built.estimated
    assert "ra" in given.built.checks


def test_linearised_frequency_against_the_two_body_closed_form():
    """With strings of no mass the model's mode is the two-body frequency of the compiled frame's
    checks (damping lowers that one by a few parts in 1e5); with the strings rigid (a huge
    tension) it is that of a head carrying the nine particles."""
    racket = load_racket("lm8-57")
    light = racket.with_values({"stringbed.node_mass_kg": 1e-7}, RACKET_SCHEMA)
    closed = two_body_modes(racket)
    assert modes.out_of_plane_hz(light) == pytest.approx(closed["out_of_plane_hz"], rel=1e-3)
    assert modes.in_plane_hz(light) == pytest.approx(closed["in_plane_hz"], rel=1e-3)
    stiff = racket.with_values({"stringbed.initial_tension_n": 9000.0}, RACKET_SCHEMA)
    _, _, nodes = modes.parts(racket)
    m = racket["stringbed.node_mass_kg"]
    pin = racket["frame.pin_from_butt_m"]
    head_mass = racket["frame.head_mass_kg"] + 9 * m
    head_centre = (racket["frame.head_mass_kg"] * (pin + racket["frame.head_com_from_pin_m"])
                   + m * nodes.along.sum()) / head_mass
    head_inertia = (racket["frame.head_inertia_transverse_kgm2"]
                    + racket["frame.head_mass_kg"] * (pin + racket["frame.head_com_from_pin_m"] - head_centre) ** 2
                    + m * np.sum((nodes.along - head_centre) ** 2))
    lumped = racket.with_values({"frame.head_mass_kg": head_mass, "frame.head_com_from_pin_m": head_centre - pin,
                                 "frame.head_inertia_transverse_kgm2": head_inertia}, RACKET_SCHEMA)
    assert modes.out_of_plane_hz(stiff) == pytest.approx(two_body_modes(lumped)["out_of_plane_hz"], rel=2e-3)
    # The strings' mass matters: with it the mode is measurably lower than without.
    assert modes.out_of_plane_hz(racket) < 0.998 * modes.out_of_plane_hz(light)


def test_frequency_is_met_by_the_stiffness_search():
    for target in (120.0, 150.0, 190.0):
        converted = convert({**SHEETS["twist and frequency"], "frequency_hz": target})
        assert modes.out_of_plane_hz(converted.preset) == pytest.approx(target, rel=1e-4)


@pytest.mark.parametrize("name", list(TABLE_5_1))
def test_thesis_rackets_rebuilt_from_table_5_1(name):
    """Table 5.1 alone (with the length and tension) against the laboratory presets (Tables 5.4,
    5.5, 5.7, 5.8, 5.20). Loose bounds only: Table 5.1's BRDC mass and balance differ from the
    pendulum's by up to 4.6 % and 12 mm, and the frame's shape is a rule, not a measurement; the
    note of issue 17 lists the differences."""
    built = convert(table_5_1_sheet(name), rules="thesis").preset
    lab = load_racket(name)
    whole_built = built["frame.handle_mass_kg"] + built["frame.head_mass_kg"]
    whole_lab = lab["frame.handle_mass_kg"] + lab["frame.head_mass_kg"]
    assert whole_built == pytest.approx(whole_lab, rel=0.08)
    for part in ("handle", "head"):
        assert built[f"frame.{part}_mass_kg"] == pytest.approx(lab[f"frame.{part}_mass_kg"], rel=0.30)
        for axis in ("transverse", "frontal"):
            key = f"frame.{part}_inertia_{axis}_kgm2"
            assert 0.5 < built[key] / lab[key] < 1.5, key
    assert built["frame.pin_from_butt_m"] == pytest.approx(lab["frame.pin_from_butt_m"], abs=0.005)
    # The RA rule is calibrated on these two frames (so this bounds only its 2.6 % scatter).
    assert built["frame.out_of_plane_stiffness_nm_rad"] == pytest.approx(lab["frame.out_of_plane_stiffness_nm_rad"],
                                                                         rel=0.05)
    assert built["frame.in_plane_stiffness_nm_rad"] == pytest.approx(lab["frame.in_plane_stiffness_nm_rad"], rel=0.08)
    assert built["stringbed.initial_tension_n"] == pytest.approx(lab["stringbed.initial_tension_n"], rel=0.15)
    # Lighter part inertias than the laboratory's put the rebuilt mode higher, within 30 %.
    ratio = modes.out_of_plane_hz(built) / modes.out_of_plane_hz(lab)
    assert 1.0 < ratio < 1.3


# -- refusals ---------------------------------------------------------------------------------------

@pytest.mark.parametrize("change, field, words", [
    ({"length_in": 30}, "length_in", "Appendix II"),
    ({"head_in2": 140}, "head_in2", "Appendix II"),
    ({"swingweight": 150}, "swingweight", "even with all its mass at the balance point"),
    ({"swingweight": 600}, "swingweight", "the most"),
    ({"balance_cm": 70}, "balance_cm", "beyond the racket"),
    ({"balance_cm": -1}, "balance_cm", "beyond the racket"),
    ({"ra": 95}, "ra", "flex"),
    ({"ra": 30}, "ra", "flex"),
    ({"frequency_hz": 400}, "frequency_hz", "bending frequency"),
    ({"pattern": "16-19"}, "pattern", "cannot read"),
    ({"pattern": "40x40"}, "pattern", "not a tennis string pattern"),
    ({"mass_g": 3180}, "mass_g", "mass"),
    ({"twistweight": 2}, "twistweight", "twistweight"),
    ({"balance_points_hl": 4}, "balance_points_hl", "either"),
    ({"colour": "red"}, "colour", "not a spec-sheet field"),
])
def test_refusals_name_the_field_and_the_reason(change, field, words):
    with pytest.raises(InputError) as caught:
        convert({**CONTRACT, **change})
    assert caught.value.field == field
    assert words in str(caught.value)


def test_non_itf_rackets_build_when_allowed():
    long = convert({**CONTRACT, "length_in": 30}, allow_non_itf=True)
    assert long.preset["frame.length_m"] == pytest.approx(30 * 0.0254)
    huge = convert({**CONTRACT, "head_in2": 140, "swingweight": 340}, allow_non_itf=True)
    assert huge.built.checks["swingweight_kgm2"]["relative_error"] == pytest.approx(0.0, abs=1e-6)


@pytest.mark.parametrize("twistweight", [6.0, 30.0])
def test_a_twistweight_the_head_cannot_have_is_refused(twistweight):
    with pytest.raises(InputError, match="needs a hoop") as caught:
        convert({**CONTRACT, "twistweight": twistweight})
    assert caught.value.field == "twistweight"


def test_mass_is_required():
    with pytest.raises(InputError, match="required"):
        read_specs({"balance_cm": 32})


# -- tables -----------------------------------------------------------------------------------------

def _table(rows: int, seed: int = 7) -> list[dict]:
    """Plausible rackets: masses, balances and swingweights in the range retailers list."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(rows):
        mass = rng.uniform(270, 345)
        balance = rng.uniform(31.0, 35.5)
        radius2 = rng.uniform(0.046, 0.054)
        swing = (mass / 1e3 * (radius2 + (balance / 100 - 0.1) ** 2)) * 1e4
        row = {"name": f"r{k:03d}", "mass_g": f"{mass:.1f}", "strung": "true", "balance_cm": f"{balance:.2f}",
               "swingweight": f"{swing:.1f}", "ra": f"{rng.uniform(58, 72):.0f}",
               "head_in2": f"{rng.uniform(95, 110):.0f}",
               "length_in": "27", "pattern": rng.choice(["16x19", "18x20", "16x20"]),
               "tension_lbs": f"{rng.uniform(48, 60):.0f}", "twistweight": ""}
        out.append(row)
    return out


def _write_csv(path, rows: list[dict]):
    with open(path, "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    return path


def test_a_table_of_three_hundred_rackets_converts(tmp_path):
    """(How fast: `backhand bench`'s racket_build_ms, not a test.)"""
    rows = _table(300)
    path = _write_csv(tmp_path / "rackets.csv", rows)
    done, refused, _ = convert_table(read_spec_table(path))
    assert len(done) == 300 and not refused
    worst = max(abs(c["relative_error"]) for d in done for c in d.built.checks.values())
    assert worst < 1e-4


def test_a_bad_row_is_refused_by_its_line_unless_skipped():
    rows = _table(3)
    rows[1]["balance_cm"] = "90"
    with pytest.raises(InputError) as caught:
        convert_table(rows)
    assert caught.value.field == "--csv line 3"
    done, refused, _ = convert_table(rows, skip_bad_rows=True)
    assert len(done) == 2 and refused[0]["line"] == 3


def test_command_line_writes_a_preset_every_command_takes(tmp_path, run_cli):
    out = tmp_path / "my-racket.toml"
    args = ["--mass-g", "318", "--strung", "--balance-cm", "32.5", "--swingweight", "325", "--ra", "63",
            "--length-in", "27", "--head-in2", "98", "--pattern", "16x19", "--tension-lbs", "55"]
    run = run_cli("racket", "from-specs", *args, "--out", str(out), "--json")
    assert run.returncode == 0, run.stderr
    result = json.loads(run.stdout)
    assert set(result) >= {"racket", "estimated", "checks"}
    assert isinstance(result["estimated"], list) and isinstance(result["checks"], dict)
    assert load_racket(str(out)).name == "my-racket"
    bad = run_cli("racket", "from-specs", *args, "--length-in", "31")
    assert bad.returncode == 2 and "Appendix II" in bad.stderr and len(bad.stderr.strip().splitlines()) == 1


def test_csv_command_writes_one_preset_a_row_and_a_summary(tmp_path, run_cli):
    rows = _table(4)
    path = _write_csv(tmp_path / "rackets.csv", rows)
    out = tmp_path / "presets"
    run = run_cli("racket", "from-specs", "--csv", str(path), "--out-dir", str(out), "--json")
    assert run.returncode == 0, run.stderr
    result = json.loads(run.stdout)
    assert result["count"] == 4 and math.isfinite(result["per_racket_ms"])
    assert sorted(p.name for p in out.iterdir()) == ["r000.toml", "r001.toml", "r002.toml", "r003.toml",
                                                    "summary.csv"]
    assert load_racket(str(out / "r002.toml"))["frame.length_m"] == pytest.approx(27 * 0.0254)


def test_a_build_repeats_itself():
    """The same sheet builds the same racket every time (its speed is bench's racket_build_ms)."""
    sheet = read_specs(CONTRACT)
    first, again = build(sheet), build(sheet)
    assert first.values == again.values


def test_thesis_rackets_clamped_impacts_from_table_5_1():
    """Chapter 5's clamped impacts at the nine points, laboratory preset against the Table 5.1
    rebuild. The rebuild's stringbed is the LM 8's scaled, so the LM 8 agrees closely; the LM
    Prestige's identified stringbed is 2-7 times stiffer and its rebuild rebounds higher."""
    from backhand.studies.table_5_1 import impact_rows

    rows = impact_rows(25.0)
    assert len(rows) == 36
    for row in rows:
        close = row["racket"].startswith("lm8")
        assert abs(row["cor_rebuilt"] - row["cor_laboratory"]) < (0.02 if close else 0.1), row
        assert row["contact_ms_rebuilt"] == pytest.approx(row["contact_ms_laboratory"], rel=0.05 if close else 0.2)
