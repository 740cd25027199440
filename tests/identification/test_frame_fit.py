"""Frame stiffness and damping recovered from a synthetic hammer-test trace (5.4.2)."""

import numpy as np
import pytest

from backhand.errors import InputError
from backhand.identification.frame import fit_frame
from backhand.simulation import experiments as rigs

PLANTED = {"frame.out_of_plane_stiffness_nm_rad": 1250.0, "frame.out_of_plane_damping_nms_rad": 0.06}


def test_planted_frame_stiffness_and_damping_are_recovered_exactly_without_noise():
    trace = rigs.hammer_test("lm8-57", "out_of_plane", overrides=PLANTED)["trace"]
    fit = fit_frame("lm8-57", "out_of_plane", trace["time_s"], trace["acceleration_m_s2"], initial=(1000.0, 0.04))
    assert fit.stiffness_nm_rad == pytest.approx(1250.0, rel=1e-5)
    assert fit.damping_nms_rad == pytest.approx(0.06, rel=1e-4)


def test_planted_values_are_recovered_from_a_noisy_trace():
    trace = rigs.hammer_test("lm8-57", "out_of_plane", overrides=PLANTED)["trace"]
    rng = np.random.default_rng(2)
    acc = trace["acceleration_m_s2"]
    noisy = acc + rng.normal(0, 0.01 * acc.abs().max(), len(trace))
    fit = fit_frame("lm8-57", "out_of_plane", trace["time_s"], noisy, initial=(1000.0, 0.04))
    assert fit.stiffness_nm_rad == pytest.approx(1250.0, rel=0.01)
    assert fit.damping_nms_rad == pytest.approx(0.06, rel=0.1)


def test_a_bad_trace_is_refused():
    with pytest.raises(InputError, match="trace"):
        fit_frame("lm8-57", "in_plane", [0.0, 0.001], [1.0, 2.0])
    with pytest.raises(InputError, match="mode"):
        fit_frame("lm8-57", "sideways", np.arange(20.0), np.zeros(20))
