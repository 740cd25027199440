"""Force sharing at every instant: the activations ``a`` (between a floor and 1) whose muscle
moments ``A a + p`` equal the net joint torques ``tau``, least ``sum a^2`` (static optimisation
with squared activations, the criterion of De Groote et al. 2016 among others).

The equality is a stiff penalty, ``min 1/2 |a|^2 + rho/2 |A a - b|^2`` over the box, so that an
instant the muscles cannot meet gets the best they can do and its residual, reported, not hidden.
Its dual in the joints' few multipliers ``lambda`` is smooth, convex and piecewise quadratic:
``a = clip(A^T lambda, lo, hi)`` and ``lambda / rho + A a - b = 0``. Solved for all samples at
once by Newton's method with an exact line search (the dual's slope along a step is piecewise
linear, its kinks where a unit meets a bound, so the search is a sort and one interpolation).
Written here because the run solves some three hundred of these tiny problems per trial and no
maintained library batches box-constrained QPs; a QP solver per sample would cost a thousand
times more. The tests hold it to scipy's bounded least squares. By default the same steps run
compiled, one sample at a time (:mod:`backhand.muscles.sharing_ir`, about six times faster); the
numpy statement below is the reference, and what ``BACKHAND_COMPILER=numba`` runs.
"""

from __future__ import annotations

import numpy as np

PENALTY = 1e5  # rho, per (N m)^2: a feasible instant's residual is lambda / rho, some 1e-5 N m


def _slope(z, s, step_lam, step_b, step_step, lo, hi, rho, t):
    """The dual's derivative along a step at step lengths ``t`` (n,): ``z = A^T lambda`` and
    ``s = A^T step`` per unit, the rest its dot products."""
    a = np.clip(z + t[:, None] * s, lo, hi)
    return step_lam / rho - step_b + t * step_step / rho + np.sum(s * a, axis=1)


def _exact_step(lam, step, A, b, lo, hi, rho, z):
    """The step length minimising the dual along ``step``, per sample: the slope is monotone and
    piecewise linear with its kinks where a unit meets a bound, so a binary search over the
    sorted kinks finds the piece holding the zero, and the zero is interpolated on it. ``z`` is
    ``A^T lam`` per sample."""
    s = np.einsum("njm,nj->nm", A, step)
    dots = (np.sum(lam * step, axis=1), np.sum(b * step, axis=1), np.sum(step * step, axis=1))
    slope = lambda t: _slope(z, s, *dots, lo, hi, rho, t)  # noqa: E731
    with np.errstate(divide="ignore", invalid="ignore"):
        kinks = np.concatenate([(lo - z) / s, (hi - z) / s], axis=1)
    kinks = np.sort(np.where(np.isfinite(kinks) & (kinks > 0), kinks, np.inf), axis=1)
    count = np.isfinite(kinks).sum(axis=1)
    rows = np.arange(len(lam))
    low, high = np.zeros(len(lam), dtype=int), count  # the first kink with a rising slope is in [low, high]
    while np.any(low < high):
        middle = (low + high) // 2
        probe = np.where(low < high, kinks[rows, np.minimum(middle, kinks.shape[1] - 1)], 0.0)
        rising = slope(np.where(np.isfinite(probe), probe, 0.0)) >= 0
        searching = low < high
        high = np.where(searching & rising, middle, high)
        low = np.where(searching & ~rising, middle + 1, low)
    t0 = np.where(low > 0, kinks[rows, np.maximum(low - 1, 0)], 0.0)
    d0 = slope(t0)
    inside = low < count
    t1 = np.where(inside, kinks[rows, np.minimum(low, kinks.shape[1] - 1)], t0)
    t1 = np.where(np.isfinite(t1), t1, t0)
    d1 = slope(t1)
    with np.errstate(divide="ignore", invalid="ignore"):
        between = t0 - d0 * (t1 - t0) / (d1 - d0)
    # Past the last kink every unit the step moves is at a bound: the slope grows as |step|^2 / rho.
    beyond = t0 - d0 * rho / np.maximum(dots[2], 1e-300)
    return np.where(inside, np.where(np.isfinite(between), between, t1), beyond)


def share(A: np.ndarray, b: np.ndarray, lo: np.ndarray, hi: np.ndarray, *, rho: float = PENALTY,
          iterations: int = 40, tolerance: float = 1e-7, start: np.ndarray | None = None,
          compiled: bool | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``A`` (n, joints, units): each unit's moment per unit activation; ``b`` (n, joints): the
    torque the activations must make; ``lo``, ``hi`` (n, units). Returns the activations (n, units),
    the residual torque ``b - A a`` (n, joints) and the multipliers (``start`` for a nearby
    problem). ``compiled``: the compiled steps (None: unless ``BACKHAND_COMPILER=numba``) or numpy's."""
    if compiled if compiled is not None else _compiled_by_default():
        from backhand.muscles import sharing_ir

        return sharing_ir.share(A, b, lo, hi, rho=rho, iterations=iterations, tolerance=tolerance, start=start)
    return share_numpy(A, b, lo, hi, rho=rho, iterations=iterations, tolerance=tolerance, start=start)


def load_compiled() -> None:
    """Load (on a first run compile, about half a second) the compiled steps, where they are used:
    called before a run's threads start, as the models are."""
    if _compiled_by_default():
        from backhand.muscles import sharing_ir

        sharing_ir.entry()


def _compiled_by_default() -> bool:
    from backhand.mechanics import kernels

    return kernels.compiler() == "llvm"


def share_numpy(A: np.ndarray, b: np.ndarray, lo: np.ndarray, hi: np.ndarray, *, rho: float = PENALTY,
                iterations: int = 40, tolerance: float = 1e-7, start: np.ndarray | None = None
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`share` in numpy, all samples at once (the reference)."""
    n, joints, _ = A.shape
    eye = np.eye(joints) / rho
    # From the bounds-free answer (a = A^T lambda, every unit free), or a nearby problem's: most
    # samples are then a step or two from their own.
    lam = (np.linalg.solve(eye + np.einsum("njm,nkm->njk", A, A), b[..., None])[..., 0] if start is None
           else start.copy())
    todo = np.arange(n)
    for _ in range(iterations):
        Ak, bk, lk = A[todo], b[todo], lam[todo]
        z = np.einsum("njm,nj->nm", Ak, lk)
        a = np.clip(z, lo[todo], hi[todo])
        gradient = lk / rho - bk + np.einsum("njm,nm->nj", Ak, a)
        done = np.max(np.abs(gradient), axis=1) < tolerance * np.maximum(1.0, np.abs(bk).max(axis=1))
        todo, Ak, bk, lk, gradient, z = (x[~done] for x in (todo, Ak, bk, lk, gradient, z))
        if not len(todo):
            break
        lo_k, hi_k = lo[todo], hi[todo]
        free = ((z > lo_k) & (z < hi_k)).astype(float)
        hessian = eye + np.einsum("njm,nm,nkm->njk", Ak, free, Ak)
        step = -np.linalg.solve(hessian, gradient[..., None])[..., 0]
        t = _exact_step(lk, step, Ak, bk, lo_k, hi_k, rho, z)
        lam[todo] = lk + t[:, None] * step
    lam = _settle(lam, A, b, lo, hi, rho)
    a = np.clip(np.einsum("njm,nj->nm", A, lam), lo, hi)
    return a, b - np.einsum("njm,nm->nj", A, a), lam


def _settle(lam, A, b, lo, hi, rho):
    """The multipliers solved exactly on the converged set of free units (one linear solve), where
    that leaves the set unchanged: the answer then depends on the problem, not on the iterations'
    path (two runs whose inputs differ by rounding give activations that differ by rounding)."""
    z = np.einsum("njm,nj->nm", A, lam)
    free = (z > lo) & (z < hi)
    held = np.where(free, 0.0, np.clip(z, lo, hi))
    hessian = np.eye(A.shape[1]) / rho + np.einsum("njm,nm,nkm->njk", A, free.astype(float), A)
    exact = np.linalg.solve(hessian, (b - np.einsum("njm,nm->nj", A, held))[..., None])[..., 0]
    z_exact = np.einsum("njm,nj->nm", A, exact)
    same = np.all(((z_exact > lo) & (z_exact < hi)) == free, axis=1)
    return np.where(same[:, None], exact, lam)
