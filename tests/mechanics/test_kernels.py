"""The LLVM kernels (the default compiler) against the generated Python they are translated from,
and against numba's compilation of it; a run's numbers the same in every process."""

import ctypes
import json
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from backhand.mechanics import codegen, kernels
from backhand.mechanics.pointers import SIGNATURES
from backhand.models.backhand import SHIPPED


@pytest.mark.parametrize("key", sorted(SHIPPED))
def test_each_kernel_equals_the_python_it_is_translated_from(key):
    source = (codegen.SHIPPED / f"{key}.py").read_text()
    python = kernels.python_functions(source)
    terms, events, outputs = (ctypes.CFUNCTYPE(None, ctypes.c_double, *[ctypes.c_void_p] * len(sig.args[1:]))(
        k.__wrapper_address__()) for k, sig in zip(kernels.model_kernels(source), SIGNATURES, strict=True))
    n, n_out, n_events = python["N_COORDINATES"], python["N_OUTPUTS"], max(python["N_EVENTS"], 1)
    rng = np.random.default_rng(7)
    checked = 0
    for _ in range(20):
        y = rng.normal(scale=0.2, size=2 * n)
        p = rng.uniform(0.5, 1.5, size=max(len(python["PARAMETERS"]), 1))
        x = rng.normal(size=max(len(python["INPUTS"]), 1))
        ydot = rng.normal(size=2 * n)
        t = float(rng.uniform(0, 0.01))
        pairs = []
        for function, kernel, arrays, sizes in (
                ("model_terms", terms, (y, p, x), (n * n, n)),
                ("model_events", events, (y, p, x), (n_events,)),
                ("model_outputs", outputs, (y, p, x, ydot), (n_out,))):
            expected = [np.zeros(size) for size in sizes]
            got = [np.zeros(size) for size in sizes]
            python[function](t, *arrays, *expected)
            kernel(t, *[a.ctypes.data for a in (*arrays, *got)])
            pairs += list(zip(expected, got, strict=True))
        for expected, got in pairs:
            finite = np.isfinite(expected)
            assert np.array_equal(finite, np.isfinite(got))
            scale = np.max(np.abs(expected[finite]), initial=1.0)
            np.testing.assert_allclose(got[finite], expected[finite], rtol=1e-9, atol=1e-12 * scale)
            checked += int(finite.sum())
    assert checked > 20 * (n + n_out) // 2  # the random states were mostly admissible


def test_the_translator_names_what_it_does_not_take():
    source = kernels.NULL_MODEL.replace("accel[0] = 0.0", "accel[0] = math.tan(t)")
    kernels.translate(kernels.NULL_MODEL, "backhand_test")  # the unchanged one is taken
    with pytest.raises(NotImplementedError, match="math.tan"):
        kernels.translate(source, "backhand_test")
    with pytest.raises(NotImplementedError, match="indexing dy"):
        kernels.translate(kernels.NULL_MODEL.replace("accel[0] = 0.0", "dy[0] = 1.0"), "backhand_test")
    with pytest.raises(NotImplementedError, match="line"):  # a loop is not straight-line code
        kernels.translate(kernels.NULL_MODEL.replace("    accel[0] = 0.0", "    for i in range(1):\n        pass"),
                          "backhand_test")


def test_an_unknown_compiler_is_refused(monkeypatch):
    from backhand.errors import InputError

    monkeypatch.setenv("BACKHAND_COMPILER", "gcc")
    with pytest.raises(InputError, match="BACKHAND_COMPILER"):
        kernels.compiler()


_PROBE = textwrap.dedent('''
    import json, numpy as np
    from backhand.models.backhand import model
    m = model("backhand-racket")
    n, n_in = len(m.coordinates), len(m.inputs)
    y = np.full(2 * n, 0.01)
    p = np.linspace(0.5, 1.5, len(m.parameters))
    packed = (np.ones(n_in, dtype=np.int64), np.arange(n_in, dtype=np.int64), np.zeros((1, 3)), 0.0, 1.0,
              np.linspace(-1, 1, n_in)[None, :])
    state = m.integrate(y, 0.0, 1e-4, p, packed, 1e-8, 1e-10, 1e-7, 1e-5, 1e-5, 0.0,
                        np.zeros(len(m.events), dtype=bool), 100000)[2]
    print(json.dumps([float(v).hex() for v in (*m.derivative(p, y, packed), *state)]))
''')


# numba compiles its integrator in each child (some 30 s for the two): the default, LLVM, stays in the fast set.
@pytest.mark.parametrize("compiler", ["llvm", pytest.param("numba", marks=pytest.mark.slow)])
def test_a_first_run_after_a_compile_gives_the_bits_of_every_later_run(tmp_path, compiler):
    """The regression of a sweep whose Dask worker and parent differed in the 13th digit: numba's
    compiled code depended on what the process had compiled or loaded before. The LLVM integrator's
    machine code is compiled once (its object file) and loaded, unchanged, by the later run."""
    env = dict(os.environ, BACKHAND_CACHE_DIR=str(tmp_path), BACKHAND_COMPILER=compiler)

    def probe():
        return subprocess.run([sys.executable, "-c", _PROBE], env=env, capture_output=True, text=True, check=True)

    first = probe()
    objects = {p: p.stat().st_mtime_ns for p in tmp_path.rglob("backhand_dopri_*.o")}
    later = probe()
    if compiler == "numba":
        assert "compiling" in first.stderr and "compiling" not in later.stderr
    else:
        assert len(objects) == 1 and {p: p.stat().st_mtime_ns for p in tmp_path.rglob("backhand_dopri_*.o")} == objects
    assert json.loads(first.stdout) == json.loads(later.stdout)
