"""The straight-line solve a model's kernel ends with (``codegen.solve_lines``) against numpy's, on
random symmetric positive-definite matrices with the sparsity patterns the models have, and the
elimination order it takes."""

import math

import numpy as np
import pytest

from backhand.mechanics.codegen import elimination_order, solve_lines


def _arrow(n_dense: int, n_leaves: int, loose: int) -> list[tuple[int, int]]:
    """A racket-like pattern: leaves (string particles) coupled to a dense block (the frame) only,
    and ``loose`` coordinates coupled to nothing (the ball); leaves listed after the block."""
    dense = range(n_dense)
    leaves = range(n_dense, n_dense + n_leaves)
    entries = [(i, j) for i in dense for j in dense if i <= j]
    entries += [(i, leaf) for i in dense for leaf in leaves] + [(leaf, leaf) for leaf in leaves]
    entries += [(k, k) for k in range(n_dense + n_leaves, n_dense + n_leaves + loose)]
    return entries


def _solve(n: int, entries, matrix: np.ndarray, force: np.ndarray) -> np.ndarray:
    names = {"math": math} | {f"mass_{i}_{j}": matrix[i, j] for i, j in entries}
    names |= {f"force_{i}": force[i] for i in range(n)}
    exec("\n".join(line.strip() for line in solve_lines(n, entries)), names)
    return np.array([names[f"accel_{i}"] for i in range(n)])


def _random_spd(n: int, entries, rng) -> np.ndarray:
    matrix = np.zeros((n, n))
    for i, j in entries:
        matrix[i, j] = matrix[j, i] = rng.normal()
    return matrix + (np.abs(matrix).sum(axis=1).max() + 1.0) * np.eye(n)  # diagonally dominant


@pytest.mark.parametrize("pattern", ["racket", "dense", "random"])
def test_the_solve_equals_numpy(pattern):
    rng = np.random.default_rng(3)
    if pattern == "racket":
        n, entries = 20, _arrow(8, 9, 3)
    elif pattern == "dense":
        n = 6
        entries = [(i, j) for i in range(n) for j in range(i, n)]
    else:
        n = 12
        entries = sorted({(i, i) for i in range(n)} | {tuple(sorted(rng.choice(n, 2, replace=False)))
                                                        for _ in range(15)})
    for _ in range(5):
        matrix, force = _random_spd(n, entries, rng), rng.normal(size=n)
        np.testing.assert_allclose(_solve(n, entries, matrix, force), np.linalg.solve(matrix, force),
                                   rtol=1e-12, atol=1e-14)


def test_the_order_creates_no_fill_on_the_racket_pattern():
    entries = _arrow(8, 9, 3)
    order = elimination_order(20, entries)
    assert set(order[:8]) <= set(range(8, 20))  # particles and ball go before the frame's block
    factors = [line for line in solve_lines(20, entries) if line.split("=")[0].strip().startswith("chol_")]
    # No fill: the factor has a nonzero exactly where the matrix has one off the diagonal.
    assert len(factors) == sum(1 for i, j in entries if i != j)
    # while eliminating the frame first (the listed order) would fill the particles' block
    assert len(_natural_order_factors(entries)) > len(factors)


def _natural_order_factors(entries):
    """The factor's nonzeros in the order the coordinates are listed (frame first)."""
    coupled = {i: set() for i in range(20)}
    for i, j in entries:
        if i != j:
            coupled[i].add(j)
            coupled[j].add(i)
    out = []
    for k in range(20):
        later = {a for a in coupled[k] if a > k}
        out += [(a, k) for a in later]
        for a in later:
            coupled[a] |= later - {a}
    return out
