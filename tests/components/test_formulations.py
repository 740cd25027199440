"""The lean formulation (the default) against the reference one (``options.formulation``): the same
equations of motion handed to Kane's method in two ways, so the state derivatives agree to
round-off at any state, and every rig and trial to within the integration tolerance."""

import numpy as np
import pytest

from backhand.mechanics.model import InputPlan
from backhand.models.backhand import formulation_key
from backhand.models.rigs import model
from backhand.presets.ball import load_ball
from backhand.presets.racket import load_racket
from backhand.simulation import experiments
from backhand.simulation import trial as sim

RIG_KEYS = ("cor", "contact_time_ms", "peak_force_n", "peak_deflection_mm", "speed_out_m_s")
TRIAL_KEYS = ("mijf_n", "mpst_nm", "mfet_nm", "mwmf_n", "peak_grip_hypothenar_n", "peak_grip_thenar_n",
              "contact_time_ms")


def test_state_derivatives_agree_at_random_states_of_the_free_racket():
    lean, reference = model("racket-free-ball"), model(formulation_key("racket-free-ball", "reference"))
    assert lean.coordinates == reference.coordinates
    values = experiments.racket_values(load_racket("lm8-75"), (1, -1)) | experiments._ball_values(load_ball(), 25.0)[0]
    rng = np.random.default_rng(11)
    inputs = {"ramp.ball_force": 1.0, "gravity.x": 0.0, "gravity.y": -9.81, "gravity.z": 0.0}
    for _ in range(10):
        y = rng.normal(scale=0.05, size=2 * lean.n)
        y[lean.n:] *= 100  # speeds of metres and radians per second
        rates = []
        for m in (lean, reference):
            packed = InputPlan(constants={k: v for k, v in inputs.items() if k in m.inputs}).arrays(
                list(m.inputs))
            rates.append(m.derivative(m.parameter_vector(values), y, packed))
        scale = np.abs(rates[1][lean.n:]).max()
        np.testing.assert_allclose(rates[0], rates[1], rtol=1e-9, atol=1e-11 * scale)


def test_state_derivatives_agree_at_random_states_of_the_racket_in_a_moving_hand():
    # The hand's own motion is where the two formulations differ most (the lean one writes each
    # point in its carrier's axes and takes the springs' rates relative to the hand), so the
    # base's inputs are random too: angular velocity, acceleration, origin velocity and its rate.
    from backhand.models.backhand import model as backhand_model
    from backhand.motion.chain import chain_state_from_motion

    setup = sim.prepare(36, end_ms=2.0)
    chain = chain_state_from_motion(setup.trial.motion, sim.time_grid(0.002), setup.chain)
    problem = sim.racket_problem(setup, chain).problem
    values = dict(zip(problem.model.parameters, problem.parameters.tolist(), strict=True))
    lean, reference = backhand_model("backhand-racket"), backhand_model(formulation_key("backhand-racket", "reference"))
    assert lean.coordinates == reference.coordinates and list(lean.inputs) == list(reference.inputs)
    rng = np.random.default_rng(5)
    for _ in range(10):
        inputs = dict(zip(lean.inputs, rng.normal(scale=20.0, size=len(lean.inputs)), strict=True))
        inputs |= {name: rng.uniform() for name in inputs if name.startswith("ramp.")}
        packed = InputPlan(constants=inputs).arrays(list(lean.inputs))
        y = problem.initial_state + rng.normal(scale=0.01, size=2 * lean.n)
        y[lean.n:] += rng.normal(scale=5.0, size=lean.n)
        rates = [m.derivative(m.parameter_vector(values), y, packed) for m in (lean, reference)]
        scale = np.abs(rates[1][lean.n:]).max()
        np.testing.assert_allclose(rates[0], rates[1], rtol=1e-9, atol=1e-11 * scale)


@pytest.mark.parametrize("hold", ["clamped", "handle"])
@pytest.mark.parametrize("point, angle", [((0, 0), 0.0), ((1, -1), 20.0), ((-1, 1), -15.0)])
def test_rig_impacts_agree(hold, point, angle):
    results = [experiments.stringbed_impact("lm8-57", point, 30.0, angle, hold=hold, formulation=f)
               for f in ("lean", "reference")]
    for key in RIG_KEYS:
        assert results[0][key] == pytest.approx(results[1][key], rel=1e-6), key


@pytest.mark.parametrize("number", [1, 8, 24, 31, 36])
def test_trials_agree(number):
    summaries = [sim.simulate(sim.prepare(number, overrides={"options.formulation": f}, end_ms=20.0),
                              no_ball_baseline=False).summary for f in ("lean", "reference")]
    for key in TRIAL_KEYS:
        assert summaries[0][key] == pytest.approx(summaries[1][key], rel=1e-5), key


def test_an_unknown_formulation_is_refused():
    from backhand.errors import InputError

    with pytest.raises(InputError, match="formulation"):
        experiments.prepare_stringbed_impact("lm8-57", (0, 0), 30.0, formulation="refrence")
