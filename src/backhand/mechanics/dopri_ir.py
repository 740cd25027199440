"""The Dormand-Prince 5(4) integrator of ``mechanics.dopri``, built as LLVM IR (the default).

Why a second writing of one method: numba spends 5 to 10 s compiling ``dopri.integrate`` on a
2-core machine, most of a first run's wait; the same loops built here as LLVM IR and compiled with
llvmlite (as the model kernels are, ``mechanics.kernels``) take a fraction of a second, and are kept
in the model cache as machine code. Called through ``ctypes``, which releases the interpreter lock,
so a batch runs one integration per core with no numba dispatch between them.

The arithmetic is ``dopri.py``'s, operation for operation and in the same order (no fast-math, no
fused multiply-add), so the two integrators give the same numbers to the last bit; a test holds
them to that. ``dopri.py`` stays the readable statement of the method and the integrator of
``BACKHAND_COMPILER=numba``. Entry points (each array argument the address of a contiguous
float64, int64 or uint8 array):

    integrate(...)             one integration (``dopri.integrate``)
    evaluate_outputs(...)      the named outputs at sampled states (``dopri.evaluate_outputs``)
    evaluate_derivatives(...)  the state derivative at many points (``dopri.evaluate_derivatives``)
    repeat_rhs(...)            one right-hand side ``calls`` times (``dopri.repeat_rhs``)
"""

from __future__ import annotations

import hashlib
import math
import threading

import numpy as np

from backhand.mechanics import cache, dopri, ir_builder
from backhand.mechanics.ir_builder import Builder

# dopri.py's tableau, as Python evaluates its constant expressions (the same doubles).
A21 = 0.2
A3 = (3.0 / 40.0, 9.0 / 40.0)
A4 = (44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0)
A5 = (19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0)
A6 = (9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0)
B = (35.0 / 384.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0)  # k1, k3, k4, k5, k6
E = (71.0 / 57600.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0, 22.0 / 525.0, -1.0 / 40.0)  # k1, k3..k7
D = (-12715105075.0 / 11282082432.0, 87487479700.0 / 32700410799.0, -10690763975.0 / 1880347072.0,
     701980252875.0 / 199316789632.0, -1453857185.0 / 822651844.0, 69997945.0 / 29380423.0)  # k1, k3..k7
STAGE_TIMES = (0.2, 0.3, 0.8, 8.0 / 9.0)

# The entry points' C signatures: name -> (result, arguments), "d" a double, "i" an int64, "p" an address.
SIGNATURES = {
    "integrate": ("i", "ii" "ipddp" "ppipddpii" "dddddd" "pii" "ppi" "ppp"),
    "evaluate_outputs": ("v", "iiii" "ppp" "ppipddpii" "ipp"),
    "evaluate_derivatives": ("v", "ii" "ipppi" "ppipddpii" "pp"),
    "repeat_rhs": ("d", "ii" "iddpppp"),
}


class _Functions:
    """The integrator's IR functions in one module; each helper is an internal function that
    LLVM inlines."""

    def __init__(self, ir, prefix):
        self.ir, self.prefix = ir, prefix
        self.module = ir.Module(name=prefix)
        self.f64, self.i64 = ir.DoubleType(), ir.IntType(64)
        self.terms_type = ir.FunctionType(ir.VoidType(), [self.f64] + [self.i64] * 5)
        self.events_type = ir.FunctionType(ir.VoidType(), [self.f64] + [self.i64] * 4)
        self.inputs = self._evaluate_inputs()
        self.rhs = self._model_rhs()
        self.dense = self._dense()

    def _internal(self, name, result, arguments):
        g = Builder(self.ir, self.module, f"{self.prefix}_{name}", result, arguments)
        g.function.linkage = "internal"
        return g

    # -- inputs: dopri.evaluate_inputs (ramps and the table) -------------------------------------
    def _evaluate_inputs(self):
        # (t, kind*, index*, n_inputs, ramps*, table_t0, table_dt, table*, n_rows, n_cols, x*)
        g = self._internal("inputs", "v", "dppipddpiip")
        b = g.b
        t, kind_at, index_at, n_inputs, ramps_at, t0, dt, table_at, n_rows, n_cols, x_at = g.function.args
        kind, index, ramps, table, x = (g.pointer(kind_at, "i"), g.pointer(index_at, "i"), g.pointer(ramps_at),
                                        g.pointer(table_at), g.pointer(x_at))
        s = b.fdiv(b.fsub(t, t0), dt)
        one_row = b.icmp_signed("==", n_rows, g.int(1))
        before = b.or_(b.fcmp_ordered("<=", s, g.const(0.0)), one_row)
        last = b.sub(n_rows, g.int(1))
        after = b.fcmp_ordered(">=", s, b.sitofp(last, g.f64))
        inside_row = b.fptosi(s, g.i64)
        inside_frac = b.fsub(s, b.sitofp(inside_row, g.f64))
        row = b.select(before, g.int(0), b.select(after, last, inside_row))
        frac = b.select(before, g.const(0.0), b.select(after, g.const(0.0), inside_frac))
        with g.loop(n_inputs) as i:
            j = g.load(index, i)
            is_ramp = b.icmp_signed("==", g.load(kind, i), g.int(dopri.INPUT_FROM_RAMP))
            with b.if_else(is_ramp) as (ramp, tabled):
                with ramp:
                    base = b.mul(j, g.int(3))
                    start, end = g.load(ramps, base), g.load(ramps, b.add(base, g.int(1)))
                    ramp_kind = b.fptosi(g.load(ramps, b.add(base, g.int(2))), g.i64)
                    g.store(self._ramp_value(g, t, start, end, ramp_kind), x, i)
                with tabled:
                    here = g.load(table, b.add(b.mul(row, n_cols), j))
                    exact = b.fcmp_ordered("==", frac, g.const(0.0))
                    with b.if_else(exact) as (on_row, between):
                        with on_row:
                            g.store(here, x, i)
                        with between:
                            following = g.load(table, b.add(b.mul(b.add(row, g.int(1)), n_cols), j))
                            g.store(b.fadd(here, b.fmul(frac, b.fsub(following, here))), x, i)
        b.ret_void()
        return g.function

    @staticmethod
    def _quintic(g, w):
        b = g.b
        # w*w*w*(10 + w*(-15 + 6w)), clamped: 0 at or below 0, 1 at or above 1
        value = b.fmul(b.fmul(b.fmul(w, w), w), b.fadd(g.const(10.0), b.fmul(w, b.fadd(g.const(-15.0),
                                                                                      b.fmul(g.const(6.0), w)))))
        value = b.select(b.fcmp_ordered(">=", w, g.const(1.0)), g.const(1.0), value)
        return b.select(b.fcmp_ordered("<=", w, g.const(0.0)), g.const(0.0), value)

    def _ramp_value(self, g, t, start, end, kind):
        b = g.b
        w = b.fdiv(b.fsub(t, start), b.fsub(end, start))
        up = self._quintic(g, w)
        down = self._quintic(g, b.fsub(g.const(1.0), w))
        linear = g.minimum(g.const(1.0), g.maximum(g.const(0.0), b.fsub(g.const(1.0), w)))
        is_up = b.icmp_signed("==", kind, g.int(dopri.RAMP_QUINTIC_UP))
        is_down = b.icmp_signed("==", kind, g.int(dopri.RAMP_QUINTIC_DOWN))
        return b.select(is_up, up, b.select(is_down, down, linear))

    # -- the state derivative: dopri.model_rhs ---------------------------------------------------
    def _model_rhs(self):
        # (terms, t, y*, p*, x*, dy*, mass*, accel*, n_coordinates)
        g = self._internal("rhs", "v", "idppppppi")
        b = g.b
        terms, t, y_at, p_at, x_at, dy_at, mass_at, accel_at, m = g.function.args
        b.call(b.inttoptr(terms, self.terms_type.as_pointer()), [t, y_at, p_at, x_at, mass_at, accel_at])
        y, dy, accel = g.pointer(y_at), g.pointer(dy_at), g.pointer(accel_at)
        with g.loop(m) as i:
            g.store(g.load(y, b.add(m, i)), dy, i)
            g.store(g.load(accel, i), dy, b.add(m, i))
        b.ret_void()
        return g.function

    def _dense(self):
        # (theta, r1*, r2*, r3*, r4*, r5*, out*, n): r1 + theta (r2 + (1-theta)(r3 + theta (r4 + (1-theta) r5)))
        g = self._internal("dense", "v", "dppppppi")
        b = g.b
        theta, *addresses, n = g.function.args
        r1, r2, r3, r4, r5, out = (g.pointer(a) for a in addresses)
        rest = b.fsub(g.const(1.0), theta)
        with g.loop(n) as i:
            inner = b.fadd(g.load(r4, i), b.fmul(rest, g.load(r5, i)))
            inner = b.fadd(g.load(r3, i), b.fmul(theta, inner))
            inner = b.fadd(g.load(r2, i), b.fmul(rest, inner))
            g.store(b.fadd(g.load(r1, i), b.fmul(theta, inner)), out, i)
        b.ret_void()
        return g.function

    # -- entry points ----------------------------------------------------------------------------
    def entry(self, name):
        result, arguments = SIGNATURES[name]
        return Builder(self.ir, self.module, f"{self.prefix}_{name}", result, arguments)

    def derivative(self, g, terms, t, y, p, inputs, x, dy, mass, accel, m):
        g.b.call(self.inputs, [t, *inputs, x])
        g.b.call(self.rhs, [terms, t, y, p, x, dy, mass, accel, m])


def _lincomb(g, pairs):
    """c1 k1[i] + c2 k2[i] + ..., summed left to right as Python does (a term with a negative
    coefficient is the same double subtracted)."""
    total = None
    for coefficient, value in pairs:
        term = g.b.fmul(g.const(coefficient), value)
        total = term if total is None else g.b.fadd(total, term)
    return total


def _build_integrate(fs: _Functions) -> None:
    g = fs.entry("integrate")
    b = g.b
    (terms, events, n, y_at, t0, t_end, p_at, kind_at, index_at, n_inputs, ramps_at, table_t0, table_dt, table_at,
     n_rows, n_cols, rtol, atol, h_initial, h_max, sample_dt, sample_origin, mask_at, n_events, max_steps,
     times_at, samples_at, n_samples_max, work_at, counts_at, t_out_at) = g.function.args
    inputs = [kind_at, index_at, n_inputs, ramps_at, table_t0, table_dt, table_at, n_rows, n_cols]
    m = b.sdiv(n, g.int(2))
    n_slots = b.select(b.icmp_signed(">", n_events, g.int(0)), n_events, g.int(1))
    # The scratch, laid out as dopri.integrate allocates it: 7 stages, 8 work rows, the mass
    # matrix (zeroed by the caller) and accelerations, the inputs, two event rows and the armed flags.
    work = g.pointer(work_at)

    def row(k):
        return b.gep(work, [b.mul(g.int(k), n)])

    k1, k2, k3, k4, k5, k6, k7, ytmp, ynew, yerr, r2, r3, r4, r5, ys = (row(k) for k in range(15))
    mass = row(15)
    accel = b.gep(mass, [b.mul(m, m)])
    x = b.gep(accel, [m])
    g_old = b.gep(x, [b.select(b.icmp_signed(">", n_inputs, g.int(0)), n_inputs, g.int(1))])
    g_new = b.gep(g_old, [n_slots])
    armed = b.gep(g_new, [n_slots])
    y, times, samples = g.pointer(y_at), g.pointer(times_at), g.pointer(samples_at)
    mask, counts = g.pointer(mask_at, "b"), g.pointer(counts_at, "i")

    def address(pointer):
        return b.ptrtoint(pointer, g.i64)

    def deriv(t, state, out):
        fs.derivative(g, terms, t, address(state), p_at, inputs, address(x), address(out), address(mass),
                      address(accel), m)

    def events_at(t, state, out):
        b.call(b.inttoptr(events, fs.events_type.as_pointer()), [t, address(state), p_at, address(x), address(out)])

    def dense(theta, out):
        b.call(fs.dense, [theta, address(y), address(r2), address(r3), address(r4), address(r5), address(out), n])

    # -- setup (dopri.integrate, before its loop) --
    next_sample = g.var(b.add(b.fptosi(g.call("floor", b.fadd(b.fdiv(b.fsub(t0, sample_origin), sample_dt),
                                                              g.const(1e-9))), g.i64), g.int(1)))
    t = g.var(t0)
    deriv(t0, y, k1)
    n_rhs = g.var(g.int(1))
    has_events = b.icmp_signed(">", n_events, g.int(0))
    with b.if_then(has_events):
        events_at(t0, y, g_old)
        with g.loop(n_events) as e:
            flag = b.select(b.fcmp_ordered(">", g.load(g_old, e), g.const(0.0)), g.const(1.0), g.const(0.0))
            g.store(flag, armed, e)
    with g.loop(n) as i:
        g.store(g.load(y, i), samples, i)
    g.store(t0, times, 0)
    n_samples = g.var(g.int(1))
    h = g.var(g.minimum(h_initial, b.fsub(t_end, t0)))
    steps = g.var(g.int(0))
    accepted = g.var(g.int(0))
    status = g.var(g.int(dopri.STATUS_DONE))
    event_index = g.var(g.int(-1))

    head = g.function.append_basic_block("step")
    body = g.function.append_basic_block("attempt")
    finish = g.function.append_basic_block("finish")
    b.branch(head)
    b.position_at_end(head)
    b.cbranch(b.fcmp_ordered("<", b.load(t), t_end), body, finish)
    b.position_at_end(body)

    def stop(code):
        b.store(g.int(code), status)
        b.branch(finish)

    too_many = b.icmp_signed(">=", b.load(steps), max_steps)
    with b.if_then(too_many):
        stop(dopri.STATUS_TOO_MANY_STEPS)
        b.position_at_end(b.append_basic_block("unreachable"))
    tc = b.load(t)
    with b.if_then(b.fcmp_ordered(">", b.fadd(tc, b.load(h)), t_end)):
        b.store(b.fsub(t_end, tc), h)
    hc = b.load(h)
    smallest = b.fmul(g.const(1e-15), g.maximum(g.const(1.0), g.call("fabs", tc)))
    with b.if_then(b.fcmp_ordered("<", hc, smallest)):
        stop(dopri.STATUS_STEP_TOO_SMALL)
        b.position_at_end(b.append_basic_block("unreachable"))

    def stage(stage_pairs, time_fraction, out, target=None):
        target = target or ytmp
        with g.loop(n) as i:
            combination = _lincomb(g, [(c, g.load(k, i)) for c, k in stage_pairs])
            g.store(b.fadd(g.load(y, i), b.fmul(hc, combination)), target, i)
        deriv(tc if time_fraction is None else b.fadd(tc, b.fmul(g.const(time_fraction), hc)), target, out)

    with g.loop(n) as i:  # ytmp = y + h (0.2 k1)
        g.store(b.fadd(g.load(y, i), b.fmul(hc, b.fmul(g.const(A21), g.load(k1, i)))), ytmp, i)
    deriv(b.fadd(tc, b.fmul(g.const(STAGE_TIMES[0]), hc)), ytmp, k2)
    stage(zip(A3, (k1, k2), strict=True), STAGE_TIMES[1], k3)
    stage(zip(A4, (k1, k2, k3), strict=True), STAGE_TIMES[2], k4)
    stage(zip(A5, (k1, k2, k3, k4), strict=True), STAGE_TIMES[3], k5)
    with g.loop(n) as i:
        combination = _lincomb(g, [(c, g.load(k, i)) for c, k in zip(A6, (k1, k2, k3, k4, k5), strict=True)])
        g.store(b.fadd(g.load(y, i), b.fmul(hc, combination)), ytmp, i)
    t_new = b.fadd(tc, hc)
    deriv(t_new, ytmp, k6)
    with g.loop(n) as i:
        combination = _lincomb(g, [(c, g.load(k, i)) for c, k in zip(B, (k1, k3, k4, k5, k6), strict=True)])
        g.store(b.fadd(g.load(y, i), b.fmul(hc, combination)), ynew, i)
    deriv(t_new, ynew, k7)
    b.store(b.add(b.load(n_rhs), g.int(6)), n_rhs)
    b.store(b.add(b.load(steps), g.int(1)), steps)

    err = g.var(g.const(0.0))
    finite = g.var(g.ir.Constant(g.ir.IntType(1), 1))
    with g.loop(n) as i:
        combination = _lincomb(g, [(c, g.load(k, i)) for c, k in zip(E, (k1, k3, k4, k5, k6, k7), strict=True)])
        error = b.fmul(hc, combination)
        g.store(error, yerr, i)
        new = g.load(ynew, i)
        scale = b.fadd(atol, b.fmul(rtol, g.maximum(g.call("fabs", g.load(y, i)), g.call("fabs", new))))
        ratio = b.fdiv(error, scale)
        b.store(b.fadd(b.load(err), b.fmul(ratio, ratio)), err)
        is_finite = b.fcmp_ordered("<", g.call("fabs", new), g.const(math.inf))
        b.store(b.and_(b.load(finite), is_finite), finite)
    with b.if_then(b.not_(b.load(finite))):
        with b.if_then(b.fcmp_ordered("<", hc, g.const(1e-14))):
            stop(dopri.STATUS_NOT_FINITE)
            b.position_at_end(b.append_basic_block("unreachable"))
        b.store(b.fmul(hc, g.const(0.1)), h)
        b.branch(head)
        b.position_at_end(b.append_basic_block("unreachable"))
    norm = g.call("sqrt", b.fdiv(b.load(err), b.sitofp(n, g.f64)))
    with b.if_then(b.fcmp_ordered(">", norm, g.const(1.0))):
        shrink = g.maximum(g.const(0.2), b.fmul(g.const(0.9), g.call("pow", norm, g.const(-0.2))))
        b.store(b.fmul(hc, shrink), h)
        b.branch(head)
        b.position_at_end(b.append_basic_block("unreachable"))

    # -- accepted: the continuous extension's coefficients --
    b.store(b.add(b.load(accepted), g.int(1)), accepted)
    with g.loop(n) as i:
        step = b.fsub(g.load(ynew, i), g.load(y, i))
        g.store(step, r2, i)
        third = b.fsub(b.fmul(hc, g.load(k1, i)), step)
        g.store(third, r3, i)
        g.store(b.fsub(b.fsub(step, b.fmul(hc, g.load(k7, i))), third), r4, i)
        combination = _lincomb(g, [(c, g.load(k, i)) for c, k in zip(D, (k1, k3, k4, k5, k6, k7), strict=True)])
        g.store(b.fmul(hc, combination), r5, i)
    fired = g.var(g.int(-1))
    theta_event = g.var(g.const(1.0))
    with b.if_then(has_events):
        events_at(t_new, ynew, g_new)
        with g.loop(n_events) as e:
            crossing = b.and_(b.and_(b.icmp_signed("!=", b.load(g.at(mask, e)), g.ir.Constant(g.i8, 0)),
                                     b.fcmp_ordered("!=", g.load(armed, e), g.const(0.0))),
                              b.fcmp_ordered("<", g.load(g_new, e), g.const(0.0)))
            with b.if_then(crossing):  # bisect on the dense output for the first crossing in this step
                lo, hi = g.var(g.const(0.0)), g.var(g.const(1.0))
                with g.loop(g.int(60)):
                    mid = b.fmul(g.const(0.5), b.fadd(b.load(lo), b.load(hi)))
                    dense(mid, ys)
                    at = b.fadd(tc, b.fmul(mid, hc))
                    b.call(fs.inputs, [at, *inputs, address(x)])
                    events_at(at, ys, g_old)
                    below = b.fcmp_ordered("<", g.load(g_old, e), g.const(0.0))
                    b.store(b.select(below, mid, b.load(hi)), hi)
                    b.store(b.select(below, b.load(lo), mid), lo)
                with b.if_then(b.fcmp_ordered("<", b.load(hi), b.load(theta_event))):
                    b.store(b.load(hi), theta_event)
                    b.store(e, fired)
        with g.loop(n_events) as e:
            with b.if_then(b.fcmp_ordered(">", g.load(g_new, e), g.const(0.0))):
                g.store(g.const(1.0), armed, e)
    t_stop = b.fadd(tc, b.fmul(b.load(theta_event), hc))

    sample_head = g.function.append_basic_block("sample")
    sample_body = g.function.append_basic_block("sample_body")
    sampled = g.function.append_basic_block("sampled")
    b.branch(sample_head)
    b.position_at_end(sample_head)
    room = b.icmp_signed("<", b.load(n_samples), n_samples_max)
    with b.if_then(room):
        ts = b.fadd(sample_origin, b.fmul(b.sitofp(b.load(next_sample), g.f64), sample_dt))
        beyond = b.fcmp_ordered(">", ts, b.fadd(t_stop, b.fmul(g.const(1e-12), sample_dt)))
        b.cbranch(beyond, sampled, sample_body)
        b.position_at_end(sample_body)
        dense(g.minimum(g.const(1.0), b.fdiv(b.fsub(ts, tc), hc)), ys)
        k = b.load(n_samples)
        target = b.gep(samples, [b.mul(k, n)])
        with g.loop(n) as i:
            g.store(g.load(ys, i), target, i)
        g.store(ts, times, k)
        b.store(b.add(k, g.int(1)), n_samples)
        b.store(b.add(b.load(next_sample), g.int(1)), next_sample)
        b.branch(sample_head)
        b.position_at_end(b.append_basic_block("unreachable"))
    b.branch(sampled)
    b.position_at_end(sampled)

    with b.if_then(b.icmp_signed(">=", b.load(fired), g.int(0))):
        dense(b.load(theta_event), ys)
        with g.loop(n) as i:
            g.store(g.load(ys, i), y, i)
        b.store(t_stop, t)
        b.store(b.load(fired), event_index)
        stop(dopri.STATUS_EVENT)
        b.position_at_end(b.append_basic_block("unreachable"))
    with g.loop(n) as i:
        g.store(g.load(ynew, i), y, i)
        g.store(g.load(k7, i), k1, i)
    b.store(t_new, t)
    growth = g.minimum(g.const(5.0), g.maximum(g.const(0.2), b.fmul(g.const(0.9), g.call(
        "pow", g.maximum(norm, g.const(1e-10)), g.const(-0.2)))))
    b.store(g.minimum(h_max, b.fmul(hc, growth)), h)
    b.branch(head)

    b.position_at_end(finish)
    g.store(b.load(n_samples), counts, 0)
    g.store(b.load(n_rhs), counts, 1)
    g.store(b.load(event_index), counts, 2)
    g.store(b.load(accepted), counts, 3)
    g.store(b.load(t), g.pointer(t_out_at), 0)
    b.ret(b.load(status))


def _build_evaluations(fs: _Functions) -> None:
    # evaluate_outputs(terms, outputs, n, k_points, times*, states*, p*, inputs..., n_outputs, out*, work*)
    g = fs.entry("evaluate_outputs")
    b = g.b
    (terms, outputs, n, k_points, times_at, states_at, p_at, *rest) = g.function.args
    inputs, (n_outputs, out_at, work_at) = rest[:9], rest[9:]
    m = b.sdiv(n, g.int(2))
    work = g.pointer(work_at)
    y, ydot, row = work, b.gep(work, [n]), b.gep(work, [b.mul(n, g.int(2))])
    mass = b.gep(row, [b.select(b.icmp_signed(">", n_outputs, g.int(0)), n_outputs, g.int(1))])
    accel = b.gep(mass, [b.mul(m, m)])
    x = b.gep(accel, [m])
    times, states, out = g.pointer(times_at), g.pointer(states_at), g.pointer(out_at)
    outputs_type = fs.terms_type  # the same C signature: (t, five addresses)

    def address(pointer):
        return b.ptrtoint(pointer, g.i64)

    with g.loop(k_points) as k:
        state = b.gep(states, [b.mul(k, n)])
        with g.loop(n) as i:
            g.store(g.load(state, i), y, i)
        t = g.load(times, k)
        fs.derivative(g, terms, t, address(y), p_at, inputs, address(x), address(ydot), address(mass),
                      address(accel), m)
        b.call(b.inttoptr(outputs, outputs_type.as_pointer()), [t, address(y), p_at, address(x), address(ydot),
                                                                address(row)])
        target = b.gep(out, [b.mul(k, n_outputs)])
        with g.loop(n_outputs) as j:
            g.store(g.load(row, j), target, j)
    b.ret_void()

    # evaluate_derivatives(terms, n, k_points, times*, states*, parameters*, n_parameters, inputs..., out*, work*)
    g = fs.entry("evaluate_derivatives")
    b = g.b
    (terms, n, k_points, times_at, states_at, parameters_at, n_parameters, *rest) = g.function.args
    inputs, (out_at, work_at) = rest[:9], rest[9:]
    m = b.sdiv(n, g.int(2))
    mass = g.pointer(work_at)
    accel = b.gep(mass, [b.mul(m, m)])
    x = b.gep(accel, [m])
    times, states, parameters, out = (g.pointer(a) for a in (times_at, states_at, parameters_at, out_at))

    def address(pointer):
        return b.ptrtoint(pointer, g.i64)

    with g.loop(k_points) as k:
        fs.derivative(g, terms, g.load(times, k), address(b.gep(states, [b.mul(k, n)])),
                      address(b.gep(parameters, [b.mul(k, n_parameters)])), inputs, address(x),
                      address(b.gep(out, [b.mul(k, n)])), address(mass), address(accel), m)
    b.ret_void()

    # repeat_rhs(terms, n, calls, t, unused, y*, p*, x*, work*): the derivative `calls` times at one state
    g = fs.entry("repeat_rhs")
    b = g.b
    terms, n, calls, t, _, y_at, p_at, x_at, work_at = g.function.args
    m = b.sdiv(n, g.int(2))
    dy = g.pointer(work_at)
    mass = b.gep(dy, [n])
    accel = b.gep(mass, [b.mul(m, m)])
    total = g.var(g.const(0.0))
    with g.loop(calls) as i:
        shifted = b.fadd(t, b.fmul(g.const(1e-9), b.sitofp(b.srem(i, g.int(7)), g.f64)))
        b.call(fs.rhs, [terms, shifted, y_at, p_at, x_at, b.ptrtoint(dy, g.i64), b.ptrtoint(mass, g.i64),
                        b.ptrtoint(accel, g.i64), m])
        b.store(b.fadd(b.load(total), b.load(dy)), total)
    b.ret(b.load(total))


def translate(prefix: str) -> str:
    """The integrator module's LLVM IR, its functions named ``{prefix}_{entry}``."""
    import llvmlite.ir as ir

    fs = _Functions(ir, prefix)
    _build_integrate(fs)
    _build_evaluations(fs)
    return str(fs.module)


def symbol_prefix() -> str:
    sources = ["mechanics/dopri_ir.py", "mechanics/ir_builder.py", "mechanics/kernels.py"]
    digest = hashlib.sha256(cache.source_digest(sources).encode())
    return f"backhand_dopri_{digest.hexdigest()[:16]}"


class Integrator:
    """The integrator's entry points, with ``dopri``'s Python signatures: a model's kernels enter as
    the tuple of ``pointers.Kernel`` objects, arrays as numpy arrays; results as ``dopri`` returns them."""

    STATUS_DONE, STATUS_EVENT = dopri.STATUS_DONE, dopri.STATUS_EVENT
    STATUS_TOO_MANY_STEPS, STATUS_STEP_TOO_SMALL, STATUS_NOT_FINITE = (
        dopri.STATUS_TOO_MANY_STEPS, dopri.STATUS_STEP_TOO_SMALL, dopri.STATUS_NOT_FINITE)

    def __init__(self, entries: dict):
        self._entry = entries  # name -> ctypes function (``ir_builder.load``)

    @staticmethod
    def _inputs(input_kind, input_index, ramps, table_t0, table_dt, table) -> tuple:
        table = np.ascontiguousarray(table, dtype=float)
        rows, columns = table.shape
        return (input_kind.ctypes.data, input_index.ctypes.data, input_kind.shape[0], ramps.ctypes.data,
                float(table_t0), float(table_dt), table.ctypes.data, rows, columns), table

    @staticmethod
    def _points(times, states, parameters) -> tuple:
        """Many points' times, states and parameters as contiguous float arrays, and (points, states)."""
        arrays = tuple(np.ascontiguousarray(a, dtype=float) for a in (times, states, parameters))
        return arrays, arrays[1].shape

    def integrate(self, model, y0, t0, t_end, p, input_kind, input_index, ramps, table_t0, table_dt, table,
                  rtol, atol, h_initial, h_max, sample_dt, sample_origin, event_mask, max_steps):
        kernel = [k.__wrapper_address__() for k in model]
        n = y0.shape[0]
        y = np.array(y0, dtype=float)
        p = np.ascontiguousarray(p, dtype=float)
        kind, index, ramps = (np.ascontiguousarray(input_kind, dtype=np.int64),
                              np.ascontiguousarray(input_index, dtype=np.int64), np.ascontiguousarray(ramps, float))
        packed, table = self._inputs(kind, index, ramps, table_t0, table_dt, table)
        mask = np.ascontiguousarray(event_mask, dtype=np.uint8)
        n_events = mask.shape[0]
        n_samples_max = int((t_end - t0) / sample_dt + 1e-9) + 3
        sample_times = np.empty(n_samples_max)
        samples = np.empty((n_samples_max, n))
        m = n // 2
        work = np.zeros(16 * n + m * m + m + max(kind.shape[0], 1) + 3 * max(n_events, 1))
        counts = np.zeros(4, dtype=np.int64)
        t_out = np.zeros(1)
        status = self._entry["integrate"](
            kernel[0], kernel[1], n, y.ctypes.data, float(t0), float(t_end), p.ctypes.data,
            *packed, float(rtol), float(atol), float(h_initial), float(h_max), float(sample_dt),
            float(sample_origin), mask.ctypes.data, n_events, int(max_steps), sample_times.ctypes.data,
            samples.ctypes.data, n_samples_max, work.ctypes.data, counts.ctypes.data, t_out.ctypes.data)
        n_samples, n_rhs, event_index, n_steps = (int(c) for c in counts)
        return status, float(t_out[0]), y, sample_times, samples, n_samples, n_rhs, event_index, n_steps

    def evaluate_outputs(self, model, times, states, p, input_kind, input_index, ramps, table_t0, table_dt, table,
                         n_outputs):
        kernel = [k.__wrapper_address__() for k in model]
        (times, states, p), (k_points, n) = self._points(times, states, p)
        packed, table = self._inputs(input_kind, input_index, ramps, table_t0, table_dt, table)
        m = n // 2
        out = np.empty((k_points, n_outputs))
        work = np.zeros(2 * n + max(n_outputs, 1) + m * m + m + max(input_kind.shape[0], 1))
        self._entry["evaluate_outputs"](kernel[0], kernel[2], n, k_points, times.ctypes.data,
                                        states.ctypes.data, p.ctypes.data, *packed, n_outputs, out.ctypes.data,
                                        work.ctypes.data)
        return out

    def evaluate_derivatives(self, model, times, states, parameters, input_kind, input_index, ramps, table_t0,
                             table_dt, table):
        kernel = [k.__wrapper_address__() for k in model]
        (times, states, parameters), (k_points, n) = self._points(times, states, parameters)
        packed, table = self._inputs(input_kind, input_index, ramps, table_t0, table_dt, table)
        m = n // 2
        out = np.empty((k_points, n))
        work = np.zeros(m * m + m + max(input_kind.shape[0], 1))
        self._entry["evaluate_derivatives"](kernel[0], n, k_points, times.ctypes.data, states.ctypes.data,
                                            parameters.ctypes.data, parameters.shape[1], *packed, out.ctypes.data,
                                            work.ctypes.data)
        return out

    def repeat_rhs(self, model, calls, t, y, p, x):
        kernel = [k.__wrapper_address__() for k in model]
        y, p, x = (np.ascontiguousarray(a, dtype=float) for a in (y, p, x))
        n = y.shape[0]
        m = n // 2
        work = np.zeros(n + m * m + m)
        return self._entry["repeat_rhs"](kernel[0], n, int(calls), float(t), 0.0, y.ctypes.data,
                                         p.ctypes.data, x.ctypes.data, work.ctypes.data)

    evaluate_inputs = staticmethod(dopri.evaluate_inputs.py_func)  # the inputs at one time (benchmarks only)


_LOADED: list[Integrator] = []
_GUARD = threading.Lock()


def integrator() -> Integrator:
    """The integrator's machine code from the model cache (compiled from its IR when missing or
    damaged), loaded into an LLVM engine of this process."""
    with _GUARD:
        if not _LOADED:
            _LOADED.append(Integrator(ir_builder.load(symbol_prefix(), translate, SIGNATURES)))
        return _LOADED[0]
