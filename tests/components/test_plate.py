"""The ball on a rigid force plate (5.5.2) against the closed-form spring-mass impact."""

import math

import pytest

from backhand.presets.ball import contact_coefficients, load_ball
from backhand.simulation import experiments as rigs


def test_undamped_impact_is_elastic_with_the_analytic_contact_time():
    ball = load_ball()
    k, _ = contact_coefficients(ball, 25.0)
    result = rigs.plate(25.0, damping=False, ramp_s=1e-8)
    assert result["cor"] == pytest.approx(1.0, abs=1e-6)
    assert result["contact_time_ms"] == pytest.approx(1e3 * math.pi * math.sqrt(ball["mass_kg"] / k), rel=1e-5)
    assert result["peak_force_n"] == pytest.approx(25.0 * math.sqrt(k * ball["mass_kg"]), rel=1e-5)


def test_the_listing_ramp_adds_a_little_energy_without_damping():
    # During the 0.1 ms ramp the spring pushes less than k x, so the ball sinks deeper than it
    # would and gets back slightly more than it gave: a documented artefact of the ramp.
    assert 1.0 < rigs.plate(25.0, damping=False)["cor"] < 1.01


def test_damping_loses_energy_and_faster_balls_rebound_less():
    slow, fast = rigs.plate(19.0), rigs.plate(32.0)
    assert 0.0 < fast["cor"] < slow["cor"] < 1.0
    assert fast["peak_force_n"] > slow["peak_force_n"]


def test_result_converges_as_tolerance_tightens():
    loose = rigs.plate(25.0, rtol=1e-6, atol=1e-9)
    tight = rigs.plate(25.0, rtol=1e-10, atol=1e-13)
    assert loose["cor"] == pytest.approx(tight["cor"], rel=1e-5)
    assert loose["contact_time_ms"] == pytest.approx(tight["contact_time_ms"], rel=1e-5)
