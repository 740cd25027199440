"""The failure contract through a real process: exit statuses, nothing but the result on standard
output (not even what compiled libraries print), strict JSON."""

import json
import os
import subprocess
import sys


def _run(*args, env=None):
    return subprocess.run([sys.executable, "-m", "backhand.cli", *args], capture_output=True, text=True,
                          timeout=600, env={**os.environ, **(env or {})})


def _strict(text):
    def refuse(name):
        raise ValueError(f"{name} is not JSON")

    return json.loads(text, parse_constant=refuse)


def test_a_numerical_failure_is_status_3_with_nothing_on_stdout():
    # Tolerances far below round-off make the step size underflow at once.
    result = _run("simulate", "--trial", "36", "--end-ms", "1", "--rtol", "1e-15", "--atol", "1e-30", "--json")
    assert result.returncode == 3
    assert result.stdout == ""
    assert "Traceback" not in result.stderr
    failed = [line for line in result.stderr.splitlines() if line.startswith("backhand: run failed:")]
    assert len(failed) == 1 and "step size underflow" in failed[0] and "--rtol" in failed[0]


def test_a_window_ending_in_contact_is_strict_json():
    result = _run("simulate", "--trial", "36", "--end-ms", "1e-6", "--json")
    assert result.returncode == 0, result.stderr
    summary = _strict(result.stdout)
    assert summary["contact_time_ms"] is None and summary["warnings"]


def test_an_unusable_cache_folder_is_one_line(tmp_path):
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    result = _run("experiment", "plate", "--speed", "25", "--json", env={"BACKHAND_CACHE_DIR": str(blocker)})
    assert result.returncode == 2 and result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "BACKHAND_CACHE_DIR" in lines[0]
