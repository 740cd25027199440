"""A compiled Dormand-Prince 5(4) integrator with dense output and event location, one for all models.

Why hand-written: the fast path needs the whole integration loop compiled, with the model's
functions called directly and no Python per step; scipy's ``solve_ivp`` calls back into Python at
every stage. (scipy's ``solve_ivp`` remains the independent reference path, see
``backhand.mechanics.reference``.)

How it is used: a model enters every function here as ``model``, the tuple of its three compiled
kernels (``terms``, ``events``, ``outputs``; signatures in ``backhand.mechanics.pointers``), called
through pointers. This file is copied into the model cache and compiled there by numba once for
every model (``backhand.mechanics.model``).

Inputs: ``x(t)`` is built from *ramps* (quintic up, quintic down, linear down between two
times, clamped outside) and from a table sampled on a uniform time grid and interpolated
linearly, so prescribed motion and ramped forces cost one lookup per stage.
"""

import math

import numpy as np
from numba import njit

RAMP_QUINTIC_UP = 0
RAMP_QUINTIC_DOWN = 1
RAMP_LINEAR_DOWN = 2
INPUT_FROM_RAMP = 0
INPUT_FROM_TABLE = 1

STATUS_DONE = 0
STATUS_EVENT = 1
STATUS_TOO_MANY_STEPS = -1
STATUS_STEP_TOO_SMALL = -2
STATUS_NOT_FINITE = -3


@njit(cache=True, error_model="numpy")
def quintic(w):
    """The smooth step 6w^5 - 15w^4 + 10w^3 (Yeadon, 1984), clamped to [0, 1]."""
    if w <= 0.0:
        return 0.0
    if w >= 1.0:
        return 1.0
    return w * w * w * (10.0 + w * (-15.0 + 6.0 * w))


@njit(cache=True, error_model="numpy")
def ramp_value(t, start, end, kind):
    w = (t - start) / (end - start)
    if kind == RAMP_QUINTIC_UP:
        return quintic(w)
    if kind == RAMP_QUINTIC_DOWN:
        return quintic(1.0 - w)
    return min(1.0, max(0.0, 1.0 - w))


@njit(cache=True, error_model="numpy")
def evaluate_inputs(t, input_kind, input_index, ramps, table_t0, table_dt, table, x):
    n_rows = table.shape[0]
    s = (t - table_t0) / table_dt
    if s <= 0.0 or n_rows == 1:
        row, frac = 0, 0.0
    elif s >= n_rows - 1:
        row, frac = n_rows - 1, 0.0
    else:
        row = int(s)
        frac = s - row
    for i in range(x.shape[0]):
        j = input_index[i]
        if input_kind[i] == INPUT_FROM_RAMP:
            x[i] = ramp_value(t, ramps[j, 0], ramps[j, 1], int(ramps[j, 2]))
        elif frac == 0.0:
            x[i] = table[row, j]
        else:
            x[i] = table[row, j] + frac * (table[row + 1, j] - table[row, j])


@njit(cache=True, error_model="numpy")
def model_rhs(model, t, y, p, x, dy, mass, accel):
    """The state derivative: the model's kernel writes its mass matrix (upper triangle) and the
    accelerations it solved for (``codegen.solve_lines``)."""
    n = accel.shape[0]
    model[0](t, y.ctypes.data, p.ctypes.data, x.ctypes.data, mass.ctypes.data, accel.ctypes.data)
    for i in range(n):
        dy[i] = y[n + i]
        dy[n + i] = accel[i]


@njit(cache=True, error_model="numpy")
def model_events(model, t, y, p, x, g):
    model[1](t, y.ctypes.data, p.ctypes.data, x.ctypes.data, g.ctypes.data)


@njit(cache=True, error_model="numpy")
def _derivative(model, t, y, p, inputs, x, dy, mass, accel):
    evaluate_inputs(t, inputs[0], inputs[1], inputs[2], inputs[3][0], inputs[3][1], inputs[4], x)
    model_rhs(model, t, y, p, x, dy, mass, accel)


@njit(cache=True, error_model="numpy")
def _dense(theta, r1, r2, r3, r4, r5, out):
    for i in range(out.shape[0]):
        out[i] = r1[i] + theta * (r2[i] + (1.0 - theta) * (r3[i] + theta * (r4[i] + (1.0 - theta) * r5[i])))


@njit(cache=True, nogil=True, error_model="numpy")  # nogil: a batch runs one integration per thread
def integrate(model, y0, t0, t_end, p, input_kind, input_index, ramps, table_t0, table_dt, table,
              rtol, atol, h_initial, h_max, sample_dt, sample_origin, event_mask, max_steps):
    """Integrate from t0 to t_end, or until an enabled event fires.

    Returns (status, t, y, sample_times, samples, n_samples, n_rhs_evaluations, event_index,
    n_steps), n_steps counting the accepted steps.
    The first sample is the initial state; the others lie on the grid sample_origin + k*sample_dt
    (so that a run resumed after an event keeps the same grid), from the dense output."""
    n = y0.shape[0]
    inputs = (input_kind, input_index, ramps, (table_t0, table_dt), table)
    x = np.zeros(input_kind.shape[0])
    mass, accel = np.zeros((n // 2, n // 2)), np.empty(n // 2)
    n_samples_max = int((t_end - t0) / sample_dt + 1e-9) + 3
    next_sample = math.floor((t0 - sample_origin) / sample_dt + 1e-9) + 1
    sample_times = np.empty(n_samples_max)
    samples = np.empty((n_samples_max, n))
    n_events = event_mask.shape[0]
    g_old = np.zeros(max(n_events, 1))
    g_new = np.zeros(max(n_events, 1))
    armed = np.zeros(max(n_events, 1), dtype=np.bool_)

    y = y0.copy()
    t = t0
    stages = np.empty((7, n))
    k1, k2, k3, k4, k5, k6, k7 = stages[0], stages[1], stages[2], stages[3], stages[4], stages[5], stages[6]
    work = np.empty((8, n))
    ytmp, ynew, yerr, r2, r3, r4, r5, ys = work[0], work[1], work[2], work[3], work[4], work[5], work[6], work[7]

    _derivative(model, t, y, p, inputs, x, k1, mass, accel)
    n_rhs = 1
    if n_events > 0:
        model_events(model, t, y, p, x, g_old)
        for e in range(n_events):
            armed[e] = g_old[e] > 0.0
    samples[0] = y
    sample_times[0] = t
    n_samples = 1
    h = min(h_initial, t_end - t0)
    steps = 0
    accepted = 0
    status = STATUS_DONE
    event_index = -1
    while t < t_end:
        if steps >= max_steps:
            status = STATUS_TOO_MANY_STEPS
            break
        if t + h > t_end:
            h = t_end - t
        if h < 1e-15 * max(1.0, abs(t)):
            status = STATUS_STEP_TOO_SMALL
            break
        for i in range(n):
            ytmp[i] = y[i] + h * (0.2 * k1[i])
        _derivative(model, t + 0.2 * h, ytmp, p, inputs, x, k2, mass, accel)
        for i in range(n):
            ytmp[i] = y[i] + h * (3.0 / 40.0 * k1[i] + 9.0 / 40.0 * k2[i])
        _derivative(model, t + 0.3 * h, ytmp, p, inputs, x, k3, mass, accel)
        for i in range(n):
            ytmp[i] = y[i] + h * (44.0 / 45.0 * k1[i] - 56.0 / 15.0 * k2[i] + 32.0 / 9.0 * k3[i])
        _derivative(model, t + 0.8 * h, ytmp, p, inputs, x, k4, mass, accel)
        for i in range(n):
            ytmp[i] = y[i] + h * (19372.0 / 6561.0 * k1[i] - 25360.0 / 2187.0 * k2[i]
                                  + 64448.0 / 6561.0 * k3[i] - 212.0 / 729.0 * k4[i])
        _derivative(model, t + 8.0 / 9.0 * h, ytmp, p, inputs, x, k5, mass, accel)
        for i in range(n):
            ytmp[i] = y[i] + h * (9017.0 / 3168.0 * k1[i] - 355.0 / 33.0 * k2[i] + 46732.0 / 5247.0 * k3[i]
                                  + 49.0 / 176.0 * k4[i] - 5103.0 / 18656.0 * k5[i])
        _derivative(model, t + h, ytmp, p, inputs, x, k6, mass, accel)
        for i in range(n):
            ynew[i] = y[i] + h * (35.0 / 384.0 * k1[i] + 500.0 / 1113.0 * k3[i] + 125.0 / 192.0 * k4[i]
                                  - 2187.0 / 6784.0 * k5[i] + 11.0 / 84.0 * k6[i])
        _derivative(model, t + h, ynew, p, inputs, x, k7, mass, accel)
        n_rhs += 6
        steps += 1
        err = 0.0
        finite = True
        for i in range(n):
            yerr[i] = h * (71.0 / 57600.0 * k1[i] - 71.0 / 16695.0 * k3[i] + 71.0 / 1920.0 * k4[i]
                           - 17253.0 / 339200.0 * k5[i] + 22.0 / 525.0 * k6[i] - 1.0 / 40.0 * k7[i])
            scale = atol + rtol * max(abs(y[i]), abs(ynew[i]))
            err += (yerr[i] / scale) ** 2
            if not math.isfinite(ynew[i]):
                finite = False
        if not finite:
            if h < 1e-14:
                status = STATUS_NOT_FINITE
                break
            h *= 0.1
            continue
        err = math.sqrt(err / n)
        if err > 1.0:
            h *= max(0.2, 0.9 * err ** -0.2)
            continue

        # Accepted: continuous extension coefficients (Hairer, Norsett & Wanner, dopri5).
        accepted += 1
        for i in range(n):
            r2[i] = ynew[i] - y[i]
            r3[i] = h * k1[i] - r2[i]
            r4[i] = r2[i] - h * k7[i] - r3[i]
            r5[i] = h * (-12715105075.0 / 11282082432.0 * k1[i] + 87487479700.0 / 32700410799.0 * k3[i]
                         - 10690763975.0 / 1880347072.0 * k4[i] + 701980252875.0 / 199316789632.0 * k5[i]
                         - 1453857185.0 / 822651844.0 * k6[i] + 69997945.0 / 29380423.0 * k7[i])
        t_new = t + h
        fired = -1
        theta_event = 1.0
        if n_events > 0:
            model_events(model, t_new, ynew, p, x, g_new)
            for e in range(n_events):
                if event_mask[e] and armed[e] and g_new[e] < 0.0:
                    # Bisect on the dense output for the first crossing in this step.
                    lo, hi = 0.0, 1.0
                    for _ in range(60):
                        mid = 0.5 * (lo + hi)
                        _dense(mid, y, r2, r3, r4, r5, ys)
                        evaluate_inputs(t + mid * h, input_kind, input_index, ramps, table_t0, table_dt,
                                        table, x)
                        model_events(model, t + mid * h, ys, p, x, g_old)
                        if g_old[e] < 0.0:
                            hi = mid
                        else:
                            lo = mid
                    if hi < theta_event:
                        theta_event = hi
                        fired = e
            for e in range(n_events):
                if g_new[e] > 0.0:
                    armed[e] = True
        t_stop = t + theta_event * h
        while n_samples < n_samples_max:
            ts = sample_origin + next_sample * sample_dt
            if ts > t_stop + 1e-12 * sample_dt:
                break
            _dense(min(1.0, (ts - t) / h), y, r2, r3, r4, r5, ys)
            samples[n_samples] = ys
            sample_times[n_samples] = ts
            n_samples += 1
            next_sample += 1
        if fired >= 0:
            _dense(theta_event, y, r2, r3, r4, r5, ys)
            y[:] = ys
            t = t_stop
            status = STATUS_EVENT
            event_index = fired
            break
        y[:] = ynew
        k1[:] = k7
        t = t_new
        h = min(h_max, h * min(5.0, max(0.2, 0.9 * max(err, 1e-10) ** -0.2)))
    return status, t, y, sample_times, samples, n_samples, n_rhs, event_index, accepted


@njit(cache=True, nogil=True, error_model="numpy")
def evaluate_outputs(model, times, states, p, input_kind, input_index, ramps, table_t0, table_dt, table,
                     n_outputs):
    """The model's named outputs at each sampled state (accelerations included)."""
    n = states.shape[1]
    out = np.empty((times.shape[0], n_outputs))
    x = np.zeros(input_kind.shape[0])
    ydot, y = np.empty(n), np.empty(n)
    mass, accel = np.zeros((n // 2, n // 2)), np.empty(n // 2)
    row = np.empty(max(n_outputs, 1))
    for k in range(times.shape[0]):
        y[:] = states[k]  # contiguous whatever the layout of states
        evaluate_inputs(times[k], input_kind, input_index, ramps, table_t0, table_dt, table, x)
        model_rhs(model, times[k], y, p, x, ydot, mass, accel)
        model[2](times[k], y.ctypes.data, p.ctypes.data, x.ctypes.data, ydot.ctypes.data, row.ctypes.data)
        out[k] = row[:n_outputs]
    return out


@njit(cache=True, error_model="numpy")
def evaluate_derivatives(model, times, states, parameters, input_kind, input_index, ramps, table_t0, table_dt,
                         table):
    """The state derivative at many points in one call (point k: ``times[k]``, ``states[k]``,
    ``parameters[k]``), for linearisation and static solves: numba's typing of the arguments costs
    some 0.25 ms a call from Python, more than a hundred derivatives."""
    k_points, n = states.shape
    out = np.empty((k_points, n))
    x = np.zeros(input_kind.shape[0])
    mass, accel = np.zeros((n // 2, n // 2)), np.empty(n // 2)
    for k in range(k_points):
        evaluate_inputs(times[k], input_kind, input_index, ramps, table_t0, table_dt, table, x)
        model_rhs(model, times[k], states[k], parameters[k], x, out[k], mass, accel)
    return out


@njit(cache=True, error_model="numpy")
def repeat_rhs(model, calls, t, y, p, x):
    """The state derivative ``calls`` times at one state (for timing one right-hand side)."""
    n = y.shape[0]
    dy = np.empty(n)
    mass, accel = np.zeros((n // 2, n // 2)), np.empty(n // 2)
    total = 0.0
    for i in range(calls):
        model_rhs(model, t + 1e-9 * (i % 7), y, p, x, dy, mass, accel)
        total += dy[0]
    return total
