"""The racket's speeds in the hand (listing U17..U22): the velocity conversion against its
definition, and the trial-file fields that carry them."""

import tomllib
from importlib import resources

import numpy as np
import pytest

from backhand.errors import InputError
from backhand.motion import rotations
from backhand.motion.racket_in_hand import (
    LISTING_HANDLE_FROM_HAND_POINT_M,
    angular_velocity,
    listing_speeds,
    relative_point_velocity,
)
from backhand.trials.trial_file import load_trial, load_trial_file

ORIENTATION = np.array([-2.29, -0.31, -0.6])
U = np.array([-0.2, 3.5, 1.0])
RATES = np.array([1.42, -3.14, 0.55])


def _point_in_hand(t, point, lever):
    """The listing's definition, integrated to first order: P9 -> PRDO = Q(t)_i E_i(t) with
    Q' = U, E turning by the angles q(t) = q0 + t q'; then the point ``point`` fixed in E."""
    r = rotations.matrix(*(ORIENTATION + t * RATES))
    return r @ (lever + t * U + point)


@pytest.mark.parametrize("point", [(0.0, 0.0, 0.0), (0.01, 0.0, 0.52), (-0.05, 0.02, 0.4)])
def test_the_velocity_is_the_time_derivative_of_the_listings_position(point):
    lever = np.array(LISTING_HANDLE_FROM_HAND_POINT_M)
    h = 1e-6
    expected = (_point_in_hand(h, point, lever) - _point_in_hand(-h, point, lever)) / (2 * h)
    got = relative_point_velocity(ORIENTATION, U, RATES, point)
    assert np.allclose(got, expected, rtol=0, atol=1e-8)


def test_the_turning_measure_numbers_add_a_velocity_beyond_r_u():
    """Q17..Q19 are measured in axes that turn with the racket: with the racket turning, the handle
    point moves in the hand even at U = 0, by w x R Q."""
    r = rotations.matrix(*ORIENTATION)
    lever = np.array(LISTING_HANDLE_FROM_HAND_POINT_M)
    turning = relative_point_velocity(ORIENTATION, np.zeros(3), RATES, np.zeros(3))
    w = angular_velocity(ORIENTATION, RATES)
    assert np.linalg.norm(turning) == pytest.approx(np.linalg.norm(np.cross(w, r @ lever)), rel=1e-12)
    assert np.linalg.norm(turning) > 0.05  # m/s: not negligible beside U for the listing's rates
    assert abs(turning @ w) < 1e-12 * np.linalg.norm(w)  # a turning lever moves across the axis only


def test_listing_speeds_invert_the_conversion():
    lever = np.array([-0.02, 0.01, 0.035])
    v = relative_point_velocity(ORIENTATION, U, RATES, np.zeros(3), handle_from_hand_point_m=lever)
    u, rates = listing_speeds(ORIENTATION, v, angular_velocity(ORIENTATION, RATES), handle_from_hand_point_m=lever)
    assert np.allclose(u, U, atol=1e-12) and np.allclose(rates, RATES, atol=1e-12)


def test_at_rest_nothing_moves():
    assert np.array_equal(relative_point_velocity(ORIENTATION, np.zeros(3), np.zeros(3), (0.1, 0.0, 0.5)),
                          np.zeros(3))


def test_a_misshaped_vector_is_refused():
    with pytest.raises(ValueError, match="handle_velocity_m_s"):
        relative_point_velocity(ORIENTATION, [1.0, 2.0], RATES, np.zeros(3))


# -- trial files ---------------------------------------------------------------------------------

def _user_trial(tmp_path, in_hand: str | None):
    """Trial 36's file as a user's own, its [racket_in_hand] speeds replaced by ``in_hand`` lines
    (None: left out)."""
    folder = resources.files("backhand.presets") / "data" / "trials"
    lines = [line for line in (folder / "trial-36.toml").read_text().splitlines()
             if not line.startswith(("handle_velocity_m_s", "angle_rates_rad_s"))]
    text = "\n".join(lines)
    if in_hand is not None:
        text = text.replace("[racket_in_hand]\n", "[racket_in_hand]\n" + in_hand + "\n")
    path = tmp_path / "mine.toml"
    path.write_text(text + '\n[motion]\nfile = "motion.csv"\n')
    tomllib.loads(path.read_text())
    return path


def test_user_trial_file_round_trips_the_speeds(tmp_path):
    lines = ('handle_velocity_m_s = { value = [0.1, -0.4, 2.5], source = "my capture" }\n'
             'angle_rates_rad_s = { value = [-1.0, 0.5, 4.0], source = "my capture" }')
    trial = load_trial_file(_user_trial(tmp_path, lines), with_motion=False)
    assert np.array_equal(trial.racket_in_hand_handle_velocity_m_s, [0.1, -0.4, 2.5])
    assert np.array_equal(trial.racket_in_hand_angle_rates_rad_s, [-1.0, 0.5, 4.0])
    assert trial.sources["racket_in_hand.angle_rates_rad_s"] == "my capture"


def test_user_trial_file_without_the_speeds_starts_at_rest(tmp_path):
    trial = load_trial_file(_user_trial(tmp_path, None), with_motion=False)
    assert np.array_equal(trial.racket_in_hand_handle_velocity_m_s, np.zeros(3))
    assert np.array_equal(trial.racket_in_hand_angle_rates_rad_s, np.zeros(3))
    assert "default" in trial.sources["racket_in_hand.handle_velocity_m_s"]


@pytest.mark.parametrize("line, problem", [
    ("handle_velocity_m_s = { value = [0.1, 2.5], source = 'x' }", "list of 3"),
    ("angle_rates_rad_s = { value = [1.0, 'fast', 0.0], source = 'x' }", "number"),
    ("handle_velocity_m_s = { value = [0.0, 35.0, 0.0], source = 'x' }", "physical range"),
    ("angle_rates_rad_s = { value = 2.0, source = 'x' }", "list of 3"),
])
def test_a_bad_speed_is_refused_with_its_field_named(tmp_path, line, problem):
    field = line.split(" ")[0]
    with pytest.raises(InputError, match=problem) as caught:
        load_trial_file(_user_trial(tmp_path, line), with_motion=False)
    assert caught.value.field == f"racket_in_hand.{field}"


def test_bundled_trials_start_the_racket_at_rest_in_the_hand():
    """Trial 36 too, by decision (docs/decisions.md); its file names the listing's U17..U22 as the
    other reading."""
    listing = load_trial(36, with_motion=False)
    assert "U17..U22" in listing.sources["racket_in_hand.handle_velocity_m_s"]
    for n in (1, 8, 24, 31, 36, 56):
        trial = load_trial(n, with_motion=False)
        assert not trial.racket_in_hand_handle_velocity_m_s.any() and not trial.racket_in_hand_angle_rates_rad_s.any()
        assert "at rest" in trial.sources["racket_in_hand.angle_rates_rad_s"]
