"""The optimiser layer: Corana's simulated annealing on Corana's own test function, the modern
methods, budgets, and checkpoints that resume to the same answer."""

import math

import numpy as np
import pytest

from backhand.errors import InputError
from backhand.identification.optimise import (
    FreeParameter,
    Objective,
    SASettings,
    adjusted_step,
    optimise,
)

# Corana et al. (1987), the test function of their section 5: a paraboloid sum d_i x_i^2 with
# rectangular pits of depth set by c around a grid of spacing s; the global minimum 0 fills
# the pit |x_i| < t around the origin; the domain is |x_i| <= 1e4.
CORANA_D = np.array([1.0, 1000.0, 10.0, 100.0])


def corana(x: np.ndarray) -> np.ndarray:
    x = np.atleast_2d(x)
    d = np.resize(CORANA_D, x.shape[1])
    z = np.floor(np.abs(x / 0.2) + 0.49999) * np.sign(x) * 0.2
    in_pit = np.abs(x - z) < 0.05
    return np.where(in_pit, (0.05 * np.sign(z) + z) ** 2 * 0.15 * d, d * x**2).sum(axis=1)


def corana_objective(n: int, start: float = 1000.0) -> Objective:
    free = tuple(FreeParameter(f"x{i}", -1e4, 1e4, start) for i in range(n))
    return Objective(free, lambda X: corana(X)[:, None], lambda R: R[:, 0], fingerprint="corana")


def test_corana_function_has_its_published_shape():
    assert corana(np.zeros(4))[0] == 0.0
    assert corana(np.array([0.04, -0.04]))[0] == 0.0  # inside the central pit
    assert corana(np.array([1.0, 0.0]))[0] == pytest.approx((0.05 + 1.0) ** 2 * 0.15)  # a pit at x1 = 1
    assert corana(np.array([0.0, 0.5]))[0] == pytest.approx(1000 * 0.25)  # between pits: the paraboloid


def test_annealing_finds_the_global_minimum_of_corana_function():
    # The published domain and start far out; Corana's schedule (rT 0.85, ns 20, c 2, eps 1e-6,
    # n_eps 4) with fewer step adjustments per temperature (nt 10, against max(100, 5n)) to keep
    # the test in seconds.
    result = optimise(corana_objective(2), "sa", seed=3, max_evaluations=400_000, sa=SASettings(nt=10))
    assert result.stopped_by == "converged"
    assert result.score <= 1e-6
    assert np.all(np.abs(result.x) < 0.05)
    # The walk is local at first: the budget was not needed, but far more than one temperature was.
    assert 10_000 < result.evaluations < 400_000


def test_corana_step_adjustment_targets_half_accepted():
    assert adjusted_step(0.1, 1.0) == pytest.approx(0.1 * 3.0)  # all accepted: 1 + 2 (1 - 0.6) / 0.4
    assert adjusted_step(0.1, 0.0) == pytest.approx(0.1 / 3.0)  # none accepted
    assert adjusted_step(0.1, 0.5) == 0.1  # inside the band: unchanged
    assert adjusted_step(0.8, 1.0) == 1.0  # never wider than the box


def test_annealing_stops_by_corana_rule_on_a_flat_function():
    # Every move is accepted and scores agree: the rule stops after n_eps + 1 temperatures.
    free = (FreeParameter("a", 0.0, 1.0, 0.5),)
    flat = Objective(free, lambda X: np.ones((len(X), 1)), lambda R: R[:, 0])
    settings = SASettings(ns=5, nt=3, n_eps=4)
    result = optimise(flat, "sa", seed=0, max_evaluations=10_000, sa=settings)
    assert result.stopped_by == "converged"
    assert result.evaluations == 1 + (settings.n_eps) * settings.ns * settings.nt


@pytest.mark.parametrize("method", ["lsq", "de"])
def test_modern_methods_recover_a_planted_least_squares_minimum(method):
    planted = np.array([3.0, 0.02, 700.0])
    free = (FreeParameter("a", 1.0, 10.0, 5.0), FreeParameter("b", 1e-3, 1.0, 0.1, log=True),
            FreeParameter("c", 100.0, 2000.0, 1000.0))
    t = np.linspace(0, 1, 30)

    def model(X):
        return X[:, :1] * np.exp(-t / (X[:, 1:2] * 10)) + X[:, 2:3] * 1e-3 * t

    target = model(planted[None, :])[0]
    objective = Objective(free, lambda X: model(X) - target, lambda R: np.sqrt(np.mean(R**2, axis=1)))
    result = optimise(objective, method, seed=1, max_evaluations=20_000)
    np.testing.assert_allclose(result.x, planted, rtol=1e-3)
    assert result.score < 1e-4


def test_the_budget_is_a_hard_cap_and_the_best_point_so_far_is_returned():
    result = optimise(corana_objective(2), "sa", seed=1, max_evaluations=250)
    assert result.evaluations == 250
    assert result.stopped_by == "max-evaluations"
    assert result.score == pytest.approx(float(corana(result.x)[0]))
    assert result.score <= corana(np.array([1000.0, 1000.0]))[0]


@pytest.mark.parametrize("method", ["sa", "lsq", "de"])
def test_same_seed_same_answer(method):
    a = optimise(corana_objective(2, 300.0), method, seed=7, max_evaluations=1500)
    b = optimise(corana_objective(2, 300.0), method, seed=7, max_evaluations=1500)
    np.testing.assert_array_equal(a.x, b.x)
    assert a.history == b.history


class _Killed(Exception):
    pass


def _dies_after(objective: Objective, runs: int) -> Objective:
    """The objective of a process killed after ``runs`` model runs."""
    count = 0

    def residuals(X):
        nonlocal count
        count += len(X)
        if count > runs:
            raise _Killed
        return objective.residuals(X)

    return Objective(objective.parameters, residuals, objective.score, objective.fingerprint)


@pytest.mark.parametrize("method", ["sa", "de"])
def test_a_killed_run_resumes_from_its_checkpoint_to_the_uninterrupted_answer(tmp_path, method):
    objective = corana_objective(2, 300.0)
    whole = optimise(objective, method, seed=5, max_evaluations=3000)
    with pytest.raises(_Killed):
        optimise(_dies_after(objective, 1200), method, seed=5, max_evaluations=3000, checkpoint=tmp_path)
    with open(tmp_path / "evaluations.f64", "ab") as f:  # a record torn by the kill
        f.write(b"\x00" * 11)
    resumed = optimise(objective, method, seed=5, max_evaluations=3000, checkpoint=tmp_path)
    np.testing.assert_array_equal(resumed.x, whole.x)
    assert resumed.score == whole.score
    assert resumed.evaluations == whole.evaluations
    assert 1000 <= resumed.evaluations_replayed <= 1200  # only what was in flight was lost


def test_a_checkpoint_of_another_fit_is_refused(tmp_path):
    optimise(corana_objective(2), "sa", seed=1, max_evaluations=50, checkpoint=tmp_path)
    with pytest.raises(InputError, match="--checkpoint"):
        optimise(corana_objective(2), "sa", seed=2, max_evaluations=50, checkpoint=tmp_path)


def test_bad_settings_are_refused_with_the_option_named():
    with pytest.raises(InputError, match="--method"):
        optimise(corana_objective(2), "simplex")
    with pytest.raises(InputError, match="--max-evaluations"):
        optimise(corana_objective(2), "sa", max_evaluations=0)
    with pytest.raises(InputError, match="x"):
        FreeParameter("x", 1.0, 0.0, 0.5)
    with pytest.raises(InputError, match="outside"):
        FreeParameter("x", 0.0, 1.0, 2.0)


def test_unit_cube_mapping_round_trips_linear_and_log():
    free = (FreeParameter("a", -2.0, 6.0, 0.0), FreeParameter("b", 1e3, 1e6, 1e4, log=True))
    objective = Objective(free, lambda X: X, lambda R: R[:, 0])
    x = np.array([[2.0, 3.16227766e4], [-2.0, 1e6]])
    u = objective.to_unit(x)
    np.testing.assert_allclose(u, [[0.5, 0.5], [0.0, 1.0]], rtol=1e-9)
    np.testing.assert_allclose(objective.from_unit(u), x, rtol=1e-12)
    assert math.isclose(objective.from_unit(np.array([0.25, 0.0]))[0], 0.0)
