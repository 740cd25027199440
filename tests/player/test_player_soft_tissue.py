"""Wobbling-mass spring stiffness from marker vibration (4.4.2), on planted synthetic data."""

import math

import numpy as np
import pytest

from backhand.errors import InputError
from backhand.player.soft_tissue import (
    near_critical_damping,
    simulated_wobble_frequency,
    stiffness_for_frequency,
    vibration_frequency,
    wobbling_spring,
)

RATE_HZ = 250.0  # Vicon sampling rate (4.5.3)


def marker(frequency_hz, amplitude_m, seed=0, seconds=1.2):
    """A skin marker on a swinging arm: a large ~2 Hz swing with drift, a planted soft-tissue
    vibration along a fixed direction, and 0.5 mm of measurement noise."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, seconds, 1 / RATE_HZ)
    swing = np.column_stack([0.6 * np.sin(2 * np.pi * 1.9 * t + 0.3) + 0.4 * t,
                             0.3 * np.cos(2 * np.pi * 2.1 * t), 0.2 * t**2])
    direction = np.array([0.8, 0.0, 0.6])
    wobble = amplitude_m * np.sin(2 * np.pi * frequency_hz * t + 1.0)[:, None] * direction
    return t, swing + wobble + rng.normal(0.0, 5e-4, swing.shape)


@pytest.mark.parametrize("planted", [9.0, 9.4, 14.0])
def test_planted_frequency_is_recovered(planted):
    t, x = marker(planted, 0.012, seed=int(planted * 10))
    estimate = vibration_frequency(t, x)
    assert estimate.frequency_hz == pytest.approx(planted, abs=0.25)  # thesis reports +- 0.5 Hz
    assert estimate.amplitude_m == pytest.approx(0.012, rel=0.1)


def test_cubic_oscillator_frequency_matches_the_elliptic_integral():
    # x'' = -eps x^3 from rest at A: omega = pi sqrt(eps) A / (2 K(1/2)), K(1/2) = 1.8540746773
    k, m, a = 2e7, 1.755, 0.014
    expected = math.pi * math.sqrt(2 * k / m) * a / (2 * 1.8540746773013719) / (2 * math.pi)
    assert simulated_wobble_frequency(k, m, a) == pytest.approx(expected, rel=1e-5)
    # doubling the amplitude doubles the frequency of a cubic spring
    assert simulated_wobble_frequency(k, m, 2 * a) == pytest.approx(2 * expected, rel=1e-5)


def test_stiffness_inverts_the_simulation():
    k = stiffness_for_frequency(9.0, 1.755, 0.014)
    assert simulated_wobble_frequency(k, 1.755, 0.014) == pytest.approx(9.0, rel=1e-6)
    # Table 4.3's upper-arm 2e7 N/m^3 gives 9 Hz for a wobble of about 14 mm
    assert k == pytest.approx(2e7, rel=0.01)


def test_damping_is_near_critical_as_in_table_4_3():
    # per spring, two springs sharing 2 m omega
    assert near_critical_damping(9.0, 1.755) == pytest.approx(1.755 * 2 * math.pi * 9.0)
    assert 95.0 / near_critical_damping(9.0, 1.755) == pytest.approx(1.0, abs=0.1)
    assert 120.0 / near_critical_damping(14.0, 1.237) == pytest.approx(1.0, abs=0.15)


def test_marker_to_spring_end_to_end():
    t, x = marker(14.0, 0.015, seed=3)
    spring = wobbling_spring(t, x, wobbling_mass_kg=1.237)
    assert spring["frequency_hz"] == pytest.approx(14.0, abs=0.25)
    simulated = simulated_wobble_frequency(spring["stiffness_n_m3"], 1.237, spring["amplitude_m"])
    assert simulated == pytest.approx(spring["frequency_hz"], rel=1e-6)
    assert spring["damping_ns_m"] == pytest.approx(near_critical_damping(spring["frequency_hz"], 1.237))
    given = wobbling_spring(t, x, wobbling_mass_kg=1.237, amplitude_m=0.015)
    assert given["stiffness_n_m3"] == pytest.approx(3e7, rel=0.05)  # Table 4.3 forearm


def test_bad_marker_data():
    t, x = marker(9.0, 0.01)
    t_uneven = t.copy()
    t_uneven[10] += 1e-3
    with pytest.raises(InputError) as caught:
        vibration_frequency(t_uneven, x)
    assert caught.value.field == "time_s"
    x_gap = x.copy()
    x_gap[5, 0] = np.nan
    with pytest.raises(InputError):
        vibration_frequency(t, x_gap)
    with pytest.raises(InputError):
        vibration_frequency(t, x[:-3])
    with pytest.raises(InputError):
        stiffness_for_frequency(9.0, 1.7, -0.01)
