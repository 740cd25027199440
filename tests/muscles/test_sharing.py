"""Force sharing: the dual Newton solve against scipy's bounded least squares, sample by sample,
where the muscles can and cannot meet the torque; the compiled steps against numpy's."""

import numpy as np
import pytest
from scipy.optimize import lsq_linear

from backhand.muscles.sharing import PENALTY, share, share_numpy


def _problems(n, units, scale, seed, joints=3):
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(n, joints, units)) * np.abs(rng.normal(size=(1, 1, units))) * 3
    b = rng.normal(size=(n, joints)) * scale
    lo = np.full((n, units), 0.2)
    lo[:, units // 2:] = 0.0
    return A, b, lo, np.ones((n, units))


@pytest.mark.parametrize("compiled", [True, False])
@pytest.mark.parametrize("scale", [0.5, 10.0])  # mostly feasible; many beyond the muscles
def test_the_solve_is_each_sample_s_bounded_least_squares(scale, compiled):
    A, b, lo, hi = _problems(60, 24, scale, 1)
    a, residual, _ = share(A, b, lo, hi, compiled=compiled)
    units = A.shape[2]
    for k in range(len(b)):
        stacked = np.vstack([np.eye(units), np.sqrt(PENALTY) * A[k]])
        target = np.concatenate([np.zeros(units), np.sqrt(PENALTY) * b[k]])
        expected = lsq_linear(stacked, target, bounds=(lo[k], hi[k]), method="bvls", tol=1e-14).x
        assert a[k] == pytest.approx(expected, abs=1e-6), k
        assert residual[k] == pytest.approx(b[k] - A[k] @ a[k], abs=1e-12)
    assert np.all(a >= lo - 1e-15) and np.all(a <= hi + 1e-15)


@pytest.mark.parametrize("compiled", [True, False])
def test_a_feasible_instant_is_met_and_least_activations_chosen(compiled):
    A, b, lo, hi = _problems(40, 24, 0.5, 2)
    a, residual, _ = share(A, b, lo, hi, compiled=compiled)
    met = np.abs(residual).max(axis=1) < 1e-3
    assert met.mean() > 0.8
    # Perturbing a met sample's activations along the torque's null space raises the sum of squares.
    k = int(np.flatnonzero(met)[0])
    null = np.linalg.svd(A[k])[2][3:]
    for direction in null[:5]:
        for step in (1e-3, -1e-3):
            moved = a[k] + step * direction
            if np.all(moved >= lo[k]) and np.all(moved <= hi[k]):
                assert np.sum(moved ** 2) >= np.sum(a[k] ** 2) - 1e-12


@pytest.mark.parametrize(("joints", "units", "scale"), [(3, 30, 0.5), (3, 30, 20.0), (2, 7, 3.0), (5, 41, 3.0),
                                                       (1, 1, 3.0)])
def test_the_compiled_steps_give_numpy_s_answer_to_rounding(joints, units, scale):
    A, b, lo, hi = _problems(80, units, scale, 3, joints)
    b[0] = 0.0  # the floor alone
    A[1] = 0.0  # units that cannot act: every activation at its floor, all the torque residual
    compiled, reference = share(A, b, lo, hi, compiled=True), share_numpy(A, b, lo, hi)
    # An infeasible sample's multipliers are its residual times the penalty (1e5): its activations
    # carry that much more rounding, so each sample is compared at 1e-12 of its multipliers' size.
    size = 1.0 + np.abs(reference[2]).max(axis=1)
    assert np.all(np.abs(compiled[0] - reference[0]).max(axis=1) <= 1e-12 * size)
    assert np.all(np.abs(compiled[1] - reference[1]).max(axis=1) <= 1e-11 * size)
    # The multipliers themselves: an infeasible sample's solve is conditioned as the penalty is large.
    assert compiled[2] == pytest.approx(reference[2], rel=1e-7, abs=1e-9)
    assert np.all(compiled[0][1] == lo[1])
    again = share(A, b, lo, hi, compiled=True)
    assert all(np.array_equal(x, y) for x, y in zip(compiled, again, strict=True))


def test_a_start_near_the_answer_gives_the_same_answer():
    A, b, lo, hi = _problems(50, 30, 2.0, 4)
    first = share(A, b, lo, hi, compiled=True)
    nearby = share(A, b * (1 + 1e-3), lo, hi, compiled=True, start=first[2])
    afresh = share(A, b * (1 + 1e-3), lo, hi, compiled=True)
    reference = share_numpy(A, b * (1 + 1e-3), lo, hi, start=first[2])
    assert nearby[0] == pytest.approx(afresh[0], abs=1e-8)
    assert nearby[0] == pytest.approx(reference[0], abs=1e-8)
    assert not np.shares_memory(nearby[2], first[2])


def test_the_compiled_steps_refuse_arrays_of_other_shapes():
    A, b, lo, hi = _problems(5, 6, 1.0, 5)
    with pytest.raises(ValueError, match="lo and hi"):
        share(A, b, lo[:, :4], hi, compiled=True)
    with pytest.raises(ValueError, match="start"):
        share(A, b, lo, hi, compiled=True, start=np.zeros((5, 2)))


def test_the_compiler_setting_picks_the_steps(monkeypatch):
    from backhand.muscles import sharing_ir

    def refused(*args, **kwargs):
        raise RuntimeError("the compiled steps ran")

    monkeypatch.setattr(sharing_ir, "share", refused)
    A, b, lo, hi = _problems(4, 6, 1.0, 6)
    monkeypatch.setenv("BACKHAND_COMPILER", "numba")  # the reference: numpy's steps
    assert np.array_equal(share(A, b, lo, hi)[0], share_numpy(A, b, lo, hi)[0])
    monkeypatch.setenv("BACKHAND_COMPILER", "llvm")
    with pytest.raises(RuntimeError, match="compiled steps ran"):
        share(A, b, lo, hi)
