"""Twin experiments for the friction fit (5.5.2) and the hammer-test frame fit (5.4.2), through
the command line."""

import json

import numpy as np
import pandas as pd
import pytest

from backhand.cli import main
from backhand.identification import frame, friction
from backhand.presets.racket import load_racket
from backhand.simulation import experiments as rigs

RACKET = "lm8-57"  # Table 5.11: mu1 0.26, mu2 0.29, mu3 0.32


def _angles(planted_mu: dict, noise: float, seed: int = 0) -> pd.DataFrame:
    table = pd.DataFrame([{"row": 0, "column": 0, "speed_in_m_s": 25.0, "angle_in_deg": 50.0, "rebound_deg": 10.0},
                          {"row": 0, "column": 0, "speed_in_m_s": 20.0, "angle_in_deg": -40.0, "rebound_deg": -10.0},
                          {"row": 1, "column": 0, "speed_in_m_s": 25.0, "angle_in_deg": 50.0, "rebound_deg": 10.0}])
    rows = friction.ObliqueRows.prepare(RACKET, table)
    model = rows.rebound_deg([planted_mu])[0]
    table["rebound_deg"] = model * (1 + noise * np.random.default_rng(seed).standard_normal(len(model)))
    return table


def test_friction_coefficients_are_recovered_from_rebound_angles(tmp_path, capsys):
    planted = {"friction.mu_centre": 0.35, "friction.mu_edge": 0.22}
    table = _angles(planted, noise=0.0)
    table.to_csv(tmp_path / "angles.csv", index=False)
    out = tmp_path / "friction.toml"
    assert main(["identify", "friction", "--racket", RACKET, "--angles", str(tmp_path / "angles.csv"),
                 "--max-evaluations", "80", "--out", str(out), "--no-progress", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert set(result["parameters"]) == {"racket.friction.mu_centre", "racket.friction.mu_edge"}  # regions touched
    assert result["parameters"]["racket.friction.mu_centre"] == pytest.approx(0.35, rel=1e-3)
    assert result["parameters"]["racket.friction.mu_edge"] == pytest.approx(0.22, rel=1e-3)
    assert result["score_percent"] < 0.01
    assert load_racket(str(out))["friction.mu_corner"] == load_racket(RACKET)["friction.mu_corner"]


def test_noisy_rebound_angles_give_the_planted_score_or_better():
    planted = {"friction.mu_centre": 0.35, "friction.mu_edge": 0.22}
    table = _angles(planted, noise=0.01, seed=3)
    fit = friction.identify_friction(RACKET, table, max_evaluations=80)
    rows = friction.ObliqueRows.prepare(RACKET, table)
    planted_score = np.mean(np.abs((rows.rebound_deg([planted])[0] - table["rebound_deg"]) / table["rebound_deg"]))
    assert fit.result.score <= planted_score * 100 + 1e-6
    assert fit.result.parameters["racket.friction.mu_centre"] == pytest.approx(0.35, rel=0.15)


def test_frame_command_recovers_planted_stiffness_from_a_noisy_trace(tmp_path, capsys):
    planted = {"frame.out_of_plane_stiffness_nm_rad": 1250.0, "frame.out_of_plane_damping_nms_rad": 0.06}
    trace = rigs.hammer_test(RACKET, "out_of_plane", overrides=planted)["trace"]
    acc = trace["acceleration_m_s2"]
    trace["acceleration_m_s2"] = acc + np.random.default_rng(1).normal(0, 0.01 * acc.abs().max(), len(trace))
    trace.to_csv(tmp_path / "trace.csv", index=False)
    assert main(["identify", "frame", "--racket", RACKET, "--trace", str(tmp_path / "trace.csv"), "--plane", "out",
                 "--max-evaluations", "60", "--out", str(tmp_path / "frame.toml"), "--no-progress", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["parameters"]["racket.frame.out_of_plane_stiffness_nm_rad"] == pytest.approx(1250.0, rel=0.01)
    assert result["parameters"]["racket.frame.out_of_plane_damping_nms_rad"] == pytest.approx(0.06, rel=0.1)
    # the score the planted values give on the noisy trace, compared every 1 ms over 100 ms (5.4.2)
    compare = np.arange(0.0, 0.1 + 1e-12, 1e-3)
    target = np.interp(compare, trace["time_s"], trace["acceleration_m_s2"])
    planted_run = frame._simulated(RACKET, "out_of_plane", 1250.0, 0.06, compare, 50.0, 5e-4)
    planted_rms = np.sqrt(np.mean((planted_run - target) ** 2)) / np.abs(target).max() * 100
    assert result["rms_percent"] <= planted_rms + 1e-6 and result["evaluations"] <= 60
    assert load_racket(str(tmp_path / "frame.toml"))["frame.out_of_plane_stiffness_nm_rad"] == pytest.approx(
        result["parameters"]["racket.frame.out_of_plane_stiffness_nm_rad"])
