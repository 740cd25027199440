"""Compiled models: the fast path.

:func:`compile_assembly` turns an assembly factory into a :class:`Model` (derived once, code
generated, compiled to machine code and cached on disk). A model is immutable; its inputs are described by
an :class:`InputPlan`; runs are prepared and solved by :mod:`backhand.mechanics.problem`.
Parameters are run-time values: changing them never recompiles.
"""

from __future__ import annotations

import difflib
import logging
import subprocess
import sys
import threading
import time
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np
import pandas as pd

from backhand.errors import InputError
from backhand.mechanics import cache, codegen, kernels
from backhand.mechanics.assembly import Assembly

log = logging.getLogger(__name__)

QUINTIC_UP, QUINTIC_DOWN, LINEAR_DOWN = 0, 1, 2


# A run's results inside the package: name -> (samples,) float array (a DataFrame reads the same).
Columns = Mapping[str, np.ndarray]


def columns(frame: Columns | pd.DataFrame, names: list[str]) -> np.ndarray:
    """Named columns of a results frame, or of a name -> array mapping, as one float array (rows x
    names). Column by column: pandas selects a sub-frame (``frame[names]``) about seven times slower."""
    return np.column_stack([np.asarray(frame[name], dtype=float) for name in names])


def results_frame(columns: Columns) -> pd.DataFrame:
    """A results frame from name -> (rows,) float array. Inside a run results pass as such
    mappings: pandas reads one column in about 40 us and builds a frame from a mapping of a
    hundred columns in about a millisecond, from one two-dimensional array in a tenth of that."""
    return pd.DataFrame(np.column_stack(list(columns.values())), columns=column_index(tuple(columns)))


def column_index(names: tuple[str, ...]) -> pd.Index:
    """The column labels of a results frame: pandas builds its string index from a list in 70 us
    for a trial's 300 columns (20 us for three), three times the frame itself, so the labels are
    made once per set of names (runs of one kind share them) and each frame gets its own view
    (the labels shared; a name given to one frame's index stays its own)."""
    return _labels(names).view()


@lru_cache(maxsize=64)
def _labels(names: tuple[str, ...]) -> pd.Index:
    return pd.Index(names)


@dataclass(frozen=True)
class Ramp:
    """A smooth step between two times: quintic up (0 to 1), quintic down or linear down."""

    start: float
    end: float
    kind: int = QUINTIC_UP


@dataclass
class InputPlan:
    """How each time-varying input is produced: a ramp, a constant, or a column sampled on a
    uniform time grid (``grid_t0`` + k ``grid_dt``). Every input of the model must be given, and
    only inputs of the model: :meth:`arrays` refuses a missing or unknown name."""

    ramps: dict[str, Ramp] = field(default_factory=dict)
    constants: dict[str, float] = field(default_factory=dict)
    columns: dict[str, np.ndarray] = field(default_factory=dict)
    grid_t0: float = 0.0
    grid_dt: float = 1.0

    def names(self) -> set[str]:
        return set(self.ramps) | set(self.constants) | set(self.columns)

    def arrays(self, names: list[str]):
        given = self.names()
        missing = [name for name in names if name not in given]
        unknown = sorted(given - set(names))
        if missing:
            raise InputError(missing[0], "this model input is not given", "add it to the InputPlan (ramp, constant "
                             "or column)")
        if unknown:
            raise InputError(unknown[0], "not an input of this model", f"the model's inputs are {', '.join(names)}")
        kind = np.zeros(len(names), dtype=np.int64)
        index = np.zeros(len(names), dtype=np.int64)
        ramps, table_cols = [], []
        n_rows = max([len(c) for c in self.columns.values()] or [1])
        for i, name in enumerate(names):
            if name in self.ramps:
                r = self.ramps[name]
                kind[i], index[i] = 0, len(ramps)
                ramps.append((r.start, r.end, float(r.kind)))
            else:
                column = self.columns[name] if name in self.columns else np.full(n_rows, float(self.constants[name]))
                if len(column) != n_rows:
                    raise InputError(name, f"column of {len(column)} rows, others have {n_rows}")
                kind[i], index[i] = 1, len(table_cols)
                table_cols.append(np.asarray(column, dtype=float))
        ramp_array = np.array(ramps, dtype=float).reshape(-1, 3) if ramps else np.zeros((1, 3))
        table = np.column_stack(table_cols) if table_cols else np.zeros((1, 1))
        return kind, index, ramp_array, float(self.grid_t0), float(self.grid_dt), np.ascontiguousarray(table)


@dataclass(frozen=True)
class Model:
    """A compiled assembly: names, its compiled functions (``pointers.Kernel`` objects) and the
    integrator that runs them. Holds no run state; safe to share between threads. Integrate it
    through :mod:`backhand.mechanics.problem`."""

    key: str
    functions: tuple = field(repr=False)
    integrator: object = field(repr=False)
    coordinates: tuple[str, ...]
    parameters: tuple[str, ...]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    output_units: tuple[str, ...]
    events: tuple[str, ...]
    factory: Callable[[], Assembly] = field(repr=False)
    parameter_index: Mapping[str, int] = field(init=False, repr=False)

    def __post_init__(self):
        object.__setattr__(self, "parameter_index", {name: i for i, name in enumerate(self.parameters)})

    @property
    def n(self) -> int:
        return len(self.coordinates)

    def parameter_vector(self, values: Mapping[str, float]) -> np.ndarray:
        """The run-time parameter vector from values by name: every parameter must be given, and
        a name the model does not have is refused (a misspelt name would otherwise change nothing)."""
        unknown = [name for name in values if name not in self.parameter_index]
        if unknown:
            raise unknown_name("parameter", unknown[0], self.parameters, self.key)
        missing = [name for name in self.parameters if name not in values]
        if missing:
            raise InputError(missing[0], f"model {self.key!r} needs this parameter", "give every model parameter")
        return np.array([float(values[name]) for name in self.parameters])

    def vector_from(self, values: Mapping[str, float]) -> np.ndarray:
        """The parameter vector from a larger set of values (a whole racket's, say, for a rig that
        clamps the frame and so has no frame masses): every model parameter must be among them."""
        return self.parameter_vector({name: values[name] for name in self.parameters if name in values})

    def state(self, q: Mapping[str, float] | None = None, u: Mapping[str, float] | None = None) -> np.ndarray:
        """An initial state from coordinate values and speeds by name (others zero)."""
        q, u = q or {}, u or {}
        for name in list(q) + list(u):
            if name not in self.coordinates:
                raise KeyError(f"{self.key}: no coordinate {name!r}")
        return np.array([q.get(c, 0.0) for c in self.coordinates] + [u.get(c, 0.0) for c in self.coordinates])

    def derivative(self, p: np.ndarray, y: np.ndarray, inputs: tuple, t: float = 0.0) -> np.ndarray:
        """The state derivative at one point; ``inputs`` are packed (``InputPlan.arrays``)."""
        return self.derivatives(p, y, inputs, t)[0]

    def derivatives(self, p: np.ndarray, y: np.ndarray, inputs: tuple, t=0.0) -> np.ndarray:
        """The state derivative at many points, (points x states), in one compiled call: ``p``
        (points x parameters), ``y`` (points x states) and ``t`` (points) broadcast against each other."""
        p, y, t = np.atleast_2d(np.asarray(p, float)), np.atleast_2d(np.asarray(y, float)), np.asarray(t, float)
        k = max(len(p), len(y), t.size)
        times = np.ascontiguousarray(np.broadcast_to(t.reshape(-1), (k,)))
        states = np.ascontiguousarray(np.broadcast_to(y, (k, y.shape[1])))
        parameters = np.ascontiguousarray(np.broadcast_to(p, (k, p.shape[1])))
        return self.integrator.evaluate_derivatives(self.functions, times, states, parameters, *inputs)

    def integrate(self, y0: np.ndarray, t0: float, t_end: float, p: np.ndarray, inputs: tuple, *settings):
        """One integration by the compiled integrator (``dopri.integrate``'s arguments after the
        inputs: tolerances, step sizes, sampling, the enabled events, the step limit)."""
        return self.integrator.integrate(self.functions, np.ascontiguousarray(y0, float), t0, t_end,
                                         np.ascontiguousarray(p, float), *inputs, *settings)

    def output_values(self, times: np.ndarray, states: np.ndarray, p: np.ndarray, inputs: tuple) -> np.ndarray:
        """The named outputs at each state, (samples x outputs)."""
        return self.integrator.evaluate_outputs(self.functions, np.asarray(times, float),
                                                np.ascontiguousarray(states), np.ascontiguousarray(p, float),
                                                *inputs, len(self.outputs))

    def output_frame(self, times: np.ndarray, states: np.ndarray, p: np.ndarray, inputs: tuple) -> pd.DataFrame:
        values = self.output_values(times, states, p, inputs)
        # Units are in the column names and in Model.output_units; no DataFrame.attrs, which
        # pandas deep-copies on every operation.
        return pd.DataFrame(np.column_stack([times, values]), columns=["time_s", *self.outputs])


def unknown_name(kind: str, name: str, known, owner: str) -> InputError:
    """The refusal of a name that is not one of ``known``, with the closest matches."""
    close = difflib.get_close_matches(name, list(known), n=3)
    fix = f"did you mean {', '.join(close)}?" if close else f"{owner} has {len(known)} {kind}s"
    return InputError(name, f"not a {kind} of {owner}", fix)


_LOADED: dict[tuple[str, str], Model] = {}


def compile_assembly(key: str, factory: Callable[[], Assembly]) -> Model:
    """The compiled model for an assembly: from the cache when it is there and intact, else from the
    source shipped with the package, else derived afresh (in a child process with a fixed hash seed,
    so that two builds of the same source are the same bytes)."""
    return compile_assemblies({key: factory})[key]


def compile_assemblies(factories: Mapping[str, Callable[[], Assembly]]) -> dict[str, Model]:
    """:func:`compile_assembly` for several assemblies (with ``BACKHAND_COMPILER=numba``, their
    kernels compiled while numba's integrator compiles in its children on a first run)."""
    loaded_keys = {key: (codegen.cache_key(key), kernels.compiler()) for key in factories}
    with _COMPILE_GUARD:  # one first load at a time in a process (threads may ask at once)
        _load_missing(factories, loaded_keys)
    return {key: _LOADED[loaded_keys[key]] for key in factories}


def _load_missing(factories, loaded_keys) -> None:
    missing = [key for key in factories if loaded_keys[key] not in _LOADED]
    if missing:
        choice = kernels.compiler()
        pending = None if choice in _INTEGRATORS or choice == "llvm" else _start_numba_integrator()
        compiled = {key: _functions(key, factories[key], loaded_keys[key][0]) for key in missing}
        if pending:  # numba's integrator compiled in its children meanwhile
            _INTEGRATORS[choice] = _finish_numba_integrator(*pending)
        shared = integrator()
        for key, (functions, header) in compiled.items():
            _LOADED[loaded_keys[key]] = Model(key, functions, shared, *(tuple(header[name]) for name in HEADER),
                                              factories[key])


# What a model module declares about itself, read from its source (never imported in the LLVM path).
HEADER = ("COORDINATES", "PARAMETERS", "INPUTS", "OUTPUTS", "OUTPUT_UNITS", "EVENTS")


def read_header(source: str) -> dict:
    """The names a generated model module declares (``COORDINATES = [...]``, ...), from its text."""
    import ast

    found = {}
    header = source.split("\n@", 1)[0]  # the names come before the first decorated function
    for node in ast.parse(header).body:
        if isinstance(node, ast.Assign) and len(node.targets) == 1 and getattr(node.targets[0], "id", None) in HEADER:
            found[node.targets[0].id] = ast.literal_eval(node.value)
    missing = [name for name in HEADER if name not in found]
    if missing:
        raise ImportError(f"not a generated model module (no {missing[0]})")
    return found


def _functions(key: str, factory: Callable[[], Assembly], full_key: str):
    """An assembly's compiled functions and header: LLVM kernels from its generated source, or
    numba's cfuncs from importing the generated module (``BACKHAND_COMPILER=numba``)."""
    from backhand.mechanics.pointers import SIGNATURES, Kernel

    def generate() -> str:
        shipped = codegen.shipped_source(key)
        if shipped is not None:
            return shipped
        progress(f"deriving the equations of motion of {key} (once per version; about a minute)")
        started = time.perf_counter()
        source = codegen.generate_in_child(factory)
        progress(f"derived {key} in {time.perf_counter() - started:.0f} s")
        return source

    if kernels.compiler() == "llvm":
        _, source = cache.generated_source(full_key, generate, read_header)
        try:
            return kernels.model_kernels(source), read_header(source)
        except NotImplementedError as exc:  # a construct the translator does not take: numba compiles it
            progress(f"warning: {key} is compiled by numba: the LLVM translator does not take {exc}")
    module = cache.load_generated(full_key, generate, codegen.check_module)
    cfuncs = (module.model_terms, module.model_events, module.model_outputs)
    functions = tuple(Kernel(f.address, signature, f) for f, signature in zip(cfuncs, SIGNATURES, strict=True))
    return functions, {name: getattr(module, name) for name in HEADER}


# numba's integrator's compiled entry points, in the order every process loads them.
ENTRY_POINTS = ("integrate", "evaluate_derivatives", "evaluate_outputs")
_INTEGRATORS: dict[str, object] = {}  # compiler -> its integrator
_COMPILE_GUARD = threading.RLock()


def integrator(compiler: str | None = None):
    """The one integrator of a compiler (default this process's, ``kernels.compiler``):
    ``mechanics.dopri_ir`` (LLVM, the default; well under a second to compile on a first run) or
    ``mechanics.dopri`` compiled by numba. The two give the same numbers to the last bit."""
    choice = compiler or kernels.compiler()
    with _COMPILE_GUARD:
        if choice not in _INTEGRATORS:
            if choice == "llvm":
                from backhand.mechanics import dopri_ir

                _INTEGRATORS[choice] = dopri_ir.integrator()
            else:
                _INTEGRATORS[choice] = _finish_numba_integrator(*_start_numba_integrator())
        return _INTEGRATORS[choice]


def _start_numba_integrator():
    """numba's integrator (``mechanics/dopri.py``, copied into the model cache): compiled on a first
    run in two child processes (numba compiles one function at a time in a process), then loaded
    here in one fixed order, in every process.

    Entry points share callees (``model_rhs``, ``evaluate_inputs``), compiled into each caller's
    library, and the code an entry point runs depends on what the process compiled or loaded
    before it: copies optimised inside different callers differ in the last bits. Measured on
    trial 36: the one-point derivative gave other last digits once ``integrate`` was loaded, and
    both gave others again when compiled in the process that ran them, so the initial grip
    forces, and from them every peak load, differed in the 13th digit between the first run after a
    compile, a later run and a Dask worker. Compiling only in children and loading in one order
    makes a run's numbers the same in every process."""
    import numba
    from numba.core.errors import NumbaExperimentalFeatureWarning

    warnings.filterwarnings("ignore", category=NumbaExperimentalFeatureWarning)  # first-class functions
    source = (cache.PACKAGE_DIR / "mechanics" / "dopri.py").read_text()
    key = f"integrator-{cache.source_digest(['mechanics/dopri.py', 'mechanics/pointers.py'], numba.__version__)}"
    module = cache.load_generated(key, lambda: source)
    path = Path(module.__file__)
    if all(any((path.parent / "__pycache__").glob(f"{path.stem}.{entry}-*.nbi")) for entry in ENTRY_POINTS):
        return module, []
    progress("compiling the integrator (once per version and machine)")
    # integrate, the longest to compile, alone in one child and the other two in the other
    parts = (ENTRY_POINTS[:1], ENTRY_POINTS[1:])
    return module, [(part, subprocess.Popen([sys.executable, "-m", "backhand.mechanics.model", "--compile", str(path),
                                             *part], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE))
                    for part in parts]


def _finish_numba_integrator(module, children):
    for part, child in children:
        _, err = child.communicate()
        if child.returncode != 0:  # compiled below, in this process
            last = (err.decode(errors="replace").strip().splitlines() or ["no message"])[-1]
            progress(f"warning: compiling {', '.join(part)} in a child failed ({last}); compiling here, "
                     "where the last digits can differ from a later run's")
    for entry in ENTRY_POINTS:
        _call(module, entry)
    return module


def _call(module, entry: str) -> None:
    """Call one entry point of the integrator on a model of one coordinate that does nothing: numba
    compiles it, or loads it from its cache."""
    null = kernels.model_kernels(kernels.NULL_MODEL)
    y, p = np.zeros(2), np.ones(1)
    packed = (np.ones(1, dtype=np.int64), np.zeros(1, dtype=np.int64), np.zeros((1, 3)), 0.0, 1.0, np.zeros((1, 1)))
    if entry == "integrate":
        module.integrate(null, y, 0.0, 1e-9, p, *packed, 1e-6, 1e-6, 1e-9, 1e-9, 1.0, 0.0,
                         np.zeros(1, dtype=np.bool_), 0)
    elif entry == "evaluate_derivatives":
        module.evaluate_derivatives(null, np.zeros(1), y[None, :], p[None, :], *packed)
    else:
        module.evaluate_outputs(null, np.zeros(1), y[None, :], p, *packed, 0)


def progress(message: str) -> None:
    """One line on standard error: what a long first run is building."""
    print(f"backhand: {message}", file=sys.stderr, flush=True)


def derive_equations(key: str, factory: Callable[[], Assembly]):
    """The symbolic equations of an assembly (for the reference path), kept in the cache as a
    pickle with a checksum; a stale or damaged file is derived again."""
    import pickle

    path = cache.cache_dir() / f"{codegen.cache_key(key)}.equations.pickle"
    data = cache.read_checked(path)
    if data is not None:
        try:
            return pickle.loads(data)
        except Exception as exc:  # damaged: derive again
            log.warning("re-deriving %s: %s", key, exc)
    equations = factory().derive()
    cache.write_checked(path, pickle.dumps(equations))
    return equations


if __name__ == "__main__":  # a child of integrator(): --compile MODULE_PATH ENTRY...
    _module = cache.import_module(Path(sys.argv[2]))
    for _entry in sys.argv[3:]:
        _call(_module, _entry)
