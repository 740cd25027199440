"""The force sharing of :mod:`backhand.muscles.sharing`, compiled (the default).

The same method, step for step: from the bounds-free multipliers, Newton's method on the dual with
the exact line search (the two kinks either side of the slope's zero, one interpolation), then the
exact solve on the converged set of free units. Written one sample at a time as LLVM IR
(``mechanics.ir_builder``), because in numpy the method is bound by per-element
work on arrays of a hundred samples by thirty units, eight times over (some 3 ms a trial), and the
loops take about a sixth of that. The Hessians (the joints' few multipliers square, positive
definite) are solved by Cholesky where numpy's LAPACK pivots, and sums run in their own order, so
the two agree to rounding, not to the bit; a test holds them to each other.
:func:`backhand.muscles.sharing.share_numpy` stays the readable statement and the reference (what
``BACKHAND_COMPILER=numba`` runs).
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


class _Functions:
    """The sharing's IR: a few internal functions (one sample's linear algebra and line search) and
    the entry point looping over the samples."""

    def __init__(self, ir, prefix):
        self.ir, self.prefix = ir, prefix
        self.module = ir.Module(name=prefix)
        self.units = self._units()
        self.free_units = self._free_units()
        self.hessian = self._hessian()
        self.solve = self._solve()
        self.slope = self._slope()
        self.line_search = self._line_search()
        self._share()

    def _internal(self, name, result, arguments):
        g = Builder(self.ir, self.module, f"{self.prefix}_{name}", result, arguments)
        g.function.linkage = "internal"
        return g

    @staticmethod
    def _add(g, slot, value):
        g.b.store(g.b.fadd(g.b.load(slot), value), slot)

    @staticmethod
    def _clip(g, value, low, high):  # np.clip: min(max(value, low), high)
        return g.minimum(g.maximum(value, low), high)

    @staticmethod
    def _element(g, matrix, row, column, columns):  # matrix[row, column] of a row-major block
        return g.load(matrix, g.b.add(g.b.mul(row, columns), column))

    def _units(self):
        # units(A*, x*, out*, J, M): out_m = sum_j A[j, m] x_j (z = A^T lambda)
        g = self._internal("units", "v", "pppii")
        b = g.b
        A, x, out = (g.pointer(a) for a in g.function.args[:3])
        J, M = g.function.args[3:]
        with g.loop(M) as m:
            total = g.var(g.const(0.0))
            with g.loop(J) as j:
                self._add(g, total, b.fmul(self._element(g, A, j, m, M), g.load(x, j)))
            g.store(b.load(total), out, m)
        b.ret_void()
        return g.function

    def _free_units(self):
        # free_units(lo*, hi*, values*, free*, M): free_m = 1.0 where lo_m < value_m < hi_m, else 0.0
        g = self._internal("free_units", "v", "ppppi")
        b = g.b
        lo, hi, values, free = (g.pointer(a) for a in g.function.args[:4])
        with g.loop(g.function.args[4]) as m:
            value = g.load(values, m)
            inside = b.and_(b.fcmp_ordered(">", value, g.load(lo, m)), b.fcmp_ordered("<", value, g.load(hi, m)))
            g.store(b.select(inside, g.const(1.0), g.const(0.0)), free, m)
        b.ret_void()
        return g.function

    def _hessian(self):
        # hessian(A*, weights*, every, H*, J, M, 1/rho): H = I / rho + sum_m w_m A[:, m] A[:, m]^T,
        # w_m 1 for every unit where ``every`` is nonzero
        g = self._internal("hessian", "v", "ppipiid")
        b = g.b
        A_at, weights_at, every, H_at, J, M, inverse_rho = g.function.args
        A, weights, H = g.pointer(A_at), g.pointer(weights_at), g.pointer(H_at)
        weighted = b.icmp_signed("==", every, g.int(0))
        with g.loop(J) as j:
            with g.loop(J) as k:
                total = g.var(b.select(b.icmp_signed("==", j, k), inverse_rho, g.const(0.0)))
                with g.loop(M) as m:
                    term = b.fmul(self._element(g, A, j, m, M), self._element(g, A, k, m, M))
                    self._add(g, total, b.select(weighted, b.fmul(term, g.load(weights, m)), term))
                g.store(b.load(total), H, b.add(b.mul(j, J), k))
        b.ret_void()
        return g.function

    def _solve(self):
        # solve(H*, rhs*, out*, J): H out = rhs by Cholesky, H overwritten by its factor (lower triangle).
        # H is I / rho plus a sum of squares: symmetric and positive definite.
        g = self._internal("solve", "v", "pppi")
        b = g.b
        H, rhs, out = (g.pointer(a) for a in g.function.args[:3])
        J = g.function.args[3]
        with g.loop(J) as j:
            with g.loop(J, j) as i:
                total = g.var(self._element(g, H, i, j, J))
                with g.loop(j) as k:
                    b.store(b.fsub(b.load(total), b.fmul(self._element(g, H, i, k, J), self._element(g, H, j, k, J))),
                            total)
                with b.if_else(b.icmp_signed("==", i, j)) as (diagonal, below):
                    with diagonal:
                        g.store(g.call("sqrt", b.load(total)), H, b.add(b.mul(j, J), j))
                    with below:
                        g.store(b.fdiv(b.load(total), self._element(g, H, j, j, J)), H, b.add(b.mul(i, J), j))
        with g.loop(J) as i:  # forward: L y = rhs
            total = g.var(g.load(rhs, i))
            with g.loop(i) as k:
                b.store(b.fsub(b.load(total), b.fmul(self._element(g, H, i, k, J), g.load(out, k))), total)
            g.store(b.fdiv(b.load(total), self._element(g, H, i, i, J)), out, i)
        with g.loop(J) as r:  # backward: L^T x = y
            i = b.sub(b.sub(J, g.int(1)), r)
            total = g.var(g.load(out, i))
            with g.loop(J, b.add(i, g.int(1))) as k:
                b.store(b.fsub(b.load(total), b.fmul(self._element(g, H, k, i, J), g.load(out, k))), total)
            g.store(b.fdiv(b.load(total), self._element(g, H, i, i, J)), out, i)
        b.ret_void()
        return g.function

    def _slope(self):
        # slope(t, c0, c1, z*, s*, lo*, hi*, M): the dual's derivative along a step at length t,
        # c0 + t c1 + sum_m s_m clip(z_m + t s_m, lo_m, hi_m)  (sharing._slope)
        g = self._internal("slope", "d", "dddppppi")
        b = g.b
        t, c0, c1, *addresses, M = g.function.args
        z, s, lo, hi = (g.pointer(a) for a in addresses)
        total = g.var(b.fadd(c0, b.fmul(t, c1)))
        with g.loop(M) as m:
            sm = g.load(s, m)
            moved = self._clip(g, b.fadd(g.load(z, m), b.fmul(t, sm)), g.load(lo, m), g.load(hi, m))
            self._add(g, total, b.fmul(sm, moved))
        b.ret(b.load(total))
        return g.function

    def _line_search(self):
        # line_search(lam*, step*, b*, A*, z*, s*, lo*, hi*, kinks*, J, M, rho): the step length
        # minimising the dual along ``step`` (sharing._exact_step); z = A^T lam, s is filled with A^T step
        g = self._internal("line_search", "d", "ppppppppp" "iid")
        b = g.b
        lam_at, step_at, b_at, A_at, z_at, s_at, lo_at, hi_at, kinks_at, J, M, rho = g.function.args
        lam, step, bs, z, s, lo, hi, kinks = (g.pointer(a) for a in (lam_at, step_at, b_at, z_at, s_at, lo_at, hi_at,
                                                                   kinks_at))
        zero, infinity = g.const(0.0), g.const(math.inf)
        b.call(self.units, [A_at, step_at, s_at, J, M])

        def dot(x, y):
            total = g.var(zero)
            with g.loop(J) as j:
                self._add(g, total, b.fmul(g.load(x, j), g.load(y, j)))
            return b.load(total)

        c0 = b.fsub(b.fdiv(dot(lam, step), rho), dot(bs, step))
        step_step = dot(step, step)
        c1 = b.fdiv(step_step, rho)

        def slope(t):
            return b.call(self.slope, [t, c0, c1, z_at, s_at, lo_at, hi_at, M])

        count = g.var(g.int(0))  # the kinks: where a unit meets a bound, ahead along the step
        with g.loop(M) as m:
            zm, sm = g.load(z, m), g.load(s, m)
            for bound in (lo, hi):
                kink = b.fdiv(b.fsub(g.load(bound, m), zm), sm)
                with b.if_then(b.and_(b.fcmp_ordered(">", kink, zero), b.fcmp_ordered("<", kink, infinity))):
                    g.store(kink, kinks, b.load(count))
                    b.store(b.add(b.load(count), g.int(1)), count)
        # The kinks either side of the slope's zero, found as quickselect finds a rank: probe one
        # kink still between the two (the first left), keep only those strictly between the new
        # pair, until none is. The same pair as a binary search over the sorted kinks, at no sort.
        left, right = g.var(zero), g.var(infinity)  # slope(left) < 0 (or left = 0) <= slope(right)
        remaining = g.var(b.load(count))
        with g.while_(lambda: b.icmp_signed(">", b.load(remaining), g.int(0))):
            probe = g.load(kinks, 0)
            rising = b.fcmp_ordered(">=", slope(probe), zero)
            b.store(b.select(rising, probe, b.load(right)), right)
            b.store(b.select(rising, b.load(left), probe), left)
            kept = g.var(g.int(0))
            with g.loop(b.load(remaining)) as i:
                kink = g.load(kinks, i)
                between = b.and_(b.fcmp_ordered(">", kink, b.load(left)), b.fcmp_ordered("<", kink, b.load(right)))
                with b.if_then(between):
                    g.store(kink, kinks, b.load(kept))
                    b.store(b.add(b.load(kept), g.int(1)), kept)
            b.store(b.load(kept), remaining)
        t0 = b.load(left)
        d0 = slope(t0)
        with b.if_then(b.fcmp_ordered("<", b.load(right), infinity)):  # between two kinks: linear there
            t1 = b.load(right)
            d1 = slope(t1)
            between = b.fsub(t0, b.fdiv(b.fmul(d0, b.fsub(t1, t0)), b.fsub(d1, d0)))
            b.ret(b.select(b.fcmp_ordered("<", g.call("fabs", between), infinity), between, t1))
        # past the last kink every unit the step moves is at a bound: the slope grows as |step|^2 / rho
        b.ret(b.fsub(t0, b.fdiv(b.fmul(d0, rho), g.maximum(step_step, g.const(1e-300)))))
        return g.function

    def _share(self):
        g = Builder(self.ir, self.module, f"{self.prefix}_share", *SIGNATURES["share"])
        b = g.b
        (n, J, M, A_at, b_at, lo_at, hi_at, rho, tolerance, iterations, has_start, lam_at, a_at, residual_at,
         work_at) = g.function.args
        zero, one = g.const(0.0), g.const(1.0)
        inverse_rho = b.fdiv(one, rho)  # np.eye(joints) / rho
        # Scratch: z, s, free (units), kinks (twice the units), H (joints squared), gradient, step, rhs, exact.
        work = g.pointer(work_at)
        z, s, free, kinks = (b.gep(work, [b.mul(M, g.int(k))]) for k in (0, 1, 2, 3))
        H = b.gep(work, [b.mul(M, g.int(5))])
        gradient = b.gep(H, [b.mul(J, J)])
        step, rhs, exact = (b.gep(gradient, [b.mul(J, g.int(k))]) for k in (1, 2, 3))

        def address(pointer):
            return b.ptrtoint(pointer, g.i64)

        def at(base_at, sample, size):
            return b.add(base_at, b.mul(b.mul(sample, size), g.int(8)))

        def clipped(m):  # unit m's activation at z: clip(z_m, lo_m, hi_m)
            return self._clip(g, g.load(z, m), g.load(lo, m), g.load(hi, m))

        with g.loop(n) as sample:
            A_s = at(A_at, sample, b.mul(J, M))
            b_s, lam_s, residual_s = (at(p, sample, J) for p in (b_at, lam_at, residual_at))
            lo_s, hi_s, a_s = (at(p, sample, M) for p in (lo_at, hi_at, a_at))
            A, bs, lam, lo, hi = (g.pointer(p) for p in (A_s, b_s, lam_s, lo_s, hi_s))
            with b.if_then(b.icmp_signed("==", has_start, g.int(0))):  # the bounds-free answer: every unit free
                b.call(self.hessian, [A_s, address(free), g.int(1), address(H), J, M, inverse_rho])
                b.call(self.solve, [address(H), b_s, lam_s, J])
            scale = g.var(one)
            with g.loop(J) as j:
                b.store(g.maximum(b.load(scale), g.call("fabs", g.load(bs, j))), scale)
            threshold = b.fmul(tolerance, b.load(scale))
            active = g.var(g.int(1))
            with g.loop(iterations):
                with b.if_then(b.icmp_signed("!=", b.load(active), g.int(0))):
                    b.call(self.units, [A_s, lam_s, address(z), J, M])
                    largest = g.var(zero)
                    with g.loop(J) as j:  # the dual's gradient: lambda / rho - b + A clip(z)
                        total = g.var(b.fsub(b.fdiv(g.load(lam, j), rho), g.load(bs, j)))
                        with g.loop(M) as m:
                            self._add(g, total, b.fmul(self._element(g, A, j, m, M), clipped(m)))
                        g.store(b.load(total), gradient, j)
                        b.store(g.maximum(b.load(largest), g.call("fabs", b.load(total))), largest)
                    with b.if_else(b.fcmp_ordered("<", b.load(largest), threshold)) as (converged, newton):
                        with converged:
                            b.store(g.int(0), active)
                        with newton:
                            b.call(self.free_units, [lo_s, hi_s, address(z), address(free), M])
                            b.call(self.hessian, [A_s, address(free), g.int(0), address(H), J, M, inverse_rho])
                            b.call(self.solve, [address(H), address(gradient), address(step), J])
                            with g.loop(J) as j:
                                g.store(b.fsub(zero, g.load(step, j)), step, j)
                            length = b.call(self.line_search, [lam_s, address(step), b_s, A_s, address(z), address(s),
                                                               lo_s, hi_s, address(kinks), J, M, rho])
                            with g.loop(J) as j:
                                g.store(b.fadd(g.load(lam, j), b.fmul(length, g.load(step, j))), lam, j)
            # -- the exact solve on the converged set of free units (sharing._settle) --
            b.call(self.units, [A_s, lam_s, address(z), J, M])
            b.call(self.free_units, [lo_s, hi_s, address(z), address(free), M])
            with g.loop(J) as j:
                total = g.var(g.load(bs, j))
                with g.loop(M) as m:
                    held = b.select(b.fcmp_ordered("!=", g.load(free, m), zero), zero, clipped(m))
                    b.store(b.fsub(b.load(total), b.fmul(self._element(g, A, j, m, M), held)), total)
                g.store(b.load(total), rhs, j)
            b.call(self.hessian, [A_s, address(free), g.int(0), address(H), J, M, inverse_rho])
            b.call(self.solve, [address(H), address(rhs), address(exact), J])
            b.call(self.units, [A_s, address(exact), address(s), J, M])
            b.call(self.free_units, [lo_s, hi_s, address(s), address(kinks), M])  # (kinks: scratch here)
            same = g.var(g.ir.Constant(g.ir.IntType(1), 1))
            with g.loop(M) as m:  # the exact solution keeps the set of free units
                b.store(b.and_(b.load(same), b.fcmp_ordered("==", g.load(kinks, m), g.load(free, m))), same)
            with b.if_then(b.load(same)):
                with g.loop(J) as j:
                    g.store(g.load(exact, j), lam, j)
            b.call(self.units, [A_s, lam_s, address(z), J, M])
            a = g.pointer(a_s)
            with g.loop(M) as m:
                g.store(clipped(m), a, m)
            residual = g.pointer(residual_s)
            with g.loop(J) as j:
                total = g.var(zero)
                with g.loop(M) as m:
                    self._add(g, total, b.fmul(self._element(g, A, j, m, M), g.load(a, m)))
                g.store(b.fsub(g.load(bs, j), b.load(total)), residual, j)
        b.ret_void()


def translate(prefix: str) -> str:
    """The sharing module's LLVM IR, its entry point named ``{prefix}_share``."""
    import llvmlite.ir as ir

    return str(_Functions(ir, prefix).module)


def symbol_prefix() -> str:
    sources = ["muscles/sharing_ir.py", "mechanics/ir_builder.py", "mechanics/kernels.py"]
    return f"backhand_sharing_{hashlib.sha256(cache.source_digest(sources).encode()).hexdigest()[:16]}"


_ENTRY: list = []
_GUARD = threading.Lock()


def entry():
    """The compiled ``share`` (from the model cache; compiled when missing)."""
    with _GUARD:
        if not _ENTRY:
            _ENTRY.append(ir_builder.load(symbol_prefix(), translate, SIGNATURES)["share"])
        return _ENTRY[0]


def share(A: np.ndarray, b: np.ndarray, lo: np.ndarray, hi: np.ndarray, *, rho: float, iterations: int,
          tolerance: float, start: np.ndarray | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`backhand.muscles.sharing.share`'s arguments and results, compiled."""
    A, b, lo, hi = (np.ascontiguousarray(x, dtype=float) for x in (A, b, lo, hi))
    n, joints, units = A.shape
    lam = np.zeros((n, joints)) if start is None else np.array(start, dtype=float)
    if b.shape != (n, joints) or lo.shape != (n, units) or hi.shape != (n, units) or lam.shape != (n, joints):
        raise ValueError("share: A (n, joints, units) needs b and start (n, joints), lo and hi (n, units)")
    activation, residual = np.empty((n, units)), np.empty((n, joints))
    work = np.empty(5 * units + joints * joints + 4 * joints)
    entry()(n, joints, units, A.ctypes.data, b.ctypes.data, lo.ctypes.data, hi.ctypes.data, float(rho),
            float(tolerance), int(iterations), int(start is not None), lam.ctypes.data, activation.ctypes.data,
            residual.ctypes.data, work.ctypes.data)
    return activation, residual, lam
