"""The clamped racket's stringbed (5.6): symmetry, statics, energy, convergence, and the fast
path against the reference path."""

import numpy as np
import pytest

from backhand.components.face import GEOMETRY, LISTING_PARTICLE, POINTS, layout
from backhand.components.stringbed import rest_length_parameter
from backhand.mechanics.model import InputPlan, Ramp
from backhand.mechanics.problem import Phase, Problem, Settings, solve
from backhand.mechanics.reference import ReferenceModel
from backhand.models.rigs import FACTORIES, model
from backhand.presets.ball import friction_parameters, load_ball
from backhand.presets.racket import load_racket, racket_parameters
from backhand.simulation import experiments as rigs

KEYS = ("cor", "contact_time_ms", "peak_deflection_mm", "peak_force_n")


@pytest.mark.parametrize("row", [-1, 0, 1])
def test_mirror_image_points_give_mirror_image_results(row):
    left = rigs.stringbed_impact("lm8-75", (row, -1), 27.0)
    right = rigs.stringbed_impact("lm8-75", (row, 1), 27.0)
    for key in KEYS:
        assert left[key] == pytest.approx(right[key], rel=1e-7), key


def test_listing_pretension_typo_breaks_the_symmetry():
    left = rigs.stringbed_impact("lm8-75", (-1, -1), 27.0, overrides={"stringbed.pretension_variant": "listing"})
    right = rigs.stringbed_impact("lm8-75", (-1, 1), 27.0, overrides={"stringbed.pretension_variant": "listing"})
    assert abs(left["peak_deflection_mm"] - right["peak_deflection_mm"]) > 1e-3


def test_higher_string_tension_stiffens_the_stringbed():
    low = rigs.stringbed_impact("lm8-57", (0, 0), 25.0, overrides={"stringbed.initial_tension_n": 735.8})
    high = rigs.stringbed_impact("lm8-57", (0, 0), 25.0, overrides={"stringbed.initial_tension_n": 967.7})
    assert high["peak_deflection_mm"] < low["peak_deflection_mm"]
    assert high["contact_time_ms"] < low["contact_time_ms"]


def test_static_solve_equals_a_settled_damped_run():
    static = rigs.static_load("lm8-57", (0, 0), 10.74)["deflection_mm"]
    settled = rigs.settled_static_load("lm8-57", (0, 0), 10.74)
    assert static == pytest.approx(settled, rel=1e-4)
    heavier = rigs.static_load("lm8-57", (0, 0), 30.22)["deflection_mm"]
    assert heavier > static > 0


def test_static_load_balances_the_frame_reactions_by_hand():
    """With the weight on the centre only, the centre particle's equilibrium: its four springs'
    normal components carry m g (checked here from the solved deflections)."""
    racket = load_racket("lm8-57")
    result = rigs.static_load("lm8-57", (0, 0), 10.74)
    pos = layout({n: racket[f"stringbed.geometry.{n}"] for n in GEOMETRY})
    params = racket_parameters(racket)
    deflection = {point: -result["deflections_mm"][f"{point[0]},{point[1]}"] * 1e-3 for point in POINTS}
    centre = LISTING_PARTICLE[(0, 0)]
    total = 0.0
    for neighbour, (stiffness, a, b) in {(0, -1): ("centre_cross", 45, 44), (0, 1): ("centre_cross", 46, 45),
                                         (-1, 0): ("centre_main", 42, 45), (1, 0): ("centre_main", 45, 48)}.items():
        k = params[f"racket.stringbed.{stiffness}_stiffness_n_m"]
        rest = params[rest_length_parameter(a, b)]
        other = LISTING_PARTICLE[neighbour]
        dz = deflection[neighbour] - deflection[(0, 0)]
        span = np.hypot(pos[other][0] - pos[centre][0], pos[other][1] - pos[centre][1])
        length = np.hypot(span, dz)
        total += (k * (length - rest) + params["racket.stringbed.initial_tension_n"]) * dz / length
    weight = 10.74 * 9.81 + 0.00192 * 9.81
    assert total == pytest.approx(weight, rel=1e-6)


def test_undamped_stringbed_conserves_energy():
    racket = load_racket("lm-prestige-57")
    m = model("racket-clamped")
    params = racket_parameters(racket) | {f"ball.target.{r}_{c}": 0.0 for r, c in POINTS}
    params |= {f"ball.friction_mu.{r}_{c}": 0.0 for r, c in POINTS}
    params |= {"ball.mass_kg": 0.059, "ball.contact_stiffness_n_m": 0.0, "ball.contact_damping_ns_m": 0.0,
               "ball.in_contact": 0.0, "ball.face": 1.0, **friction_parameters(load_ball()),
               "ball.contact_couple_on_head": 0.0}
    p = m.vector_from(params)
    y0 = m.state(q={"string_0_0": -0.01, "string_1_1": 0.004})
    plan = InputPlan(constants={"gravity.x": 0.0, "gravity.y": -9.81, "gravity.z": 0.0, "ramp.ball_force": 1.0})
    out = solve(Problem(m, p, y0, plan, 0.02, settings=Settings(rtol=1e-11, atol=1e-14, sample_dt=2e-4))).outputs()
    energy = (out["kinetic_energy_j"] + out["potential_energy_j"]).to_numpy()
    assert out["kinetic_energy_j"].max() > 0.1 * energy[0]
    assert np.ptp(energy) < 1e-8 * abs(energy).max()


def test_results_converge_as_tolerances_tighten():
    loose = rigs.stringbed_impact("lm-prestige-70", (1, 0), 30.0, rtol=1e-7, atol=1e-10)
    tight = rigs.stringbed_impact("lm-prestige-70", (1, 0), 30.0, rtol=1e-10, atol=1e-13)
    for key in KEYS:
        assert loose[key] == pytest.approx(tight[key], rel=1e-4), key


def test_fast_path_agrees_with_the_reference_path():
    m = model("racket-clamped")
    reference = ReferenceModel(FACTORIES["racket-clamped"]().derive())
    racket = load_racket("lm8-57")
    ball = load_ball()
    point = (0, 1)
    params = racket_parameters(racket) | {f"ball.target.{r}_{c}": float((r, c) == point) for r, c in POINTS}
    params |= {f"ball.friction_mu.{r}_{c}": 0.3 for r, c in POINTS}
    params |= {"ball.mass_kg": ball["mass_kg"], "ball.contact_stiffness_n_m": 50000.0,
               "ball.contact_damping_ns_m": 25.0, "ball.in_contact": 1.0, "ball.face": 1.0,
               **friction_parameters(load_ball()), "ball.contact_couple_on_head": 0.0}
    p = m.vector_from(params)
    x, z = layout({n: racket[f"stringbed.geometry.{n}"] for n in GEOMETRY})[LISTING_PARTICLE[point]]
    y0 = m.state(q={"ball.x": x, "ball.z": z}, u={"ball.y": -25.0, "ball.z": 8.0})
    plan = InputPlan(ramps={"ramp.ball_force": Ramp(0.0, 1e-4)}, constants={"gravity.x": 0.0, "gravity.y": 0.0,
                                                                           "gravity.z": -9.81})
    problem = Problem(m, p, y0, plan, 0.02, phases=(Phase("contact", until="ball_leaves"),),
                      settings=Settings(rtol=1e-10, atol=1e-13, h_max=1e-4))
    fast, slow = solve(problem), solve(problem, "reference")
    assert fast.phases[0].event == slow.phases[0].event == "ball_leaves"
    assert fast.t_final == pytest.approx(slow.t_final, rel=1e-6)
    assert np.allclose(fast.final_state, slow.final_state, rtol=1e-5, atol=1e-8)
    compiled_out = m.output_frame(np.array([fast.t_final]), fast.final_state[None, :], p,
                                  problem.packed_inputs).iloc[0]
    reference_out = reference.outputs(fast.t_final, fast.final_state, p, plan)
    for name in ("ball_force_0_1_n", "kinetic_energy_j", "potential_energy_j"):
        assert compiled_out[name] == pytest.approx(reference_out[name], rel=1e-9, abs=1e-9)
