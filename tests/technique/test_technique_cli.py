"""`study technique` and `optimise technique` as a user runs them: the table, the trial file
written and read back, and bad values refused in one line."""

import json

import pytest

from backhand.cli import main
from backhand.simulation.setup import prepare
from backhand.simulation.trial import simulate
from backhand.trials.trial_file import load_trial_file


def _json(capsys, argv):
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def test_a_study_row_per_variable_and_value(capsys):
    out = _json(capsys, ["study", "technique", "--trial", "36", "--variables",
                         "wrist_flexion_rate_at_impact_rad_s,grip_force_at_impact_n", "--steps", "2", "--json"])
    assert [(r["variable"], r["value"]) for r in out["rows"]] == [
        ("wrist_flexion_rate_at_impact_rad_s", -3.0), ("wrist_flexion_rate_at_impact_rad_s", 3.0),
        ("grip_force_at_impact_n", 20.0), ("grip_force_at_impact_n", 80.0)]
    for row in out["rows"]:
        assert "refused" in row or {"mijf_n", "ball_speed_out_m_s", "strength_margin"} <= set(row)


def test_the_best_technique_is_a_trial_file_the_other_commands_take(tmp_path, capsys):
    target = tmp_path / "best.toml"
    out = _json(capsys, ["optimise", "technique", "--trial", "36", "--objective", "mijf_n", "--variables",
                         "forearm_rotation_rate_at_impact_rad_s,grip_force_at_impact_n", "--budget", "12",
                         "--out", str(target), "--json"])
    assert out["out"] == str(target) and set(out["changes"]) == {"forearm_rotation_rate_at_impact_rad_s",
                                                                 "grip_force_at_impact_n"}
    assert out["best"]["mijf_n"] <= out["objective_before"] + 1e-9
    trial = load_trial_file(target)
    again = simulate(prepare(trial, overrides={"options.arm": "torque-driven"})).summary
    assert again["mijf_n"] == pytest.approx(out["best"]["mijf_n"], rel=0.005)  # the motion as written
    assert again["grip_force_at_impact_n"] == pytest.approx(out["changes"]["grip_force_at_impact_n"], rel=1e-6)
    # a second run into the same file without --resume is refused: the journal would be mixed
    assert main(["optimise", "technique", "--trial", "36", "--budget", "12", "--out", str(target), "--json"]) == 2
    assert "--resume" in capsys.readouterr().err


@pytest.mark.parametrize("argv", [
    ["study", "technique", "--variables", "no_such", "--json"],
    ["study", "technique", "--steps", "1", "--json"],
    ["optimise", "technique", "--objective", "no_such_key", "--budget", "12", "--out", "{tmp}/x.toml", "--json"],
    ["optimise", "technique", "--keep", "ball_spin", "--out", "{tmp}/y.toml", "--json"],
])
def test_bad_values_are_refused_in_one_line(argv, tmp_path, capsys):
    assert main([a.replace("{tmp}", str(tmp_path)) for a in argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("backhand: error:")
