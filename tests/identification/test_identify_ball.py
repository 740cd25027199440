"""Twin experiment for the ball's contact law (5.5.1): plant k and c laws, simulate force-plate
traces with the model, add 1 % noise, identify, recover the planted laws."""

import json

import numpy as np
import pandas as pd
import pytest

from backhand import InputError
from backhand.cli import main
from backhand.identification import ball as identify
from backhand.presets.ball import contact_coefficients, load_ball
from backhand.simulation import experiments

PLANTED = {"stiffness_slope_n_m_per_m_s": 1800.0, "stiffness_intercept_n_m": 12000.0,
           "damping_slope_ns_m_per_m_s": 1.0, "damping_intercept_ns_m": 2.0}
SPEEDS = (18.0, 25.0, 32.0)


def _traces(tmp_path, noise: float = 0.01):
    planted = load_ball("pro-penn-titanium", PLANTED)
    rng = np.random.default_rng(3)
    rows = []
    for speed in SPEEDS:
        trace = experiments.plate(speed, overrides={f"ball.{k}": v for k, v in PLANTED.items()})["trace"]
        trace = trace.iloc[::10]  # a 100 kHz force plate
        force = trace["ball_force_n"].to_numpy()
        force = force + rng.normal(0.0, noise * force.max(), force.size)
        rows.append(pd.DataFrame({"speed_in_m_s": speed, "time_s": trace["time_s"], "force_n": force}))
    path = tmp_path / "traces.csv"
    pd.concat(rows).to_csv(path, index=False)
    return path, planted


def test_planted_laws_are_recovered(tmp_path):
    path, planted = _traces(tmp_path)
    fit = identify.identify_ball(identify.read_traces(path), max_evaluations=80)
    for row in fit.summary()["per_trace"]:
        k, c = contact_coefficients(planted, row["speed_in_m_s"])
        assert row["stiffness_n_m"] == pytest.approx(k, rel=0.02)
        assert row["damping_ns_m"] == pytest.approx(c, rel=0.10)
        assert row["rms_percent"] < 2.0  # the 1 % noise, not a misfit
    assert fit.stiffness_law[0] == pytest.approx(PLANTED["stiffness_slope_n_m_per_m_s"], rel=0.05)
    assert fit.damping_law[0] == pytest.approx(PLANTED["damping_slope_ns_m_per_m_s"], rel=0.3)


def test_command_writes_a_ball_preset_that_loads(tmp_path, monkeypatch, capsys):
    path, _ = _traces(tmp_path, noise=0.0)
    monkeypatch.chdir(tmp_path)
    assert main(["identify", "ball", "--traces", str(path), "--max-evaluations", "60", "--no-progress",
                 "--out", "fitted.toml", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert {"per_trace", "stiffness_law", "damping_law", "parameters", "evaluations", "method", "seed",
            "wall_s"} <= set(summary)
    fitted = load_ball(str(tmp_path / "fitted.toml"))
    assert fitted["stiffness_slope_n_m_per_m_s"] == pytest.approx(PLANTED["stiffness_slope_n_m_per_m_s"], rel=0.02)


def test_a_single_speed_or_a_plate_correction_column_is_refused(tmp_path):
    path = tmp_path / "one.csv"
    pd.DataFrame({"speed_in_m_s": 25.0, "time_s": np.linspace(0, 0.004, 20),
                  "force_n": np.sin(np.linspace(0, np.pi, 20)) * 1000}).to_csv(path, index=False)
    with pytest.raises(InputError, match="two or more speeds"):
        identify.identify_ball(identify.read_traces(path), max_evaluations=5)
    table = pd.read_csv(path)
    table["plate_acceleration_m_s2"] = 0.0
    table.to_csv(path, index=False)
    with pytest.raises(InputError, match="plate"):
        identify.read_traces(path)
