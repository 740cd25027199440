"""Runs that fail numerically end with one line (what failed, when, what to look at) and exit 3;
no result ever carries NaN or infinity: JSON output is strict, with null and a warning instead."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from contract import NUMERICAL_FAILURE, assert_refused, run

from backhand.cli.output import emit, finite_or_null
from backhand.mechanics.problem import SolveError
from backhand.simulation import experiments


def strict(text: str) -> dict:
    def refuse(name):
        raise ValueError(f"{name} is not JSON")

    return json.loads(text, parse_constant=refuse)


@pytest.mark.parametrize("argv, names", [
    (["simulate", "--trial", "36", "--end-ms", "1", "--rtol", "1e-30", "--atol", "1e-30"], "step size underflow"),
])
def test_a_run_that_fails_numerically_is_one_line_with_status_3(argv, names, capsys, workdir):
    line = assert_refused([*argv, "--json"], capsys, names=names, statuses=(NUMERICAL_FAILURE,))
    assert " ms" in line  # when it failed


def test_a_vanishing_mass_is_refused_by_its_range_before_any_run(capsys, workdir):
    # a positive quantity six decades below its largest plausible value is a slip of units
    line = assert_refused(["simulate", "--trial", "36", "--end-ms", "1", "--set", "wobbling.forearm.mass_kg=1e-300",
                           "--json"], capsys, names="wobbling.forearm.mass_kg")
    assert "physical range" in line


@pytest.mark.parametrize("error", [
    SolveError("plate: non-finite state", 0.00125, "check ball.* for extreme values"),
    ZeroDivisionError("float division by zero"),
    OverflowError("(34, 'Numerical result out of range')"),
    np.linalg.LinAlgError("SVD did not converge"),
])
def test_any_numerical_failure_of_a_run_is_status_3(error, monkeypatch, capsys, workdir):
    def failing(*args, **kwargs):
        raise error

    monkeypatch.setattr(experiments, "plate", failing)
    line = assert_refused(["experiment", "plate", "--speed", "25", "--set", "ball.mass_kg=0.5", "--json"], capsys,
                          statuses=(NUMERICAL_FAILURE,), names="ball.mass_kg=0.5")
    if isinstance(error, SolveError):
        assert "1.25 ms" in line and "check ball.*" in line


def test_an_unexpected_error_is_one_line_not_a_traceback(monkeypatch, capsys, workdir):
    def buggy(*args, **kwargs):
        raise KeyError("no_such_column")

    monkeypatch.setattr(experiments, "plate", buggy)
    status, out, err = run(["experiment", "plate", "--speed", "25", "--json"], capsys)
    assert status == 70 and out == "" and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1 and "internal error" in err


def test_a_window_that_ends_in_contact_gives_null_and_a_warning(capsys, workdir):
    status, out, err = run(["simulate", "--trial", "36", "--end-ms", "1e-6", "--json"], capsys)
    assert status == 0, err
    result = strict(out)
    assert result["contact_time_ms"] is None and result["ball_speed_out_m_s"] is None
    assert any("contact" in w for w in result["warnings"])


def test_emit_never_prints_nan(capsys):
    emit({"a": math.nan, "b": {"c": [1.0, math.inf]}, "d": np.array([1.0, -np.inf]), "e": np.float64(2.5),
          "f": np.int64(3), "warnings": ["kept"]}, as_json=True)
    out, err = capsys.readouterr()
    result = strict(out)
    assert result["a"] is None and result["b"]["c"] == [1.0, None] and result["d"] == [1.0, None]
    assert result["e"] == 2.5 and result["f"] == 3
    assert result["warnings"][0] == "kept" and len(result["warnings"]) == 4
    assert {"a", "b.c[1]", "d[1]"} == {w.split(" ")[0] for w in result["warnings"][1:]}
    assert err.count("warning") == 4


def test_finite_values_pass_unchanged():
    value = {"x": [1.0, 2], "y": "text", "z": None, "t": True}
    assert finite_or_null(value) == (value, [])
