"""A bad value on the command line is refused before the model's libraries are imported (issue 34):
they take seconds to import, and what a user typed (a trial, a racket, a parameter path or value)
is checked without them. Each refusal runs in a fresh interpreter, which must hold none of them
after it."""

import json
import subprocess
import sys

import pytest

HEAVY = ("sympy", "scipy.optimize", "scipy.interpolate", "pandas", "backhand.mechanics.model",
         "backhand.trials.reconstruct", "backhand.simulation.experiments", "backhand.simulation.trial")
PROBE = f"""
import json, sys
from backhand.cli import main
status = main(sys.argv[1:])
print(json.dumps({{"status": status, "imported": [m for m in {HEAVY!r} if m in sys.modules]}}))
"""


@pytest.mark.parametrize("args, message", [
    (["simulate", "--trial", "99"], "trial: unknown trial '99' (choose one of 1, 8, 24, 31, 36, 56)"),
    (["simulate", "--trial", "36", "--set", "racket.stringbed.initial_tension_n=-1"],
     "racket.stringbed.initial_tension_n: must not be negative"),
    (["simulate", "--trial", "36", "--set", "racket.no_such_path=3"], "racket.no_such_path: no such parameter"),
    (["simulate", "--trial", "36", "--set", "racket.stringbed.initial_tension=800"],
     "did you mean racket.stringbed.initial_tension_n?"),
    (["simulate", "--trial", "36", "--arm", "torque-driven", "--set", "options.player_level=no-such-level"],
     "options.player_level: unknown value 'no-such-level'"),
    (["experiment", "stringbed", "--racket", "no-such-racket", "--point", "0,0", "--speed", "25"],
     "rackets: unknown preset 'no-such-racket'"),
    (["experiment", "frame-modes", "--racket", "lm8-57", "--set", "racket.frame.length_m=-1"],
     "racket.frame.length_m: must be positive"),
])
def test_a_bad_value_is_refused_before_the_model_is_imported(args, message):
    done = subprocess.run([sys.executable, "-c", PROBE, *args, "--json"], capture_output=True, text=True,
                          timeout=120)
    assert json.loads(done.stdout) == {"status": 2, "imported": []}, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("backhand: error: ") and message in lines[0], lines
