"""The force sharing of :mod:`backhand.muscles.sharing`, compiled (the default).

The same method, step for step: from the bounds-free multipliers, Newton's method on the dual with
the exact line search (the kinks sorted, a binary search for the piece holding the slope's zero,
one interpolation), then the exact solve on the converged set of free units. Written one sample
at a time as LLVM IR (``mechanics.ir_builder``), because in numpy the method is bound by per-element
work on arrays of a hundred samples by thirty units, eight times over (some 3 ms a trial), while
the loops take a few hundredths of that. The Hessians (the joints' few multipliers square, positive
definite) are solved by Cholesky where numpy's LAPACK pivots, and sums run in their own order, so
the two agree to rounding, not to the bit; a test holds them to each other. ``share`` in
:mod:`backhand.muscles.sharing` stays the readable statement and the reference
(``BACKHAND_SHARING=numpy``).
"""

from __future__ import annotations

import hashlib
import math
import threading

import numpy as np

from backhand.mechanics import cache, ir_builder
from backhand.mechanics.ir_builder import Builder

# share(n, joints, units, A*, b*, lo*, hi*, rho, tolerance, iterations, has_start, lam*, a*, residual*, work*)
SIGNATURES = {"share": ("v", "iii" "pppp" "ddii" "ppp" "p")}


def _build_share(ir, module, prefix) -> None:
    g = Builder(ir, module, f"{prefix}_share", *SIGNATURES["share"])
    b = g.b
    (n, J, M, A_at, b_at, lo_at, hi_at, rho, tolerance, iterations, has_start, lam_at, a_at, residual_at,
     work_at) = g.function.args
    A_all, b_all, lo_all, hi_all = (g.pointer(a) for a in (A_at, b_at, lo_at, hi_at))
    lam_all, a_all, residual_all, work = (g.pointer(a) for a in (lam_at, a_at, residual_at, work_at))
    zero, one, infinity = g.const(0.0), g.const(1.0), g.const(math.inf)
    inverse_rho = b.fdiv(one, rho)  # np.eye(joints) / rho
    # Scratch: z, s, free (units), kinks (twice the units), H (joints squared), gradient, step, rhs, exact (joints).
    z, s, free = work, b.gep(work, [M]), b.gep(work, [b.mul(M, g.int(2))])
    kinks = b.gep(work, [b.mul(M, g.int(3))])
    H = b.gep(work, [b.mul(M, g.int(5))])
    gradient = b.gep(H, [b.mul(J, J)])
    step, rhs, exact = (b.gep(gradient, [b.mul(J, g.int(k))]) for k in (1, 2, 3))

    def add(slot, value):
        b.store(b.fadd(b.load(slot), value), slot)

    def clip(value, low, high):  # np.clip: min(max(value, low), high)
        return g.minimum(g.maximum(value, low), high)

    def moments_to_units(A, lam, out):  # out_m = sum_j A[j, m] lam_j (z = A^T lambda)
        with g.loop(M) as m:
            total = g.var(zero)
            with g.loop(J) as j:
                add(total, b.fmul(g.load(A, b.add(b.mul(j, M), m)), g.load(lam, j)))
            g.store(b.load(total), out, m)

    def free_units(lo, hi, values):  # free_m = 1 where lo < value < hi
        with g.loop(M) as m:
            value = g.load(values, m)
            inside = b.and_(b.fcmp_ordered(">", value, g.load(lo, m)), b.fcmp_ordered("<", value, g.load(hi, m)))
            g.store(b.select(inside, one, zero), free, m)

    def hessian(A, weights):  # H = I / rho + sum_m w_m A[:, m] A[:, m]^T (w None: every unit)
        with g.loop(J) as j:
            with g.loop(J) as k:
                total = g.var(b.select(b.icmp_signed("==", j, k), inverse_rho, zero))
                with g.loop(M) as m:
                    term = b.fmul(g.load(A, b.add(b.mul(j, M), m)), g.load(A, b.add(b.mul(k, M), m)))
                    add(total, term if weights is None else b.fmul(term, g.load(weights, m)))
                g.store(b.load(total), H, b.add(b.mul(j, J), k))

    def solve(out):  # H out = rhs by Cholesky (H is overwritten by its factor, lower triangle)
        with g.loop(J) as j:
            with g.loop(J, j) as i:
                total = g.var(g.load(H, b.add(b.mul(i, J), j)))
                with g.loop(j) as k:
                    b.store(b.fsub(b.load(total), b.fmul(g.load(H, b.add(b.mul(i, J), k)),
                                                         g.load(H, b.add(b.mul(j, J), k)))), total)
                diagonal = b.icmp_signed("==", i, j)
                with b.if_else(diagonal) as (on, below):
                    with on:
                        g.store(g.call("sqrt", b.load(total)), H, b.add(b.mul(j, J), j))
                    with below:
                        g.store(b.fdiv(b.load(total), g.load(H, b.add(b.mul(j, J), j))), H, b.add(b.mul(i, J), j))
        with g.loop(J) as i:  # forward: L y = rhs
            total = g.var(g.load(rhs, i))
            with g.loop(i) as k:
                b.store(b.fsub(b.load(total), b.fmul(g.load(H, b.add(b.mul(i, J), k)), g.load(out, k))), total)
            g.store(b.fdiv(b.load(total), g.load(H, b.add(b.mul(i, J), i))), out, i)
        with g.loop(J) as r:  # backward: L^T x = y
            i = b.sub(b.sub(J, g.int(1)), r)
            total = g.var(g.load(out, i))
            with g.loop(J, b.add(i, g.int(1))) as k:
                b.store(b.fsub(b.load(total), b.fmul(g.load(H, b.add(b.mul(k, J), i)), g.load(out, k))), total)
            g.store(b.fdiv(b.load(total), g.load(H, b.add(b.mul(i, J), i))), out, i)

    def dot(x, y):
        total = g.var(zero)
        with g.loop(J) as j:
            add(total, b.fmul(g.load(x, j), g.load(y, j)))
        return b.load(total)

    with g.loop(n) as sample:
        A = b.gep(A_all, [b.mul(sample, b.mul(J, M))])
        bs, lam, residual = (b.gep(p, [b.mul(sample, J)]) for p in (b_all, lam_all, residual_all))
        lo, hi, a = (b.gep(p, [b.mul(sample, M)]) for p in (lo_all, hi_all, a_all))

        def slope(t, c0, c1):
            """The dual's derivative along the step at length t: c0 + t c1 + sum_m s_m clip(z_m + t s_m)."""
            total = g.var(b.fadd(c0, b.fmul(t, c1)))
            with g.loop(M) as m:
                sm = g.load(s, m)
                add(total, b.fmul(sm, clip(b.fadd(g.load(z, m), b.fmul(t, sm)), g.load(lo, m), g.load(hi, m))))
            return b.load(total)

        with b.if_then(b.icmp_signed("==", has_start, g.int(0))):  # the bounds-free answer: every unit free
            hessian(A, None)
            with g.loop(J) as j:
                g.store(g.load(bs, j), rhs, j)
            solve(lam)
        scale = g.var(one)
        with g.loop(J) as j:
            scale_value = g.maximum(b.load(scale), g.call("fabs", g.load(bs, j)))
            b.store(scale_value, scale)
        threshold = b.fmul(tolerance, b.load(scale))
        active = g.var(g.int(1))
        with g.loop(iterations):
            with b.if_then(b.icmp_signed("!=", b.load(active), g.int(0))):
                moments_to_units(A, lam, z)
                largest = g.var(zero)
                with g.loop(J) as j:
                    total = g.var(b.fsub(b.fdiv(g.load(lam, j), rho), g.load(bs, j)))
                    with g.loop(M) as m:
                        add(total, b.fmul(g.load(A, b.add(b.mul(j, M), m)), clip(g.load(z, m), g.load(lo, m),
                                                                                  g.load(hi, m))))
                    g.store(b.load(total), gradient, j)
                    b.store(g.maximum(b.load(largest), g.call("fabs", b.load(total))), largest)
                with b.if_else(b.fcmp_ordered("<", b.load(largest), threshold)) as (converged, newton):
                    with converged:
                        b.store(g.int(0), active)
                    with newton:
                        free_units(lo, hi, z)
                        hessian(A, free)
                        with g.loop(J) as j:
                            g.store(g.load(gradient, j), rhs, j)
                        solve(step)
                        with g.loop(J) as j:
                            g.store(b.fsub(zero, g.load(step, j)), step, j)
                        # -- the exact line search (sharing._exact_step) --
                        moments_to_units(A, step, s)
                        c0 = b.fsub(b.fdiv(dot(lam, step), rho), dot(bs, step))
                        step_step = dot(step, step)
                        c1 = b.fdiv(step_step, rho)
                        count = g.var(g.int(0))
                        with g.loop(M) as m:
                            zm, sm = g.load(z, m), g.load(s, m)
                            for bound in (lo, hi):
                                kink = b.fdiv(b.fsub(g.load(bound, m), zm), sm)
                                kept = b.and_(b.fcmp_ordered(">", kink, zero), b.fcmp_ordered("<", kink, infinity))
                                with b.if_then(kept):
                                    g.store(kink, kinks, b.load(count))
                                    b.store(b.add(b.load(count), g.int(1)), count)
                        K = b.load(count)
                        with g.loop(K, 1) as i:  # insertion sort: a few dozen kinks
                            key = g.load(kinks, i)
                            place = g.var(i)

                            def shifting():
                                p = b.load(place)
                                positive = b.icmp_signed(">", p, g.int(0))
                                safe = b.select(positive, b.sub(p, g.int(1)), g.int(0))
                                return b.and_(positive, b.fcmp_ordered(">", g.load(kinks, safe), key))

                            with g.while_(shifting):
                                p = b.load(place)
                                g.store(g.load(kinks, b.sub(p, g.int(1))), kinks, p)
                                b.store(b.sub(p, g.int(1)), place)
                            g.store(key, kinks, b.load(place))
                        low, high = g.var(g.int(0)), g.var(K)
                        with g.while_(lambda: b.icmp_signed("<", b.load(low), b.load(high))):
                            middle = b.sdiv(b.add(b.load(low), b.load(high)), g.int(2))
                            rising = b.fcmp_ordered(">=", slope(g.load(kinks, middle), c0, c1), zero)
                            b.store(b.select(rising, middle, b.load(high)), high)
                            b.store(b.select(rising, b.load(low), b.add(middle, g.int(1))), low)
                        found = b.load(low)
                        t0 = b.select(b.icmp_signed(">", found, g.int(0)),
                                      g.load(kinks, b.select(b.icmp_signed(">", found, g.int(0)),
                                                             b.sub(found, g.int(1)), g.int(0))), zero)
                        d0 = slope(t0, c0, c1)
                        length = g.var(zero)
                        with b.if_else(b.icmp_signed("<", found, K)) as (inside, beyond):
                            with inside:
                                t1 = g.load(kinks, found)
                                d1 = slope(t1, c0, c1)
                                between = b.fsub(t0, b.fdiv(b.fmul(d0, b.fsub(t1, t0)), b.fsub(d1, d0)))
                                finite = b.fcmp_ordered("<", g.call("fabs", between), infinity)
                                b.store(b.select(finite, between, t1), length)
                            with beyond:  # every unit the step moves at a bound: the slope grows as |step|^2 / rho
                                b.store(b.fsub(t0, b.fdiv(b.fmul(d0, rho), g.maximum(step_step, g.const(1e-300)))),
                                        length)
                        with g.loop(J) as j:
                            g.store(b.fadd(g.load(lam, j), b.fmul(b.load(length), g.load(step, j))), lam, j)
        # -- the exact solve on the converged set (sharing._settle) --
        moments_to_units(A, lam, z)
        free_units(lo, hi, z)
        with g.loop(J) as j:
            total = g.var(g.load(bs, j))
            with g.loop(M) as m:
                held = b.select(b.fcmp_ordered("!=", g.load(free, m), zero), zero,
                                clip(g.load(z, m), g.load(lo, m), g.load(hi, m)))
                b.store(b.fsub(b.load(total), b.fmul(g.load(A, b.add(b.mul(j, M), m)), held)), total)
            g.store(b.load(total), rhs, j)
        hessian(A, free)
        solve(exact)
        moments_to_units(A, exact, s)
        same = g.var(g.ir.Constant(g.ir.IntType(1), 1))
        with g.loop(M) as m:
            value = g.load(s, m)
            inside = b.and_(b.fcmp_ordered(">", value, g.load(lo, m)), b.fcmp_ordered("<", value, g.load(hi, m)))
            was = b.fcmp_ordered("!=", g.load(free, m), zero)
            b.store(b.and_(b.load(same), b.icmp_unsigned("==", inside, was)), same)
        with b.if_then(b.load(same)):
            with g.loop(J) as j:
                g.store(g.load(exact, j), lam, j)
        moments_to_units(A, lam, z)
        with g.loop(M) as m:
            g.store(clip(g.load(z, m), g.load(lo, m), g.load(hi, m)), a, m)
        with g.loop(J) as j:
            total = g.var(zero)
            with g.loop(M) as m:
                add(total, b.fmul(g.load(A, b.add(b.mul(j, M), m)), g.load(a, m)))
            g.store(b.fsub(g.load(bs, j), b.load(total)), residual, j)
    b.ret_void()


def translate(prefix: str) -> str:
    """The sharing module's LLVM IR, its entry point named ``{prefix}_share``."""
    import llvmlite.ir as ir

    module = ir.Module(name=prefix)
    _build_share(ir, module, prefix)
    return str(module)


def symbol_prefix() -> str:
    sources = ["muscles/sharing_ir.py", "mechanics/ir_builder.py", "mechanics/kernels.py"]
    return f"backhand_sharing_{hashlib.sha256(cache.source_digest(sources).encode()).hexdigest()[:16]}"


_ENTRY: list = []
_GUARD = threading.Lock()


def share(A: np.ndarray, b: np.ndarray, lo: np.ndarray, hi: np.ndarray, *, rho: float, iterations: int,
          tolerance: float, start: np.ndarray | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`backhand.muscles.sharing.share`'s arguments and results, compiled."""
    with _GUARD:
        if not _ENTRY:
            _ENTRY.append(ir_builder.load(symbol_prefix(), translate, SIGNATURES)["share"])
    A, b, lo, hi = (np.ascontiguousarray(x, dtype=float) for x in (A, b, lo, hi))
    n, joints, units = A.shape
    lam = np.zeros((n, joints)) if start is None else np.array(start, dtype=float)
    activation, residual = np.empty((n, units)), np.empty((n, joints))
    work = np.empty(5 * units + joints * joints + 4 * joints)
    _ENTRY[0](n, joints, units, A.ctypes.data, b.ctypes.data, lo.ctypes.data, hi.ctypes.data, float(rho),
              float(tolerance), int(iterations), int(start is not None), lam.ctypes.data, activation.ctypes.data,
              residual.ctypes.data, work.ctypes.data)
    return activation, residual, lam
