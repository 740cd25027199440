"""Twin experiment for the grip (4.5.2): plant grip values, simulate the racket's motion in the
hand, add 0.5 mm noise to the point positions, identify, and get back to the planted score."""

import dataclasses
import json

import numpy as np
import pytest

from backhand.cli import main
from backhand.identification import grip
from backhand.motion.spline import JointAngleHistory
from backhand.trials.reconstruct import reconstruct
from backhand.trials.trial_file import load_trial, trial_targets


@pytest.fixture(scope="module")
def at_rest_36():
    """Trial 36 with the racket at rest in the hand and the prior-only swing (chapter 2's shape), as
    the twin was written: it tests the procedure, not the trial. With the listing's in-hand speeds
    the least-squares fit slid along the hypothenar/thenar stiffness ridge (their sum held) and
    stopped at 1.4 times the planted score; on the constrained motion, in 60 evaluations, at 1.55 times."""
    at_rest = dataclasses.replace(load_trial(36), racket_in_hand_handle_velocity_m_s=np.zeros(3),
                                  racket_in_hand_angle_rates_rad_s=np.zeros(3))
    prior_only = reconstruct(trial_targets(at_rest), method="priors")
    return at_rest.with_motion(
        JointAngleHistory(prior_only.time_s, prior_only.values, noise_sd=0.0, source="prior-only, RECONSTRUCTED"),
        "trial 36, prior-only RECONSTRUCTED motion")


@pytest.fixture(scope="module")
def twin(at_rest_36):
    runs = grip.GripRuns.prepare(at_rest_36)
    base = {path: runs.setup.grip[path.removeprefix("grip.")] for path, *_ in grip.GRIP}
    planted = dict(base)
    planted["grip.torsion_stiffness_nm_rad"] *= 1.5
    planted["grip.hypothenar_stiffness_n_m"] *= 0.7
    (kinematics, speed), = runs.run([planted])
    measured = kinematics.copy()
    rng = np.random.default_rng(0)
    for column in grip.s_mod_score.POINT:
        measured[column] += rng.normal(0.0, 0.0005, len(measured))
    return runs, base, planted, measured, speed


def test_the_planted_score_is_reached_and_the_torsion_recovered(twin, at_rest_36):
    runs, base, planted, measured, _ = twin
    start = grip.s_grip(runs.run([base])[0][0], measured, None, None)[:6].mean()
    at_planted = grip.s_grip(runs.run([planted])[0][0], measured, None, None)[:6].mean()
    fit = grip.identify_grip(at_rest_36, measured, max_evaluations=60)
    assert start > 5 * at_planted  # the start is a poor match, so the fit has work to do
    assert fit.result.score <= 1.2 * at_planted
    assert fit.result.parameters["grip.torsion_stiffness_nm_rad"] == pytest.approx(
        planted["grip.torsion_stiffness_nm_rad"], rel=0.05)


def test_the_ball_speed_penalty_counts_one_point_per_m_s(twin):
    runs, _, planted, measured, speed = twin
    kinematics = runs.run([planted])[0][0]
    plain = grip.s_grip(kinematics, measured, speed, None)
    penalised = grip.s_grip(kinematics, measured, speed, speed + 2.0)
    assert penalised[-1] == pytest.approx(2.0) and plain[-1] == 0.0


def test_command_reports_the_keys(twin, tmp_path, capsys):
    _, _, _, measured, _ = twin
    path = tmp_path / "performance.csv"
    measured.to_csv(path, index=False)
    assert main(["identify", "grip", "--trial", "36", "--performance", str(path), "--max-evaluations", "12",
                 "--no-progress", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert {"parameters", "s_grip_percent", "evaluations", "method", "seed", "wall_s"} <= set(out)
    assert len(out["parameters"]) == 8 and out["evaluations"] <= 12
