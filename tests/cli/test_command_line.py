"""The command-line contract: one JSON object on stdout with --json; bad input refused with one
line on stderr, exit status 2, no traceback. In this process (the ``run_cli`` fixture); what a
fresh process adds is tests/cli/test_robustness.py's and test_quick_refusal.py's."""

import json

import pytest


@pytest.mark.parametrize("args, field", [
    (["experiment", "stringbed", "--racket", "no-such-racket", "--point", "0,0", "--speed", "25"], "rackets"),
    (["experiment", "stringbed", "--racket", "lm8-57", "--point", "2,0", "--speed", "25"], "--point"),
    (["experiment", "plate", "--speed", "-5"], "--speed"),
    (["experiment", "static", "--racket", "lm8-57", "--mass", "0"], "--mass"),
    (["experiment", "oblique", "--racket", "lm8-57", "--speed", "25", "--angle", "95"], "--angle"),
    (["simulate", "--trial", "36", "--set", "racket.stringbed.initial_tension_n=-1"], "initial_tension_n"),
    (["simulate", "--trial", "99"], "trial"),
    (["simulate", "--trial", "36", "--set", "options.body=robot"], "options.body"),
    (["simulate", "--trial", "36", "--end-ms", "500"], "--end-ms"),
    (["presets", "--show", "shoes/x"], "--show"),
    (["simulate", "--trial", "36", "--arm", "wooden"], "--arm"),
    (["simulate", "--trial", "36", "--set", "options.torque_driven_joints=wrist_flexion,elbow_flexion"],
     "options.torque_driven_joints"),
    (["simulate", "--trial", "36", "--arm", "torque-driven", "--set", "options.reaction_ms=-5"], "options.reaction_ms"),
    (["simulate", "--trial", "36", "--arm", "torque-driven", "--set", "options.racket=false"], "options.arm"),
    (["study", "impact-location", "--grip", "loose,firm"], "--grip"),
])
def test_bad_input_is_one_clear_line(args, field, run_cli):
    result = run_cli(*args, "--json")
    assert result.returncode == 2
    assert result.stdout == ""
    assert "Traceback" not in result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and field in lines[0]


def test_json_output_is_one_object(run_cli):
    result = run_cli("experiment", "static", "--racket", "lm8-57", "--point", "centre", "--mass", "10.74", "--json")
    assert result.returncode == 0
    data = json.loads(result.stdout)
    assert data["deflection_mm"] > 0


def test_presets_lists_the_bundled_rackets(run_cli):
    data = json.loads(run_cli("presets", "--json").stdout)
    assert {"lm-prestige-57", "lm-prestige-70", "lm8-57", "lm8-75"} <= set(data["rackets"])
