"""The compiled Dormand-Prince integrator against closed-form solutions, on the example model
that ships in the integrator module (a damped oscillator q'' = -k q - c q' + f x(t))."""

import math

import numpy as np
import pytest

from backhand.mechanics import dopri
from backhand.mechanics.model import InputPlan, Ramp


def _run(k=400.0, c=0.0, t_end=1.0, rtol=1e-10, atol=1e-12, events=False, force=0.0, ramp=None, sample_dt=1e-3):
    p = np.array([k, c, force])
    plan = InputPlan(ramps={"x": ramp}) if ramp else InputPlan(constants={"x": 0.0})
    arrays = plan.arrays(["x"])
    mask = np.array([events])
    return dopri.integrate(np.array([1.0, 0.0]), 0.0, t_end, p, *arrays, rtol, atol, 1e-4, 1e-2, sample_dt, 0.0, mask,
                           10_000_000)


def _exact(t, k, c):
    wn = math.sqrt(k)
    zeta = c / (2 * wn)
    wd = wn * math.sqrt(1 - zeta**2)
    return np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta * wn / wd * np.sin(wd * t))


@pytest.mark.parametrize("c", [0.0, 4.0])
def test_samples_follow_the_closed_form(c):
    status, t, y, ts, ys, n, _, _ = _run(c=c)
    assert status == dopri.STATUS_DONE and t == pytest.approx(1.0)
    assert np.max(np.abs(ys[:n, 0] - _exact(ts[:n], 400.0, c))) < 1e-8


def test_dense_output_error_falls_as_tolerance_tightens():
    # Samples off the step grid test the continuous extension as well as the steps.
    errors = []
    for rtol in (1e-7, 1e-8, 1e-9, 1e-10):
        _, _, _, ts, ys, n, _, _ = _run(rtol=rtol, atol=rtol * 1e-2, sample_dt=1.7e-3)
        errors.append(np.max(np.abs(ys[:n, 0] - _exact(ts[:n], 400.0, 0.0))))
    assert all(coarse > 5 * fine for coarse, fine in zip(errors, errors[1:], strict=False))
    assert errors[-1] < 1e-9


def test_event_is_located_on_the_crossing():
    status, t, y, *_ = _run(events=True)
    # q = cos(20 t) first reaches -0.5 at 20 t = 2 pi / 3.
    assert status == dopri.STATUS_EVENT
    assert t == pytest.approx(2 * math.pi / 3 / 20, abs=1e-10)
    assert y[0] == pytest.approx(-0.5, abs=1e-9)


def test_ramped_input_drives_the_model():
    # q'' = -400 q - 40 q' + 400 x(t), critically damped, with x ramped from 0 to 1 over 0.2 s:
    # q leaves its start at 1 towards 0, then settles at the new equilibrium x = 1. Without the
    # input it would settle at 0.
    *_, ts, ys, n, _, _ = _run(k=400.0, c=40.0, force=400.0, ramp=Ramp(0.0, 0.2), t_end=2.0)
    assert ys[:n, 0].min() < 0.9
    assert ys[n - 1, 0] == pytest.approx(1.0, abs=1e-4)


def test_quintic_smooth_step():
    assert dopri.quintic(0.0) == 0.0 and dopri.quintic(1.0) == 1.0 and dopri.quintic(0.5) == 0.5
    assert dopri.quintic(-3.0) == 0.0 and dopri.quintic(4.0) == 1.0  # clamped: no runaway after the ramp


def test_spd_solver_matches_numpy():
    rng = np.random.default_rng(3)
    a = rng.normal(size=(7, 7))
    a = a @ a.T + 7 * np.eye(7)
    b = rng.normal(size=7)
    x = b.copy()
    dopri.solve_spd(a.copy(), x)
    assert np.allclose(x, np.linalg.solve(a, b), rtol=1e-12, atol=1e-12)
