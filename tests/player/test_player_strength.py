"""The nine-parameter maximum voluntary torque function (4.6), its fit and the limit check."""

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

from backhand.errors import InputError  # noqa: E402
from backhand.player.strength import (  # noqa: E402
    MOVEMENTS,
    TorqueParameters,
    activation,
    fit_torque_parameters,
    load_strength,
    max_voluntary_torque,
    plot_torque_surface,
    tetanic_torque,
    torque_limit_violations,
    torque_parameters,
)

PLANTED = TorqueParameters(t0_nm=80.0, tmax_nm=112.0, omega_max_rad_s=30.0, omega_c_rad_s=10.0, a_min=0.85,
                           m_rad_s=0.8, omega1_rad_s=-0.5, q_per_rad2=0.45, theta_opt_rad=1.3)


def dynamometer_samples(p=PLANTED):
    """Isometric and isovelocity trials over an angle range, as a Cybex protocol gives them."""
    velocities = [-4, -3, -2, -1, 0, 1, 2, 3, 4, 5, 6, 7, 8]
    angle = np.concatenate([np.linspace(0.4, 2.2, 40) for _ in velocities])
    velocity = np.repeat(np.array(velocities, dtype=float), 40)
    return angle, velocity, max_voluntary_torque(p, angle, velocity)


def test_presets_hold_tables_4_10_to_4_12():
    strength = load_strength()
    assert {j: tuple(m) for j, m in strength.items()} == MOVEMENTS
    assert strength["wrist"]["radial_deviation"].t0_nm == 31.47  # Table 4.10
    assert strength["elbow"]["supination"].tmax_nm == 30.54  # Table 4.11
    assert strength["shoulder"]["horizontal_adduction"].theta_opt_rad == 2.39  # Table 4.12
    assert torque_parameters("Wrist", "ulnar-deviation") == strength["wrist"]["ulnar_deviation"]


@pytest.mark.parametrize("joint, movement", [(j, m) for j, ms in MOVEMENTS.items() for m in ms])
def test_limits_of_the_function(joint, movement):
    p = torque_parameters(joint, movement)
    # isometric at the optimum angle: T0 times the activation at zero velocity
    assert max_voluntary_torque(p, p.theta_opt_rad, 0.0) == pytest.approx(p.t0_nm * float(activation(p, 0.0)))
    assert tetanic_torque(p, 0.0) == pytest.approx(p.t0_nm)
    # eccentric plateau: T_max at the lowest activation
    assert max_voluntary_torque(p, p.theta_opt_rad, -1e7) == pytest.approx(p.tmax_nm * p.a_min, rel=1e-5)
    # no torque at and beyond the maximum concentric velocity
    assert max_voluntary_torque(p, p.theta_opt_rad, p.omega_max_rad_s) == pytest.approx(0.0, abs=1e-9)
    assert max_voluntary_torque(p, p.theta_opt_rad, 2 * p.omega_max_rad_s) == 0.0
    # the eccentric slope at zero velocity is k times the concentric one (Yeadon et al. 2006)
    h = 1e-6
    eccentric = (tetanic_torque(p, 0.0) - tetanic_torque(p, -h)) / h
    concentric = (tetanic_torque(p, h) - tetanic_torque(p, 0.0)) / h
    assert eccentric / concentric == pytest.approx(p.k, rel=1e-4)
    # the angle term falls to zero 1/sqrt(q) either side of the optimum
    if p.q_per_rad2 > 0:
        edge = p.theta_opt_rad + 1 / np.sqrt(p.q_per_rad2)
        assert max_voluntary_torque(p, edge, 0.0) == pytest.approx(0.0, abs=1e-9)


def test_noise_free_fit_recovers_planted_parameters():
    angle, velocity, torque = dynamometer_samples()
    fit = fit_torque_parameters(angle, velocity, torque, fixed={"omega_max_rad_s": 30.0})
    for name in ("t0_nm", "tmax_nm", "omega_c_rad_s", "a_min", "m_rad_s", "omega1_rad_s", "q_per_rad2",
                 "theta_opt_rad"):
        assert getattr(fit.parameters, name) == pytest.approx(getattr(PLANTED, name), rel=1e-3, abs=1e-4)
    assert fit.weighted_rmsd_nm < 1e-3


def test_weighted_fit_of_submaximal_efforts_keeps_data_beneath():
    angle, velocity, torque = dynamometer_samples()
    rng = np.random.default_rng(7)
    # sub-maximal effort only lowers torque (one-sided), plus symmetric sensor noise
    measured = torque * (1 - np.abs(rng.normal(0, 0.04, torque.size))) + rng.normal(0, 0.5, torque.size)
    weighted = fit_torque_parameters(angle, velocity, measured, fixed={"omega_max_rad_s": 30.0})
    plain = fit_torque_parameters(angle, velocity, measured, fixed={"omega_max_rad_s": 30.0}, above_weight=1)
    assert weighted.fraction_beneath >= 0.7
    assert plain.fraction_beneath < weighted.fraction_beneath

    def bias(fit):  # mean height of the fitted surface over the true one, relative
        return np.mean(max_voluntary_torque(fit.parameters, angle, velocity) - torque) / np.mean(torque)

    # the plain fit sits in the middle of the one-sided noise, i.e. below the true maximum
    assert bias(plain) < -0.02
    assert abs(bias(weighted)) < 0.4 * abs(bias(plain))
    isometric = max_voluntary_torque(weighted.parameters, PLANTED.theta_opt_rad, 0.0)
    assert isometric == pytest.approx(max_voluntary_torque(PLANTED, PLANTED.theta_opt_rad, 0.0), rel=0.02)
    assert weighted.parameters.theta_opt_rad == pytest.approx(PLANTED.theta_opt_rad, abs=0.03)
    assert weighted.parameters.q_per_rad2 == pytest.approx(PLANTED.q_per_rad2, rel=0.05)


def test_fit_rejects_bad_input():
    angle, velocity, torque = dynamometer_samples()
    with pytest.raises(InputError):
        fit_torque_parameters(angle[:5], velocity[:5], torque[:5])
    with pytest.raises(InputError):
        fit_torque_parameters(angle, velocity, torque[:-1])
    with pytest.raises(InputError) as caught:
        fit_torque_parameters(angle, velocity, torque, fixed={"omega_max": 30.0})
    assert caught.value.field == "omega_max"


def test_violations_flag_exactly_the_samples_above_the_surface():
    flexion = torque_parameters("elbow", "flexion")
    extension = torque_parameters("elbow", "extension")
    time = np.linspace(0.0, 0.05, 101)
    angle = 1.2 + 0.3 * time / 0.05
    velocity = 6.0 - 200.0 * time  # flexing, then extending
    torque = 150.0 * np.sin(2 * np.pi * time / 0.05)  # flexor torque, then extensor torque
    flagged = torque_limit_violations(time, angle, velocity, torque, "elbow", "flexion")

    flexor_limit = max_voluntary_torque(flexion, angle, velocity)
    extensor_limit = max_voluntary_torque(extension, angle, -velocity)
    expected = ((torque > 0) & (torque > flexor_limit)) | ((torque < 0) & (-torque > extensor_limit))
    assert np.allclose(np.sort(flagged["time_s"].to_numpy()), time[expected])
    assert set(flagged["movement"]) == {"flexion", "extension"}
    assert np.all(flagged["excess_nm"] > 0)
    assert np.allclose(flagged["torque_nm"] - flagged["max_torque_nm"], flagged["excess_nm"])
    none = torque_limit_violations(time, angle, velocity, 0.1 * torque, "elbow", "flexion")
    assert none.empty
    with pytest.raises(InputError):
        torque_limit_violations(time, angle, velocity, torque[:-1], "elbow", "flexion")


def test_surface_plot():
    angle, velocity, torque = dynamometer_samples()
    figure = plot_torque_surface(torque_parameters("shoulder", "horizontal_adduction"),
                                 data=(angle[::10], velocity[::10], torque[::10]), title="Figure 4.16")
    assert figure.axes[0].name == "3d"
    assert figure.axes[0].get_zlabel() == "maximum torque (N m)"
