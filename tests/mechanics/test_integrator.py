"""The compiled Dormand-Prince integrators (LLVM IR, ``dopri_ir``, and numba's ``dopri``) against
closed-form solutions and against each other, on a damped oscillator q'' = -k q - c q' + f x(t)
written as a generated model module (p = [k, c, f]; one event, q = -0.5; one output, the
acceleration), its kernels compiled by each compiler."""

import math

import numpy as np
import pytest

from backhand.mechanics import kernels
from backhand.mechanics.cache import import_module
from backhand.mechanics.model import InputPlan, Ramp, integrator
from backhand.mechanics.pointers import SIGNATURES, Kernel

OSCILLATOR = """\
from numba import carray, cfunc

from backhand.mechanics import pointers

N_COORDINATES = 1


@cfunc(pointers.TERMS, cache=True, fastmath=True, error_model="numpy")
def model_terms(t, y_at, p_at, x_at, mass_at, accel_at):
    y = carray(pointers.as_pointer(y_at), (2,))
    p = carray(pointers.as_pointer(p_at), (3,))
    x = carray(pointers.as_pointer(x_at), (1,))
    mass = carray(pointers.as_pointer(mass_at), (1, 1))
    accel = carray(pointers.as_pointer(accel_at), (1,))
    mass[0, 0] = 1.0
    accel[0] = -p[0]*y[0] - p[1]*y[1] + p[2]*x[0]


@cfunc(pointers.EVENTS, cache=True, error_model="numpy")
def model_events(t, y_at, p_at, x_at, g_at):
    y = carray(pointers.as_pointer(y_at), (2,))
    g = carray(pointers.as_pointer(g_at), (1,))
    g[0] = y[0] + 0.5


@cfunc(pointers.OUTPUTS, cache=True, error_model="numpy")
def model_outputs(t, y_at, p_at, x_at, ydot_at, out_at):
    ydot = carray(pointers.as_pointer(ydot_at), (2,))
    out = carray(pointers.as_pointer(out_at), (1,))
    out[0] = ydot[1]
"""


def _oscillator(compiler: str, folder) -> tuple:
    if compiler == "llvm":
        return kernels.model_kernels(OSCILLATOR)
    path = folder / "oscillator_model.py"
    path.write_text(OSCILLATOR)
    module = import_module(path)
    cfuncs = (module.model_terms, module.model_events, module.model_outputs)
    return tuple(Kernel(f.address, s, f) for f, s in zip(cfuncs, SIGNATURES, strict=True))


@pytest.fixture(scope="module")
def oscillators(tmp_path_factory):
    folder = tmp_path_factory.mktemp("oscillator")
    return {compiler: _oscillator(compiler, folder) for compiler in ("llvm", "numba")}


@pytest.fixture(scope="module")
def run(oscillators):
    def run(k=400.0, c=0.0, t_end=1.0, rtol=1e-10, atol=1e-12, events=False, force=0.0, ramp=None, sample_dt=1e-3,
            compiler="llvm", method="llvm"):
        p = np.array([k, c, force])
        plan = InputPlan(ramps={"x": ramp}) if ramp else InputPlan(constants={"x": 0.0})
        arrays = plan.arrays(["x"])
        mask = np.array([events])
        return integrator(method).integrate(oscillators[compiler], np.array([1.0, 0.0]), 0.0, t_end, p, *arrays,
                                            rtol, atol, 1e-4, 1e-2, sample_dt, 0.0, mask, 10_000_000)
    return run


def test_both_compilers_give_one_solution(run):
    llvm, numba = run(c=4.0), run(c=4.0, compiler="numba")
    assert llvm[0] == numba[0] and llvm[5] == numba[5]
    np.testing.assert_allclose(llvm[4][: llvm[5]], numba[4][: numba[5]], rtol=0, atol=1e-12)


@pytest.mark.parametrize("events", [False, True])
@pytest.mark.parametrize("compiler", ["llvm", "numba"])
def test_both_integrators_give_the_same_bits(run, compiler, events):
    # dopri_ir repeats dopri's arithmetic operation for operation: every returned number is equal.
    ramp = Ramp(0.0, 0.3)
    ir, nb = (run(c=4.0, force=50.0, ramp=ramp, events=events, rtol=1e-8, sample_dt=1.3e-3, compiler=compiler,
                  method=method) for method in ("llvm", "numba"))
    assert ir[0] == nb[0] and ir[1] == nb[1] and ir[5:] == nb[5:]
    assert np.array_equal(ir[2], nb[2])
    assert np.array_equal(ir[3][: ir[5]], nb[3][: nb[5]]) and np.array_equal(ir[4][: ir[5]], nb[4][: nb[5]])


@pytest.mark.parametrize("kind", [0, 1, 2])
def test_both_integrators_give_the_same_inputs_and_outputs(oscillators, kind):
    # The inputs at many times (a ramp of each kind and a table column, between and on its rows),
    # through the derivative (the acceleration holds f x(t)) and the named output.
    plan = InputPlan(ramps={"x": Ramp(0.1, 0.4, kind)})
    table = InputPlan(columns={"x": np.sin(np.arange(9.0))}, grid_t0=0.05, grid_dt=0.1)
    t = np.concatenate([np.linspace(-0.1, 1.0, 97), 0.05 + 0.1 * np.arange(9)])
    states = np.column_stack([np.cos(t), np.sin(3 * t)])
    p = np.array([400.0, 4.0, 50.0])
    for inputs in (plan.arrays(["x"]), table.arrays(["x"])):
        ir, nb = integrator("llvm"), integrator("numba")
        kernels_ = oscillators["llvm"]
        d_ir = ir.evaluate_derivatives(kernels_, t, states, np.tile(p, (t.size, 1)), *inputs)
        d_nb = nb.evaluate_derivatives(kernels_, t, states, np.tile(p, (t.size, 1)), *inputs)
        assert np.array_equal(d_ir, d_nb)
        assert np.array_equal(ir.evaluate_outputs(kernels_, t, states, p, *inputs, 1),
                              nb.evaluate_outputs(kernels_, t, states, p, *inputs, 1))
    ramp_x = (d_ir[:, 1] + p[0] * states[:, 0] + p[1] * states[:, 1]) / p[2]  # the last inputs: the table's
    assert ramp_x[t.size - 9:] == pytest.approx(np.sin(np.arange(9.0)), abs=1e-12)  # on its rows, the rows


def _exact(t, k, c):
    wn = math.sqrt(k)
    zeta = c / (2 * wn)
    wd = wn * math.sqrt(1 - zeta**2)
    return np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta * wn / wd * np.sin(wd * t))


@pytest.mark.parametrize("c", [0.0, 4.0])
def test_samples_follow_the_closed_form(c, run):
    status, t, y, ts, ys, n, n_rhs, _, steps = run(c=c)
    assert status == integrator().STATUS_DONE and t == pytest.approx(1.0)
    assert np.max(np.abs(ys[:n, 0] - _exact(ts[:n], 400.0, c))) < 1e-8
    assert 0 < steps and n_rhs >= 1 + 6 * steps  # six new evaluations an attempt (FSAL), some rejected


def test_dense_output_error_falls_as_tolerance_tightens(run):
    # Samples off the step grid test the continuous extension as well as the steps.
    errors = []
    for rtol in (1e-7, 1e-8, 1e-9, 1e-10):
        _, _, _, ts, ys, n, *_ = run(rtol=rtol, atol=rtol * 1e-2, sample_dt=1.7e-3)
        errors.append(np.max(np.abs(ys[:n, 0] - _exact(ts[:n], 400.0, 0.0))))
    assert all(coarse > 5 * fine for coarse, fine in zip(errors, errors[1:], strict=False))
    assert errors[-1] < 1e-9


def test_event_is_located_on_the_crossing(run):
    status, t, y, *_ = run(events=True)
    # q = cos(20 t) first reaches -0.5 at 20 t = 2 pi / 3.
    assert status == integrator().STATUS_EVENT
    assert t == pytest.approx(2 * math.pi / 3 / 20, abs=1e-10)
    assert y[0] == pytest.approx(-0.5, abs=1e-9)


def test_ramped_input_drives_the_model(run):
    # q'' = -400 q - 40 q' + 400 x(t), critically damped, with x ramped from 0 to 1 over 0.2 s:
    # q leaves its start at 1 towards 0, then settles at the new equilibrium x = 1. Without the
    # input it would settle at 0.
    _, _, _, ts, ys, n, *_ = run(k=400.0, c=40.0, force=400.0, ramp=Ramp(0.0, 0.2), t_end=2.0)
    assert ys[:n, 0].min() < 0.9
    assert ys[n - 1, 0] == pytest.approx(1.0, abs=1e-4)


def test_quintic_smooth_step():
    quintic = integrator("numba").quintic
    assert quintic(0.0) == 0.0 and quintic(1.0) == 1.0 and quintic(0.5) == 0.5
    assert quintic(-3.0) == 0.0 and quintic(4.0) == 1.0  # clamped: no runaway after the ramp
