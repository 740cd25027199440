"""From derived equations to a compiled, cached model module.

The module is Python source (readable, diffable): the model's three straight-line functions
(the mass matrix, the forcing and the accelerations solved from them; events; outputs) as numba
``cfunc`` functions of raw array addresses (``mechanics.pointers``), which ``mechanics.kernels``
translates to LLVM instead by default. It is kept in the model cache
(:mod:`backhand.mechanics.cache`) under a key that hashes every source shaping it (the assembly
code, the components, this printer, the calling convention) and the sympy and numba versions.
The models a first run needs ship their generated source with the package
(``backhand/generated``, regenerated and compared by a test); the others are derived on
first use in a child process with a fixed hash seed, so that two builds of one source agree to
the bit.
"""

from __future__ import annotations

import importlib
import json
import os
import subprocess
import sys
from functools import lru_cache

import sympy as sm
from sympy.printing.pycode import PythonCodePrinter

from backhand.mechanics import cache
from backhand.mechanics.assembly import Equations

CODEGEN_VERSION = "1"


# The package source that defines models: an edit to any of it makes a new cache key.
MODEL_SOURCES = ("mechanics/assembly.py", "mechanics/codegen.py", "mechanics/pointers.py", "components", "models")
SHIPPED = cache.PACKAGE_DIR / "generated"  # generated sources shipped with the package


def cache_key(assembly_key: str) -> str:
    """The model's cache name: its key and a hash of every source that shapes its code."""
    import numba
    import sympy

    clean = "".join(c if c.isalnum() or c in "-_" else "_" for c in assembly_key)
    versions = cache.source_digest((), sympy.__version__, numba.__version__)[:6]
    return f"{clean}-{source_hash()}-{versions}"


@lru_cache(maxsize=1)
def source_hash() -> str:
    """A hash of the sources that shape a generated model module (not of library versions: a
    shipped module stays valid Python whatever sympy printed it)."""
    return cache.source_digest(MODEL_SOURCES, CODEGEN_VERSION)


def shipped_source(assembly_key: str) -> str | None:
    """The generated source shipped with the package for this model, if it was generated from
    today's model source (its SOURCE_HASH line says); else None."""
    path = SHIPPED / f"{assembly_key}.py"
    if not path.is_file():
        return None
    text = path.read_text()
    return text if f'SOURCE_HASH = "{source_hash()}"' in text else None


def generate_in_child(factory) -> str:
    """Derive and print a model in a fresh interpreter with a fixed hash seed: sympy orders some
    terms by hash, so this makes every build of the same source the same bytes (and the same
    floating-point results). Falls back to this process for a factory the child cannot find."""
    registry = sys.modules.get(getattr(factory, "func", factory).__module__)  # a partial names its function
    key = next((k for k, f in getattr(registry, "FACTORIES", {}).items() if f is factory), None)
    if key is None:
        return generate_source(factory().derive())
    env = dict(os.environ, PYTHONHASHSEED="0")
    done = subprocess.run([sys.executable, "-m", "backhand.mechanics.codegen", registry.__name__, key],
                          env=env, capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"deriving {key} failed:\n{done.stderr[-2000:]}")
    return done.stdout


def check_module(module) -> None:
    """Refuse a cached module that is not a model module of this code generator."""
    for name in ("COORDINATES", "PARAMETERS", "INPUTS", "OUTPUTS", "EVENTS", "model_terms", "model_outputs"):
        if not hasattr(module, name):
            raise ImportError(f"not a generated model module (no {name})")


class _Printer(PythonCodePrinter):
    """Plain-Python printing that numba compiles: math functions, float literals."""

    def _print_Rational(self, expr):
        return f"({float(expr.p)!r}/{float(expr.q)!r})"

    def _print_Integer(self, expr):
        return f"{float(expr)!r}"

    def _print_Pow(self, expr, rational=False):
        base, exponent = expr.as_base_exp()
        if exponent.is_Integer and 1 < abs(int(exponent)) <= 4:
            # Repeated products are exact and faster than pow for small integer powers.
            factor = "(" + self._print(base) + ")"
            product = "*".join([factor] * abs(int(exponent)))
            return f"(1.0/({product}))" if exponent < 0 else f"({product})"
        if exponent == sm.S.Half:
            return f"math.sqrt({self._print(base)})"
        if exponent == -sm.S.Half:
            return f"(1.0/math.sqrt({self._print(base)}))"
        return super()._print_Pow(expr, rational)


def _print(expr) -> str:
    return _Printer({"fully_qualified_modules": True, "standard": "python3"}).doprint(expr)


def _body(assignments, results, indent="    ") -> list[str]:
    lines = [f"{indent}{sym} = {_print(expr)}" for sym, expr in assignments]
    lines += [f"{indent}{target} = {_print(expr)}" for target, expr in results]
    return lines


def _arrays(eq: Equations, names, indent="    ") -> list[str]:
    """The arrays behind a kernel's address arguments (``y = carray(pointers.as_pointer(y_at), (40,))``)."""
    n = len(eq.q)
    shapes = {"y": (2 * n,), "p": (max(len(eq.parameter_symbols), 1),), "x": (max(len(eq.input_symbols), 1),),
              "mass": (n, n), "accel": (n,), "g": (max(len(eq.events), 1),), "ydot": (2 * n,),
              "out": (max(len(eq.outputs), 1),)}
    return [f"{indent}{name} = carray(pointers.as_pointer({name}_at), {shapes[name]!r})" for name in names]


def _unpack(eq: Equations, with_udot: bool, indent="    ") -> list[str]:
    n = len(eq.q)
    lines = [f"{indent}{s} = y[{i}]" for i, s in enumerate(eq.q)]
    lines += [f"{indent}{s} = y[{n + i}]" for i, s in enumerate(eq.u)]
    lines += [f"{indent}{s} = p[{i}]" for i, s in enumerate(eq.parameter_symbols)]
    lines += [f"{indent}{s} = x[{i}]" for i, s in enumerate(eq.input_symbols)]
    if with_udot:
        lines += [f"{indent}{s} = ydot[{n + i}]" for i, s in enumerate(eq.udot)]
    return lines


def elimination_order(n: int, entries: list[tuple[int, int]]) -> list[int]:
    """An order of the coordinates for factorising a mass matrix with these nonzero upper entries:
    greedy minimum degree (the coordinate coupled to the fewest not yet eliminated goes first), so
    that the racket's string particles and ball, each coupled to the frame alone, are eliminated
    before the frame's dense block and create no new nonzeros."""
    coupled = {i: set() for i in range(n)}
    for i, j in entries:
        if i != j:
            coupled[i].add(j)
            coupled[j].add(i)
    order, remaining = [], set(range(n))
    while remaining:
        pivot = min(remaining, key=lambda k: (len(coupled[k] & remaining), k))
        neighbours = coupled[pivot] & remaining
        for k in neighbours:  # eliminating the pivot couples its neighbours with each other
            coupled[k] |= neighbours - {k}
        order.append(pivot)
        remaining.remove(pivot)
    return order


def solve_lines(n: int, entries: list[tuple[int, int]], indent="    ") -> list[str]:
    """Straight-line code solving ``mass accel = force`` for the accelerations: a Cholesky
    factorisation in :func:`elimination_order` that touches only the structural nonzeros, then the
    two triangular solves. Reads the locals ``mass_i_j`` (i <= j) and ``force_i``; writes ``accel_i``.

    Written out rather than looped because the pattern is known when the model is generated: a
    dense 20 x 20 factorisation in a loop cost as much as the racket's whole forcing."""
    order = elimination_order(n, entries)
    rank = {k: r for r, k in enumerate(order)}
    current = {}  # (row, column) by rank, row >= column: the name holding the updated entry
    for i, j in entries:
        a, b = sorted((rank[i], rank[j]), reverse=True)
        current[(a, b)] = f"mass_{min(i, j)}_{max(i, j)}"
    lines, factor = [], {}
    for k in range(n):
        c = order[k]
        lines.append(f"{indent}pivot_{c} = 1.0/math.sqrt({current[(k, k)]})")
        below = sorted(a for (a, b) in current if b == k and a > k)
        for a in below:
            factor[(a, k)] = f"chol_{order[a]}_{c}"
            lines.append(f"{indent}{factor[(a, k)]} = {current[(a, k)]}*pivot_{c}")
        for x, a in enumerate(below):
            for b in below[: x + 1]:
                name = f"update_{order[a]}_{order[b]}_{c}"
                previous = current.get((a, b))
                product = f"{factor[(a, k)]}*{factor[(b, k)]}"
                lines.append(f"{indent}{name} = {previous} - {product}" if previous else f"{indent}{name} = -{product}")
                current[(a, b)] = name
    for k in range(n):  # L z = force
        c = order[k]
        terms = "".join(f" - {factor[(k, b)]}*solved_{order[b]}" for b in range(k) if (k, b) in factor)
        lines.append(f"{indent}solved_{c} = (force_{c}{terms})*pivot_{c}")
    for k in reversed(range(n)):  # L^T accel = z
        c = order[k]
        terms = "".join(f" - {factor[(a, k)]}*accel_{order[a]}" for a in range(k + 1, n) if (a, k) in factor)
        lines.append(f"{indent}accel_{c} = (solved_{c}{terms})*pivot_{c}")
    return lines


def generate_source(eq: Equations) -> str:
    """Python source of the model functions."""
    n = len(eq.q)
    mass_entries = [(i, j) for i in range(n) for j in range(i, n) if eq.mass_matrix[i, j] != 0]
    # Two passes: the load components first (they are symbols in the forcing), then the rest.
    names = sm.numbered_symbols("c")
    subexprs, loads_reduced = sm.cse([e for _, e in eq.intermediates], symbols=names)
    subexprs += [(symbol, e) for (symbol, _), e in zip(eq.intermediates, loads_reduced, strict=True)]
    more, reduced = sm.cse([eq.mass_matrix[i, j] for i, j in mass_entries] + list(eq.forcing), symbols=names)
    subexprs += more
    mass_reduced, forcing_reduced = reduced[: len(mass_entries)], reduced[len(mass_entries):]

    out = [
        f'"""Generated by backhand.mechanics.codegen from assembly {eq.name!r}. Do not edit."""',
        "import math",
        "from numba import carray, cfunc",
        "",
        "from backhand.mechanics import pointers",
        "",
        f'SOURCE_HASH = "{source_hash()}"',
        f"N_COORDINATES = {n}",
        f"N_OUTPUTS = {len(eq.outputs)}",
        f"N_EVENTS = {len(eq.events)}",
        f"COORDINATES = {json.dumps(eq.coordinates)}",
        f"PARAMETERS = {json.dumps(eq.parameters)}",
        f"INPUTS = {json.dumps(eq.inputs)}",
        f"OUTPUTS = {json.dumps(list(eq.outputs))}",
        f"OUTPUT_UNITS = {json.dumps([o.unit for o in eq.outputs.values()])}",
        f"EVENTS = {json.dumps(list(eq.events))}",
        "",
        "",
        # fastmath: reassociation and FMA in the big expressions; numpy error model: no Python
        # exceptions from inside compiled code (a bad state shows as a non-finite one instead)
        '@cfunc(pointers.TERMS, cache=True, fastmath=True, error_model="numpy")',
        "def model_terms(t, y_at, p_at, x_at, mass_at, accel_at):",
        *_arrays(eq, ("y", "p", "x", "mass", "accel")),
        *_unpack(eq, with_udot=False),
        *_body(subexprs, []),
        *_body([], [(f"mass_{i}_{j}", e) for (i, j), e in zip(mass_entries, mass_reduced, strict=True)]),
        *_body([], [(f"force_{i}", e) for i, e in enumerate(forcing_reduced)]),
        *solve_lines(n, mass_entries),
        *[f"    mass[{i}, {j}] = mass_{i}_{j}" for i, j in mass_entries],
        *[f"    accel[{i}] = accel_{i}" for i in range(n)],
        "",
        "",
    ]
    for fname, signature, arrays, exprs_, with_udot in (
        ("model_events", "pointers.EVENTS", ("y", "p", "x", "g"), list(eq.events.values()), False),
        ("model_outputs", "pointers.OUTPUTS", ("y", "p", "x", "ydot", "out"), [o.expr for o in eq.outputs.values()],
         True),
    ):
        out += [f'@cfunc({signature}, cache=True, error_model="numpy")',
                f"def {fname}(t, {', '.join(a + '_at' for a in arrays)}):"]
        if exprs_:
            subs_, red_ = sm.cse(exprs_, symbols=sm.numbered_symbols("c"))
            out += _arrays(eq, arrays)
            out += _unpack(eq, with_udot=with_udot)
            out += _body(subs_, [(f"{arrays[-1]}[{i}]", e) for i, e in enumerate(red_)])
        else:
            out.append("    pass")
        out += ["", ""]
    return "\n".join(out)


if __name__ == "__main__":  # the child of generate_in_child: python -m backhand.mechanics.codegen MODULE KEY
    registry = importlib.import_module(sys.argv[1])
    sys.stdout.write(generate_source(registry.FACTORIES[sys.argv[2]]().derive()))
