"""A user's own trial file: the bundled trial 36 written out as a user would, read back and run."""

import shutil
import tomllib
from importlib import resources

import numpy as np
import pytest

from backhand.errors import InputError
from backhand.simulation import trial as sim
from backhand.trials.trial_file import load_trial, load_trial_file


def _user_trial(tmp_path, motion_line='file = "motion/my-36.csv"'):
    folder = resources.files("backhand.presets") / "data" / "trials"
    text = (folder / "trial-36.toml").read_text()
    (tmp_path / "motion").mkdir(exist_ok=True)
    shutil.copy(str(folder / "trial-36-motion.csv"), tmp_path / "motion" / "my-36.csv")
    text = text.replace("number = { value = 36,", "number = { value = 136,")
    path = tmp_path / "my-trial.toml"
    path.write_text(text + f"\n[motion]\n{motion_line}\n")
    tomllib.loads(path.read_text())  # still valid TOML
    return path


def test_a_trial_file_round_trips_to_the_bundled_trial(tmp_path):
    mine, bundled = load_trial_file(_user_trial(tmp_path)), load_trial(36)
    assert mine.number == 136 and mine.motion_path == (tmp_path / "motion" / "my-36.csv").resolve()
    for name in ("racket", "impact_point", "grip", "groundstroke"):
        assert getattr(mine, name) == getattr(bundled, name)
    for name in ("ball_inbound_velocity_m_s", "racket_in_hand_orientation_rad", "ball_position_m"):
        assert np.array_equal(getattr(mine, name), getattr(bundled, name))
    t = np.linspace(-0.05, 0.05, 11)
    assert np.allclose(mine.motion.evaluate(t)[1], bundled.motion.evaluate(t)[1], rtol=0, atol=1e-12)
    a = sim.simulate_trial(mine, end_ms=10.0).summary
    b = sim.simulate_trial(bundled, end_ms=10.0).summary
    for key in ("mpst_nm", "mijf_n", "peak_grip_thenar_n", "contact_time_ms"):
        assert a[key] == pytest.approx(b[key], rel=1e-12), key
    assert a["trial"] == 136


def test_a_trial_file_without_its_motion_is_refused(tmp_path):
    with pytest.raises(InputError, match="motion.file"):
        load_trial_file(_user_trial(tmp_path, 'file = "missing.csv"'))
    plain = tmp_path / "no-motion.toml"
    plain.write_text((resources.files("backhand.presets") / "data" / "trials" / "trial-36.toml").read_text())
    with pytest.raises(InputError, match="motion.file"):
        load_trial_file(plain)
