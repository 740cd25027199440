"""S_MOD (6.2.2) and the racket-kinematics file (4.5.2): a run scores itself zero, a known offset
scores what the weights say, and simulate --out writes the file evaluate reads."""

import json

import numpy as np
import pytest

from backhand.cli import main
from backhand.motion.chain import chain_state_from_motion
from backhand.simulation import s_mod_score
from backhand.simulation import trial as sim


@pytest.fixture(scope="module")
def run():
    return sim.simulate_trial(36)


def test_kinematics_every_ms_and_the_point_is_the_handle_point(run):
    k = run.racket_kinematics
    np.testing.assert_allclose(k["time_s"], np.arange(51) * 1e-3, atol=1e-12)
    # at impact the handle point sits where the trial puts it: on the racket, some cm from the wrist
    distance = np.linalg.norm(k[list(s_mod_score.POINT)].to_numpy(), axis=1)
    assert 0.02 < distance[0] < 0.3
    setup = sim.prepare(36)
    chain = chain_state_from_motion(setup.trial.motion, k["time_s"].to_numpy(), setup.chain)
    local = np.einsum("kji,kj->ki", chain.bodies["hand"].rotation,
                      k[list(s_mod_score.POINT)].to_numpy() + chain.points["wrist"].position
                      - chain.points["hand_com"].position)  # back into hand axes
    series = run.series.iloc[::2].reset_index(drop=True)
    np.testing.assert_allclose(local, series[[f"handle_point_{i}_m" for i in (1, 2, 3)]].to_numpy()[:51], atol=1e-12)


def test_a_run_scores_itself_zero_and_an_offset_scores_its_weight(run):
    k = run.racket_kinematics
    s = run.summary
    same = s_mod_score.s_mod(k, k, (s["contact_time_ms"], s["contact_time_ms"]), (1.0, 1.0))
    assert same["s_mod_percent"] == pytest.approx(0.0, abs=1e-12)
    moved = k.copy()
    moved["racket_point_x_m"] += 0.01  # 1 cm counts as 1 %, weighted 1/9
    moved["hand_racket_angle_2_rad"] += np.radians(2.0)  # 2 deg, weighted 1/9
    score = s_mod_score.s_mod(k, moved, (4.4, 4.0), (30.0, 30.0))  # contact 10 % off, weighted 1/6
    assert score["components"]["racket_point_x_rms_cm"] == pytest.approx(1.0)
    assert score["components"]["hand_racket_angle_2_rms_deg"] == pytest.approx(2.0)
    assert score["s_mod_percent"] == pytest.approx(1 / 9 + 2 / 9 + 10 / 6)


def test_simulate_out_writes_the_file_that_evaluate_scores(tmp_path, capsys):
    assert main(["simulate", "--trial", "36", "--out", str(tmp_path / "run"), "--json"]) == 0
    capsys.readouterr()
    path = tmp_path / "run" / "trial-36-racket-kinematics.csv"
    assert path.is_file()
    assert main(["evaluate", "--trial", "36", "--performance", str(path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    kinematic = [v for k, v in out["components"].items() if k.endswith(("_cm", "_deg"))]
    assert max(kinematic) < 1e-6  # the run's own kinematics
    assert out["s_mod_percent"] > 0  # contact time and ball speed against Table 4.1's measured values
