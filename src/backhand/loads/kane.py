"""Compiled Kane joint loads: generated numpy code, in the model cache.

The symbolic derivation (:mod:`backhand.loads.kane_derivation`, about ten seconds) is printed as
a plain numpy module, vectorised over samples. The module ships with the package
(``backhand/generated/kane-chain.py``, checked by a test) and is derived afresh only when the
sources it records (:data:`SOURCES`) have changed; the cache (:mod:`backhand.mechanics.cache`)
keys it on those sources and the sympy version, with a checksum and atomic writes.

The same statements, one sample at a time, are also compiled to machine code by the models'
translator (:func:`kernel_source`, ``mechanics.kernels``) and run by default: over a trial's hundred
samples the numpy module's 3 000 array operations cost about 1.5 ms, their compiled form 0.2 ms.
``BACKHAND_COMPILER=numba`` keeps the numpy module (the reference, as for the models).
"""

from __future__ import annotations

import ast
import ctypes
import sys
from functools import lru_cache
from pathlib import Path

import numpy as np

from backhand.loads import kane_derivation
from backhand.loads.external import ResolvedLoads
from backhand.mechanics import cache, codegen
from backhand.motion.chain import LOADED_BODIES, ChainParameters, ChainState
from backhand.presets import listing
from backhand.version import __version__

_PARAMETER_FIELDS = {symbol: path.removeprefix("chain.") for path, symbol in listing.CHAIN.items()}
_COLUMN = {symbol: column for column, symbol in listing.JOINT_LOADS.items()}


SOURCES = ("loads/kane.py", "loads/kane_derivation.py", "motion/columns.py")  # all that shapes the module


def source_hash() -> str:
    return cache.source_digest(SOURCES, kane_derivation.DERIVATION_VERSION)


def cache_key() -> str:
    import sympy

    return f"kane-chain-{source_hash()}-{cache.source_digest((), sympy.__version__)[:6]}"


def generate_source() -> str:
    """Derive the joint loads and print them as a numpy module."""
    import sympy as sm
    from sympy.printing.numpy import NumPyPrinter

    solution, arguments = kane_derivation.derive()
    subexpressions, reduced = sm.cse(solution, symbols=sm.numbered_symbols("x"))
    printer = NumPyPrinter({"fully_qualified_modules": True})
    lines = [
        f'"""Kane joint loads of the prescribed chain, by backhand {__version__}. Do not edit."""',
        "import numpy",
        "",
        f'SOURCE_HASH = "{source_hash()}"',
        f"ARGUMENTS = {list(kane_derivation.ARGUMENTS)!r}",
        f"OUTPUTS = {list(kane_derivation.UNKNOWNS)!r}",
        "",
        "",
        "def joint_loads(x):",
        '    """x: (len(ARGUMENTS), m) array; returns (len(OUTPUTS), m)."""',
        f"    ({', '.join(str(a) for a in arguments)},) = x",
    ]
    lines += [f"    {s} = {printer.doprint(e)}" for s, e in subexpressions]
    lines.append(f"    out = numpy.empty(({len(reduced)}, x.shape[1]))")
    lines += [f"    out[{i}] = {printer.doprint(e)}" for i, e in enumerate(reduced)]
    lines.append("    return out")
    return "\n".join(lines) + "\n"


@lru_cache(maxsize=1)
def compiled():
    """The generated module: from the model cache, else from the copy shipped with the package
    (when it was generated from today's sources), else derived now."""

    def generate() -> str:
        shipped = codegen.SHIPPED / "kane-chain.py"
        if shipped.is_file() and f'SOURCE_HASH = "{source_hash()}"' in (text := shipped.read_text()):
            return text
        print("backhand: deriving the joint loads of the arm (once per version; a few seconds)", file=sys.stderr,
              flush=True)
        return generate_source()

    return cache.load_generated(cache_key(), generate, _checked)


def kernel_source(module_source: str) -> str:
    """The numpy module's ``joint_loads`` as a model's straight-line ``model_outputs`` for
    ``mechanics.kernels``: one sample, its arguments in ``y`` and its loads in ``out``. A rewrite
    of the printed statements (``numpy.sin`` -> ``math.sin``, the unpacking -> one read each), so
    the two are one definition."""
    tree = ast.parse(module_source)
    function = next(f for f in tree.body if isinstance(f, ast.FunctionDef) and f.name == "joint_loads")
    n_in, n_out = len(kane_derivation.ARGUMENTS), len(kane_derivation.UNKNOWNS)
    lines = [f"    y = carray(pointers.as_pointer(y_at), ({n_in},))",
             f"    out = carray(pointers.as_pointer(out_at), ({n_out},))"]
    for statement in function.body:
        if isinstance(statement, ast.Assign) and isinstance(statement.targets[0], ast.Tuple):
            lines += [f"    {name.id} = y[{i}]" for i, name in enumerate(statement.targets[0].elts)]
        elif isinstance(statement, ast.Assign) and not (
                isinstance(statement.targets[0], ast.Name) and statement.targets[0].id == "out"):
            for node in ast.walk(statement):
                if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id == "numpy":
                    node.value.id = "math"
            lines.append(f"    {ast.unparse(statement)}")
    return "\n".join([
        "def model_terms(t, y_at, p_at, x_at, mass_at, accel_at):", "    pass", "", "",
        "def model_events(t, y_at, p_at, x_at, g_at):", "    pass", "", "",
        "def model_outputs(t, y_at, p_at, x_at, ydot_at, out_at):", *lines, ""])


@lru_cache(maxsize=1)
def joint_load_kernel():
    """The compiled one-sample joint loads as a C function, or None where the numpy module is
    used (``BACKHAND_COMPILER=numba``)."""
    from backhand.mechanics import kernels

    if kernels.compiler() != "llvm":
        return None
    source = kernel_source(Path(compiled().__file__).read_text())
    try:  # (model_kernels compiles one source once, whichever thread asks)
        address = kernels.model_kernels(source)[2].__wrapper_address__()
    except NotImplementedError as exc:  # a construct the translator does not take: numpy then
        print(f"backhand: warning: the joint loads run as numpy ({exc})", file=sys.stderr, flush=True)
        return None
    # ctypes releases the GIL for each call, so the other thread of a trial runs meanwhile
    return ctypes.CFUNCTYPE(None, ctypes.c_double, *[ctypes.c_size_t] * 5)(address)


def joint_load_rows(x: np.ndarray) -> np.ndarray:
    """The generated joint loads of ``x`` (len(ARGUMENTS), m): compiled, else the numpy module."""
    kernel = joint_load_kernel()
    if kernel is None:
        return compiled().joint_loads(x)
    rows = np.ascontiguousarray(x.T)
    out = np.empty((rows.shape[0], len(kane_derivation.UNKNOWNS)))
    row_in, row_out = rows.strides[0], out.strides[0]
    start_in, start_out = rows.ctypes.data, out.ctypes.data
    for k in range(rows.shape[0]):
        kernel(0.0, start_in + k * row_in, 0, 0, 0, start_out + k * row_out)
    return out.T


def _checked(module):
    if list(module.ARGUMENTS) != list(kane_derivation.ARGUMENTS):
        raise ImportError("argument list does not match")
    return module


def parameter_vector(params: ChainParameters) -> np.ndarray:
    # The derivation keeps the listing's signed G (gravity = G N3); the chain holds the magnitude.
    return np.array([-params.gravity_m_s2 if n == "G" else getattr(params, _PARAMETER_FIELDS[n])
                     for n in kane_derivation.PARAMETERS])


def evaluate(state: ChainState, params: ChainParameters,
             loads: dict[str, ResolvedLoads]) -> dict[str, np.ndarray]:
    """The 14 joint loads by their column names (:data:`backhand.presets.listing.JOINT_LOADS`), each (m,)."""
    q, qd, qdd = state.inputs
    m = len(state)
    rows = [q.T, qd.T, qdd.T, np.repeat(parameter_vector(params)[:, None], m, axis=1)]
    for body in LOADED_BODIES:
        kin = state.bodies[body]
        res = loads[body]
        if len(res.forces):
            # Several forces reduce exactly to their sum at the first one's point plus a couple.
            arm = res.arms[0]
            couple = res.couple + np.cross(res.arms - arm, res.forces).sum(axis=0)
        else:
            arm, couple = np.zeros((m, 3)), res.couple
        rows += [res.total_force.T, kin.to_body(arm).T, couple.T]
    x = np.ascontiguousarray(np.vstack(rows))
    out = joint_load_rows(x)
    return {_COLUMN[symbol]: row for symbol, row in zip(kane_derivation.UNKNOWNS, out, strict=True)}
