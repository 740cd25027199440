"""Compiled Kane joint loads: generated numpy code, cached on disk.

The symbolic derivation (:mod:`backhand.motion.kane_derivation`, about ten seconds) runs once;
its result is printed as a plain numpy module, vectorised over samples, and written to the user
cache folder. The file name carries a key made of the derivation version, the package and sympy
versions and a hash of the derivation's source, so a change to any of them derives afresh. The
file ends in a checksum line; a file whose checksum does not match, or that fails to import, is
treated as corrupt and rebuilt.
"""

from __future__ import annotations

import hashlib
import sys
from functools import lru_cache
from pathlib import Path

import numpy as np

import backhand
from backhand.mechanics import codegen
from backhand.motion import kane_derivation
from backhand.motion.chain import LOADED_BODIES, ChainParameters, ChainState
from backhand.motion.external import ResolvedLoads

_PARAMETER_FIELDS = {
    "MB": "upper_arm_mass_kg", "MC": "forearm_mass_kg", "MD": "hand_mass_kg",
    "IB1": "upper_arm_inertia_1_kg_m2", "IB2": "upper_arm_inertia_2_kg_m2",
    "IB3": "upper_arm_inertia_3_kg_m2",
    "IC1": "forearm_inertia_1_kg_m2", "IC2": "forearm_inertia_2_kg_m2", "IC3": "forearm_inertia_3_kg_m2",
    "ID1": "hand_inertia_1_kg_m2", "ID2": "hand_inertia_2_kg_m2", "ID3": "hand_inertia_3_kg_m2",
    "L2": "thorax_to_shoulder_m", "L3": "shoulder_to_upper_arm_com_m", "L4": "upper_arm_length_m",
    "L6": "elbow_to_forearm_com_m", "L7": "forearm_length_m", "L9": "wrist_to_hand_com_m",
    "L35": "hand_com_offset_m", "G": "gravity_m_s2",
}


def cache_key() -> str:
    import sympy

    digest = hashlib.sha256()
    for part in (kane_derivation.DERIVATION_VERSION, backhand.__version__, sympy.__version__):
        digest.update(part.encode())
    for module in ("kane_derivation.py", "columns.py"):
        digest.update((Path(__file__).parent / module).read_bytes())
    return digest.hexdigest()[:16]


def generate_source() -> str:
    """Derive the joint loads and print them as a numpy module."""
    import sympy as sm
    from sympy.printing.numpy import NumPyPrinter

    solution, arguments = kane_derivation.derive()
    subexpressions, reduced = sm.cse(solution, symbols=sm.numbered_symbols("x"))
    printer = NumPyPrinter({"fully_qualified_modules": True})
    lines = [
        f'"""Kane joint loads of the prescribed chain, by backhand {backhand.__version__}. Do not edit."""',
        "import numpy",
        "",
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
    """The generated module, built on first use and cached on disk beside the compiled models
    (same folder, checksum and atomic write as :mod:`backhand.mechanics.codegen`)."""
    path = codegen.cache_dir() / f"kane-chain-{cache_key()}.py"
    if codegen.is_intact(path):
        try:
            return _checked(codegen.import_module(path))
        except Exception:  # corrupt or stale beyond the checksum's reach: rebuild
            sys.modules.pop(codegen.module_name(path), None)
    codegen.write_module(path, generate_source())
    return _checked(codegen.import_module(path))


def _checked(module):
    if list(module.ARGUMENTS) != list(kane_derivation.ARGUMENTS):
        raise ImportError("argument list does not match")
    return module


def parameter_vector(params: ChainParameters) -> np.ndarray:
    return np.array([getattr(params, _PARAMETER_FIELDS[n]) for n in kane_derivation.PARAMETERS])


def evaluate(state: ChainState, params: ChainParameters,
             loads: dict[str, ResolvedLoads]) -> dict[str, np.ndarray]:
    """The 14 joint loads by the listing's names, each (m,)."""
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
    out = compiled().joint_loads(x)
    return dict(zip(kane_derivation.UNKNOWNS, out, strict=True))
