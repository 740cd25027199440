"""The suspended two-part frame (5.4): linearised modes against the closed form, the simulated
hammer test against the linearised modes, and energy conservation without damping."""

import numpy as np
import pytest

from backhand.components.frame import frame_parameters
from backhand.mechanics.model import InputPlan
from backhand.mechanics.problem import Problem, Settings, solve
from backhand.models.rigs import model
from backhand.presets.racket import RACKETS, load_racket
from backhand.simulation import experiments as rigs

FREE = InputPlan(constants={"hammer.force_n": 0.0, **{f"gravity.{a}": 0.0 for a in "xyz"}})  # no blow, no gravity


@pytest.mark.parametrize("name", RACKETS)
def test_linearised_modes_match_the_two_body_closed_form(name):
    linear = rigs.frame_linear_modes(name)
    analytic = rigs.two_body_modes(load_racket(name))
    for key, value in analytic.items():
        assert linear[key] == pytest.approx(value, rel=1e-6), key


@pytest.mark.parametrize("mode", ["out_of_plane", "in_plane"])
def test_hammer_spectrum_peaks_at_the_linearised_frequency(mode):
    linear = rigs.frame_linear_modes("lm8-57")
    hammer = rigs.hammer_test("lm8-57", mode)
    assert hammer["peak_hz"] == pytest.approx(linear[f"{mode}_hz"], abs=1.0)
    assert hammer["half_life_ms"] == pytest.approx(linear[f"{mode}_half_life_ms"], rel=0.05)


def test_stiffer_frame_vibrates_faster():
    soft = rigs.frame_linear_modes("lm8-57")
    stiff = rigs.frame_linear_modes("lm8-57", {"frame.out_of_plane_stiffness_nm_rad": 2150.0})
    assert stiff["out_of_plane_hz"] == pytest.approx(soft["out_of_plane_hz"] * np.sqrt(2), rel=1e-3)


def test_undamped_free_frame_conserves_energy_and_momentum():
    racket = load_racket("lm-prestige-57", {"frame.out_of_plane_damping_nms_rad": 0.0,
                                             "frame.in_plane_damping_nms_rad": 0.0, "frame.torque_axes": "joint"})
    m = model("frame-suspended")
    p = m.parameter_vector(frame_parameters(racket) | {f"hammer.direction_{i}": 0.0 for i in (1, 2, 3)})
    # Start bent in both planes, spinning and drifting: a general free motion.
    y0 = m.state(q={"racket.bend_out_of_plane": 0.01, "racket.bend_in_plane": -0.004},
                 u={"racket.handle_angle_1": 3.0, "racket.handle_angle_3": -1.0, "racket.handle_x": 2.0})
    out = solve(Problem(m, p, y0, FREE, 0.05, settings=Settings(rtol=1e-10, atol=1e-12, sample_dt=1e-3))).outputs()
    energy = out["kinetic_energy_j"] + out["potential_energy_j"]
    assert np.ptp(energy) < 1e-7 * energy.iloc[0]
    assert out["potential_energy_j"].max() > 1e-3  # there was vibration energy to conserve
    for axis in "xyz":
        for column in (f"linear_momentum_{axis}_kg_m_s", f"angular_momentum_{axis}_kg_m2_s"):
            assert np.ptp(out[column]) < 1e-8


def test_listing_torque_axes_are_conservative_for_one_bending_plane():
    racket = load_racket("lm-prestige-57", {"frame.out_of_plane_damping_nms_rad": 0.0,
                                             "frame.in_plane_damping_nms_rad": 0.0})
    m = model("frame-suspended")
    p = m.parameter_vector(frame_parameters(racket) | {f"hammer.direction_{i}": 0.0 for i in (1, 2, 3)})
    y0 = m.state(q={"racket.bend_in_plane": -0.01}, u={"racket.handle_x": 2.0})
    out = solve(Problem(m, p, y0, FREE, 0.05, settings=Settings(rtol=1e-10, atol=1e-12, sample_dt=1e-3))).outputs()
    energy = out["kinetic_energy_j"] + out["potential_energy_j"]
    assert np.ptp(energy) < 1e-8 * energy.iloc[0]
