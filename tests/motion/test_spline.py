import numpy as np
import pytest

from backhand import InputError
from backhand.motion import JointAngleHistory
from backhand.motion.spline import estimate_noise_sd, fit_quintic

T = np.round(np.arange(-50, 51) * 0.002, 6)  # 500 Hz over 0.2 s, like the bundled trials
W = 2 * np.pi * 5.0
TRUE = (np.sin(W * T), W * np.cos(W * T), -W**2 * np.sin(W * T))
INNER = np.abs(T) < 0.08  # quintic splines are least certain at the ends


def _errors(spline):
    return [np.abs(spline(T, nu) - TRUE[nu])[INNER].max() / W**nu for nu in range(3)]


def test_recovers_noise_free_signal_and_derivatives():
    spline, sigma, _ = fit_quintic(T, TRUE[0])
    e0, e1, e2 = _errors(spline)
    assert e0 < 1e-4 and e1 < 1e-3 and e2 < 5e-3
    exact, _, s = fit_quintic(T, TRUE[0], noise_sd=0.0)
    assert s == 0.0 and max(_errors(exact)) < 1e-3


@pytest.mark.parametrize("sigma", [1e-3, 5e-3])
def test_recovers_noisy_signal_and_derivatives(sigma):
    noise = np.random.default_rng(7).normal(size=T.size)
    spline, estimated, s = fit_quintic(T, TRUE[0] + sigma * noise)
    assert estimated == pytest.approx(sigma, rel=0.3)
    assert s == pytest.approx(T.size * estimated**2)
    e0, e1, e2 = _errors(spline)
    assert e0 < 3 * sigma
    assert e1 < 8 * sigma  # relative to the amplitude of the derivative
    assert e2 < 25 * sigma


def test_noise_estimate_ignores_smooth_motion():
    assert estimate_noise_sd(TRUE[0]) < 1e-5
    assert estimate_noise_sd(3.0 + 2.0 * T) == pytest.approx(0.0, abs=1e-12)


def test_more_noise_means_more_smoothing():
    noise = np.random.default_rng(3).normal(size=T.size)
    fits = [fit_quintic(T, TRUE[0] + sigma * noise) for sigma in (1e-3, 4e-3, 1.6e-2)]
    smoothing = [s for _, _, s in fits]
    assert smoothing[0] < smoothing[1] < smoothing[2]

    def roughness(spline):
        fine = np.linspace(T[0], T[-1], 4001)
        return np.trapezoid(spline(fine, 3) ** 2, fine)

    y = TRUE[0] + 1.6e-2 * noise
    interpolating, _, _ = fit_quintic(T, y, noise_sd=0.0)
    assert roughness(fits[2][0]) < 1e-3 * roughness(interpolating)
    # Smoothed noisy data stays close to the truth's own roughness.
    truth, _, _ = fit_quintic(T, TRUE[0], noise_sd=0.0)
    assert roughness(fits[2][0]) < 3 * roughness(truth)


def test_history_evaluates_all_signals_and_checks_range():
    values = np.column_stack([np.sin((j + 1) * W / 4 * T) for j in range(14)])
    history = JointAngleHistory(T, values, noise_sd=0.0)
    v, d1, d2 = history.evaluate([-0.05, 0.0, 0.1])
    assert v.shape == d1.shape == d2.shape == (3, 14)
    k = 3
    w = (k + 1) * W / 4
    np.testing.assert_allclose(v[:, k], np.sin(w * np.array([-0.05, 0.0, 0.1])), atol=1e-6)
    np.testing.assert_allclose(d1[:, k], w * np.cos(w * np.array([-0.05, 0.0, 0.1])), rtol=1e-3, atol=1e-3)
    with pytest.raises(InputError) as err:
        history.evaluate([0.2])
    assert err.value.field == "time"


def test_noise_given_per_signal():
    values = np.zeros((T.size, 14)) + T[:, None]
    history = JointAngleHistory(T, values, noise_sd={"elbow_flexion": 0.01})
    assert history.noise_sd["elbow_flexion"] == 0.01
    assert history.smoothing["elbow_flexion"] == pytest.approx(T.size * 1e-4)
    with pytest.raises(InputError) as err:
        JointAngleHistory(T, values, noise_sd={"elbow_bend": 0.01})
    assert err.value.field == "noise_sd.elbow_bend"
