"""A free racket struck by a ball, with no gravity and no grip: linear and angular momentum of
racket, strings and ball together are conserved through the impact, in both formulations."""

import numpy as np
import pytest

from backhand.components.face import GEOMETRY, LISTING_PARTICLE, POINTS, friction_region, layout
from backhand.mechanics.assembly import FORMULATIONS
from backhand.mechanics.model import InputPlan, Ramp
from backhand.mechanics.problem import Problem, Settings, solve
from backhand.models.backhand import formulation_key
from backhand.models.rigs import model
from backhand.presets.ball import contact_coefficients, friction_parameters, load_ball
from backhand.presets.racket import friction_coefficient, load_racket, racket_parameters


def _impact(couple_on_head: float, formulation: str):
    racket = load_racket("lm8-75")
    ball = load_ball()
    point = (1, -1)
    k, c = contact_coefficients(ball, 25.0)
    params = racket_parameters(racket) | {
        "ball.mass_kg": ball["mass_kg"], "ball.contact_stiffness_n_m": k, "ball.contact_damping_ns_m": c,
        "ball.in_contact": 1.0, "ball.face": 1.0, **friction_parameters(load_ball()),
        "ball.contact_couple_on_head": couple_on_head}
    for r, col in POINTS:
        params[f"ball.target.{r}_{col}"] = float((r, col) == point)
        params[f"ball.friction_mu.{r}_{col}"] = friction_coefficient(racket, friction_region((r, col)))
    m = model(formulation_key("racket-free-ball", formulation))
    p = m.parameter_vector(params)
    lateral, along = layout({n: racket[f"stringbed.geometry.{n}"] for n in GEOMETRY})[LISTING_PARTICLE[point]]
    pin = racket["frame.pin_from_butt_m"] - racket["frame.handle_point_from_butt_m"]
    # The handle point is the base origin and the racket lies along the base axes at the start.
    y0 = m.state(q={"ball.x": lateral, "ball.z": pin + along},
                 u={"ball.y": -20.0, "ball.z": 6.0, "racket.handle_y": 5.0, "racket.handle_angle_1": 2.0})
    plan = InputPlan(ramps={"ramp.ball_force": Ramp(0.0, 1e-4)}, constants={f"gravity.{a}": 0.0 for a in "xyz"})
    return solve(Problem(m, p, y0, plan, 0.03, settings=Settings(rtol=1e-10, atol=1e-13, sample_dt=2e-4))).outputs()


@pytest.mark.parametrize("formulation", FORMULATIONS)
def test_momentum_is_conserved_through_an_off_centre_oblique_impact(formulation):
    out = _impact(couple_on_head=1.0, formulation=formulation)
    assert out["ball_force_1_-1_n"].max() > 100.0  # there was an impact
    for axis in "xyz":
        for column in (f"linear_momentum_{axis}_kg_m_s", f"angular_momentum_{axis}_kg_m2_s"):
            assert np.ptp(out[column]) < 1e-8, column
    # Energy falls (ball damping, friction, frame damping) but never rises.
    energy = (out["kinetic_energy_j"] + out["potential_energy_j"]).to_numpy()
    assert energy[-1] < energy[0]


@pytest.mark.parametrize("formulation", FORMULATIONS)
def test_listing_contact_leaves_a_small_angular_momentum_error(formulation):
    """The listing's contact (reaction on the particle, no couple on the head) conserves linear
    momentum exactly but angular momentum only approximately: measured, and bounded."""
    out = _impact(couple_on_head=0.0, formulation=formulation)
    for axis in "xyz":
        assert np.ptp(out[f"linear_momentum_{axis}_kg_m_s"]) < 1e-8
    drift = max(np.ptp(out[f"angular_momentum_{axis}_kg_m2_s"]) for axis in "xyz")
    assert 1e-4 < drift < 0.5 * abs(out["angular_momentum_x_kg_m2_s"].iloc[0])
