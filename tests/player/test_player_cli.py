"""``backhand subject ...``: JSON keys, agreement with the thesis, and one-line errors."""

import argparse
import json
import sys

import pytest

from backhand.cli import subject as player_cli
from backhand.errors import InputError
from backhand.player.strength import max_voluntary_torque, torque_parameters


def run(argv, capsys):
    """Parse and run a ``subject`` command the way ``backhand.cli.main`` does."""
    parser = argparse.ArgumentParser(prog="backhand")
    player_cli.register(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(argv)
    try:
        code = args.handler(args)
    except InputError as exc:
        print(f"backhand: error: {exc}", file=sys.stderr)
        code = 2
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_inertia_json_describes_the_thesis_subject(capsys):
    code, out, _ = run(["subject", "inertia", "--json"], capsys)
    assert code == 0
    result = json.loads(out)  # exactly one JSON object on stdout
    assert result["body_mass_kg"] == pytest.approx(75.5, abs=0.01)
    for name, (mass, length) in {"upper_arm": (2.181, 0.338), "forearm": (1.517, 0.296),
                                 "hand": (0.401, 0.098)}.items():
        segment = result[name]
        assert set(segment) >= {"mass_kg", "length_m", "com_from_proximal_m", "inertia_kgm2"}
        assert len(segment["inertia_kgm2"]) == 3
        assert segment["length_m"] == pytest.approx(length, abs=1e-6)
        assert segment["mass_kg"] == pytest.approx(mass, rel=0.2)  # hand: see docs/player.md


def test_inertia_weight_override(capsys):
    _, out, _ = run(["subject", "inertia", "--weight-n", "800", "--json"], capsys)
    assert json.loads(out)["body_mass_kg"] == pytest.approx(800 / 9.81)


def test_composition_json(capsys):
    code, out, _ = run(["subject", "composition", "--json"], capsys)
    assert code == 0
    result = json.loads(out)
    assert round(result["body_fat_percent"], 1) == 8.4
    assert result["body_density_g_cm3"] == pytest.approx(1.0799, abs=5e-5)
    keys = {"fixed_mass_kg", "wobbling_mass_kg", "fixed_com_m", "wobbling_com_m", "fixed_inertia_kgm2",
            "wobbling_inertia_kgm2", "fixed_radius_m"}
    for name in ("upper_arm", "forearm"):
        assert set(result[name]) >= keys
        assert len(result[name]["fixed_inertia_kgm2"]) == len(result[name]["wobbling_inertia_kgm2"]) == 3


def test_strength_json_is_the_function(capsys):
    argv = ["subject", "strength", "--joint", "elbow", "--movement", "pronation", "--angle-rad", "1.0",
            "--velocity-rad-s", "-2.5", "--json"]
    code, out, _ = run(argv, capsys)
    assert code == 0
    expected = max_voluntary_torque(torque_parameters("elbow", "pronation"), 1.0, -2.5)
    assert json.loads(out)["max_torque_nm"] == pytest.approx(float(expected))


def test_text_output_is_readable(capsys):
    code, out, _ = run(["subject", "inertia"], capsys)
    assert code == 0 and "upper_arm" in out and "forearm" in out


@pytest.mark.parametrize("argv, field", [
    (["subject", "strength", "--joint", "elbow", "--movement", "abduction"], "--movement"),
    (["subject", "inertia", "--weight-n", "-5"], "--weight-n"),
    (["subject", "strength", "--joint", "wrist", "--movement", "flexion", "--angle-rad", "nan"],
     "--angle-rad"),
])
def test_bad_options_give_one_line_errors(capsys, argv, field):
    code, out, err = run(argv, capsys)
    assert code == 2 and out == ""
    assert err.startswith(f"backhand: error: {field}:") and err.count("\n") == 1


def test_bad_measurement_file_through_the_real_entry_point(subject_table, write_toml, capsys):
    from backhand.cli import main

    subject_table["right_hand"]["perimeter"]["knuckle"] = -215
    code = main(["subject", "inertia", "--measurements", str(write_toml(subject_table)), "--json"])
    captured = capsys.readouterr()
    assert code == 2 and captured.out == ""
    assert "right_hand.perimeter.knuckle" in captured.err
