"""The problem -> solve layer: names refused, batch equals single calls, both backends agree."""

import numpy as np
import pandas as pd
import pytest

from backhand import InputError
from backhand.mechanics.model import InputPlan, results_frame
from backhand.mechanics.problem import solve, solve_batch
from backhand.simulation import experiments


@pytest.fixture(scope="module")
def impact():
    return experiments.prepare_stringbed_impact("lm8-57", (0, 0), 30.0, rtol=1e-8, atol=1e-11)


def test_misspelt_parameter_is_refused_everywhere(impact):
    with pytest.raises(InputError, match="did you mean racket.stringbed.initial_tension_n"):
        impact.problem.with_parameters({"racket.stringbed.initial_tenson_n": 800.0})
    with pytest.raises(InputError, match="not a parameter"):
        impact.problem.model.parameter_vector({**dict(zip(impact.problem.model.parameters,
                                                          impact.problem.parameters, strict=True)), "ball.colour": 1})
    with pytest.raises(InputError, match="not a parameter"):
        experiments.stringbed_impact("lm8-57", (0, 0), 30.0, overrides={"grip.radius_m": 0.02})
    with pytest.raises(InputError, match="initial_tension"):
        experiments.stringbed_impact("lm8-57", (0, 0), 30.0, overrides={"racket.stringbed.initial_tension": 1.0})


def test_a_missing_input_is_an_error_not_zero(impact):
    model = impact.problem.model
    with pytest.raises(InputError, match="gravity.z"):
        InputPlan(constants={"gravity.x": 0.0, "gravity.y": 0.0}, ramps=impact.problem.inputs.ramps).arrays(
            list(model.inputs))
    with pytest.raises(InputError, match="not an input"):
        InputPlan(constants={**impact.problem.inputs.constants, "gravity.w": 1.0},
                  ramps=impact.problem.inputs.ramps).arrays(list(model.inputs))


def test_batch_equals_single_calls(impact):
    tensions = [650.0, 735.8, 820.0, 900.0]
    sets = [{"racket.stringbed.initial_tension_n": t} for t in tensions]
    batch = solve_batch(impact.problem, sets, workers=2)
    for values, solution in zip(sets, batch, strict=True):
        single = solve(impact.problem.with_parameters(values))
        np.testing.assert_array_equal(single.final_state, solution.final_state)
        assert single.t_final == solution.t_final
    # and the values did change the impact: higher tension, shorter contact (5.6.3)
    times = [s.t_final for s in batch]
    assert all(a > b for a, b in zip(times, times[1:], strict=False))


def test_a_batch_of_problems_made_on_its_threads_is_the_batch_of_values(impact):
    sets = [{"racket.stringbed.initial_tension_n": t} for t in (650.0, 780.0, 900.0)]
    made = []

    def maker(values):
        def make():
            made.append(values)
            return impact.problem.with_parameters(values)
        return make

    lazy = solve_batch(impact.problem, [maker(v) for v in sets], workers=2)
    eager = solve_batch(impact.problem, sets, workers=2)
    assert len(made) == len(sets)
    for a, b in zip(lazy, eager, strict=True):
        np.testing.assert_array_equal(a.final_state, b.final_state)


def test_a_batch_refuses_a_bad_racket_before_any_run(impact, monkeypatch):
    from backhand.errors import InputError

    runs = []
    monkeypatch.setattr(experiments, "solve_batch", lambda *a, **k: runs.append(1))
    with pytest.raises(InputError, match="pin_from_butt"):
        experiments.stringbed_impact_batch(impact, [{"stringbed.initial_tension_n": 700.0},
                                                    {"frame.pin_from_butt_m": 5.0}])
    assert not runs


def test_summaries_from_a_batch_match_the_public_call(impact):
    overrides = [{"stringbed.initial_tension_n": 700.0}, {"stringbed.centre_main_stiffness_n_m": 1.2e5}]
    batch = experiments.stringbed_impact_batch(impact, overrides)
    for o, summary in zip(overrides, batch, strict=True):
        direct = experiments.stringbed_impact("lm8-57", (0, 0), 30.0, rtol=1e-8, atol=1e-11,
                                              overrides={f"racket.{k}": v for k, v in o.items()})
        assert summary["cor"] == pytest.approx(direct["cor"], rel=1e-12)


def test_compiled_and_reference_backends_agree_on_the_plate_and_the_stringbed(impact):
    fast, slow = solve(impact.problem), solve(impact.problem, "reference")
    assert fast.phases[0].event == slow.phases[0].event
    assert fast.t_final == pytest.approx(slow.t_final, rel=1e-5)
    assert np.allclose(fast.final_state, slow.final_state, rtol=1e-4, atol=1e-7)


def test_output_columns_are_the_output_frame():
    """Both phases of trial 36's racket (contact, then the ball in flight): the name -> array
    results a run passes inside the package hold each phase's model output frame, one after the
    other, and results_frame rebuilds the frame."""
    from backhand.simulation import trial as sim

    setup = sim.prepare(36, end_ms=10.0)
    problem = sim.racket_problem(setup, sim.chain_state_from_motion(setup.trial.motion, sim.time_grid(setup.end_s),
                                                                    setup.chain)).problem
    solution = solve(problem)
    m, plan = problem.model, problem.packed_inputs
    rows = [(solution.sample_phase == k) & solution.on_grid for k in range(len(solution.phases))]
    frame = pd.concat([m.output_frame(solution.times[r], solution.states[r], phase.parameters, plan)
                       for r, phase in zip(rows, solution.phases, strict=True) if r.any()], ignore_index=True)
    assert len(solution.phases) == 2 and all(r.any() for r in rows)
    arrays = solution.output_columns(grid_only=True)
    assert list(arrays) == list(frame.columns)
    for name, values in arrays.items():
        np.testing.assert_array_equal(values, frame[name].to_numpy(), err_msg=name)
    rebuilt = results_frame(arrays)
    assert list(rebuilt.columns) == list(frame.columns)
    np.testing.assert_array_equal(rebuilt.to_numpy(), frame.to_numpy())


def test_frames_of_the_same_names_share_labels_but_not_a_name_given_to_them():
    arrays = {"time_s": np.arange(3.0), "force_n": np.ones(3)}
    first, second = results_frame(arrays), results_frame(dict(arrays))
    assert list(first.columns) == list(second.columns) == ["time_s", "force_n"]
    first.columns.name = "quantity"
    assert second.columns.name is None and results_frame(arrays).columns.name is None
    first["extra"] = 2.0
    assert list(second.columns) == ["time_s", "force_n"]


def test_derivatives_at_many_points_are_the_one_point_derivatives(impact):
    """One compiled call for many (time, state, parameters) points, broadcast, gives the reference
    backend's derivative (sympy's own expressions) at each."""
    from backhand.mechanics.reference import reference_model

    problem = impact.problem
    reference = reference_model(problem.model)
    m, inputs = problem.model, problem.packed_inputs
    solution = solve(problem)
    states = solution.states[[0, len(solution.states) // 2, -1]]
    times = solution.times[[0, len(solution.times) // 2, -1]]
    stiffer = problem.with_parameters({"racket.stringbed.initial_tension_n": 900.0}).parameters
    parameters = np.array([problem.parameters, stiffer, problem.parameters])
    many = m.derivatives(parameters, states, inputs, times)
    for k in range(3):
        expected = reference.derivative(times[k], states[k], parameters[k], problem.inputs)
        np.testing.assert_allclose(many[k], expected, rtol=1e-9, atol=1e-9 * np.abs(expected).max())
        np.testing.assert_array_equal(m.derivative(parameters[k], states[k], inputs, times[k]), many[k])
    one_state = m.derivatives(parameters, states[1], inputs, times[1])  # the state broadcast
    assert not np.allclose(one_state[0], one_state[1])  # the tension changes the strings' accelerations
    np.testing.assert_array_equal(one_state[2], m.derivative(parameters[2], states[1], inputs, times[1]))
