"""Compiled models and runs: the fast path.

:func:`compile_assembly` turns an assembly factory into a :class:`Model` (derived once, code
generated, numba-compiled and cached on disk). A model is immutable; a run takes a parameter
mapping, an initial state and an :class:`InputPlan`, and returns a :class:`Run` holding sampled
states. Parameters are run-time values: changing them never recompiles.
"""

from __future__ import annotations

import logging
import sys
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from backhand.errors import InputError
from backhand.mechanics import codegen
from backhand.mechanics.assembly import Assembly

log = logging.getLogger(__name__)

QUINTIC_UP, QUINTIC_DOWN, LINEAR_DOWN = 0, 1, 2


@dataclass(frozen=True)
class Ramp:
    """A smooth step between two times: quintic up (0 to 1), quintic down or linear down."""

    start: float
    end: float
    kind: int = QUINTIC_UP


@dataclass
class InputPlan:
    """How each time-varying input is produced: a ramp, a constant, or a column sampled on a
    uniform time grid (``grid_t0`` + k ``grid_dt``)."""

    ramps: dict[str, Ramp] = field(default_factory=dict)
    constants: dict[str, float] = field(default_factory=dict)
    columns: dict[str, np.ndarray] = field(default_factory=dict)
    grid_t0: float = 0.0
    grid_dt: float = 1.0

    def arrays(self, names: list[str]):
        kind = np.zeros(len(names), dtype=np.int64)
        index = np.zeros(len(names), dtype=np.int64)
        ramps, table_cols = [], []
        n_rows = max([len(c) for c in self.columns.values()] or [1])
        for i, name in enumerate(names):
            if name in self.ramps:
                r = self.ramps[name]
                kind[i], index[i] = 0, len(ramps)
                ramps.append((r.start, r.end, float(r.kind)))
            elif name in self.columns:
                kind[i], index[i] = 1, len(table_cols)
                table_cols.append(np.asarray(self.columns[name], dtype=float))
            else:
                kind[i], index[i] = 1, len(table_cols)
                table_cols.append(np.full(n_rows, float(self.constants.get(name, 0.0))))
        ramp_array = np.array(ramps, dtype=float).reshape(-1, 3) if ramps else np.zeros((1, 3))
        table = np.column_stack(table_cols) if table_cols else np.zeros((1, 1))
        if table.shape[0] == 1:
            table = np.ascontiguousarray(table)
        return kind, index, ramp_array, float(self.grid_t0), float(self.grid_dt), np.ascontiguousarray(table)


@dataclass
class Run:
    """One integration: where it stopped, and the states sampled on the output grid."""

    status: int
    t: float
    y: np.ndarray
    times: np.ndarray
    states: np.ndarray
    n_rhs: int
    event: str | None


@dataclass(frozen=True)
class Model:
    """A compiled assembly. Holds no run state; safe to share."""

    key: str
    module: object
    coordinates: tuple[str, ...]
    parameters: tuple[str, ...]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    output_units: tuple[str, ...]
    events: tuple[str, ...]

    @property
    def n(self) -> int:
        return len(self.coordinates)

    def parameter_vector(self, values: Mapping[str, float]) -> np.ndarray:
        missing = [name for name in self.parameters if name not in values]
        if missing:
            raise InputError(missing[0], f"model {self.key!r} needs this parameter")
        return np.array([float(values[name]) for name in self.parameters])

    def state(self, q: Mapping[str, float] | None = None, u: Mapping[str, float] | None = None) -> np.ndarray:
        """An initial state from coordinate values and speeds by name (others zero)."""
        q, u = q or {}, u or {}
        for name in list(q) + list(u):
            if name not in self.coordinates:
                raise KeyError(f"{self.key}: no coordinate {name!r}")
        return np.array([q.get(c, 0.0) for c in self.coordinates] + [u.get(c, 0.0) for c in self.coordinates])

    def run(self, p: np.ndarray, y0: np.ndarray, t_end: float, plan: InputPlan, *, t0: float = 0.0,
            rtol: float = 1e-7, atol: float = 1e-8, sample_dt: float = 5e-5, sample_origin: float | None = None,
            h_initial: float = 1e-6, h_max: float = 1e-3, events: tuple[str, ...] = (),
            max_steps: int = 2_000_000) -> Run:
        """Integrate from ``t0`` to ``t_end`` (or an enabled event). Samples: the initial state,
        then the grid ``sample_origin + k*sample_dt`` (default origin: t0)."""
        mask = np.array([name in events for name in self.events], dtype=np.bool_)
        status, t, y, ts, ys, n_samples, n_rhs, ev = self.module.integrate(
            np.asarray(y0, float), float(t0), float(t_end), np.asarray(p, float), *plan.arrays(list(self.inputs)),
            float(rtol), float(atol), float(h_initial), float(h_max), float(sample_dt),
            float(t0 if sample_origin is None else sample_origin), mask, int(max_steps))
        if status < 0:
            raise RuntimeError(f"{self.key}: integration failed at t={t:.6g} s (status {status})")
        return Run(int(status), float(t), y.copy(), ts[:n_samples].copy(), ys[:n_samples].copy(), int(n_rhs),
                   self.events[ev] if ev >= 0 else None)

    def derivative(self, p: np.ndarray, y: np.ndarray, plan: InputPlan, t: float = 0.0) -> np.ndarray:
        return self.module.evaluate_derivative(float(t), np.asarray(y, float), np.asarray(p, float),
                                               *plan.arrays(list(self.inputs)))

    def output_frame(self, times: np.ndarray, states: np.ndarray, p: np.ndarray, plan: InputPlan) -> pd.DataFrame:
        values = self.module.evaluate_outputs(np.asarray(times, float), np.ascontiguousarray(states), p,
                                              *plan.arrays(list(self.inputs)), len(self.outputs))
        # Units are in the column names and in Model.output_units; no DataFrame.attrs, which
        # pandas deep-copies on every operation.
        frame = pd.DataFrame(np.column_stack([times, values]), columns=["time_s", *self.outputs])
        return frame


_LOADED: dict[str, Model] = {}


def compile_assembly(key: str, factory: Callable[[], Assembly]) -> Model:
    """The compiled model for an assembly, from the on-disk cache when it is intact."""
    full_key = codegen.cache_key(key)
    if full_key in _LOADED:
        return _LOADED[full_key]
    path = codegen.cache_dir() / f"{full_key}.py"
    module = None
    if codegen.is_intact(path):
        try:
            module = codegen.import_module(path)
        except Exception as exc:  # a broken cache entry is rebuilt, never trusted
            log.warning("rebuilding corrupt model cache %s: %s", path, exc)
    elif path.exists():
        log.warning("rebuilding model cache %s: checksum mismatch", path)
    if module is None:
        started = time.perf_counter()
        equations = derive_equations(key, factory, rebuild=True)
        codegen.write_module(path, codegen.generate_source(equations))
        log.info("derived %s in %.1f s", key, time.perf_counter() - started)
        sys.modules.pop(codegen.module_name(path), None)  # never reuse a stale import
        module = codegen.import_module(path)
    model = Model(key, module, tuple(module.COORDINATES), tuple(module.PARAMETERS), tuple(module.INPUTS),
                  tuple(module.OUTPUTS), tuple(module.OUTPUT_UNITS), tuple(module.EVENTS))
    _LOADED[full_key] = model
    return model


def derive_equations(key: str, factory: Callable[[], Assembly], rebuild: bool = False):
    """The symbolic equations of an assembly (for the reference path), kept on disk beside the
    compiled module as a pickle with a checksum; a stale or damaged file is derived again."""
    import hashlib
    import pickle

    path = codegen.cache_dir() / f"{codegen.cache_key(key)}.equations.pickle"
    digest_path = path.with_suffix(".sha256")
    if not rebuild and path.exists() and digest_path.exists():
        data = path.read_bytes()
        if hashlib.sha256(data).hexdigest() == digest_path.read_text().strip():
            try:
                return pickle.loads(data)
            except Exception as exc:  # damaged: derive again
                log.warning("re-deriving %s: %s", key, exc)
    equations = factory().derive()
    data = pickle.dumps(equations)
    path.write_bytes(data)
    digest_path.write_text(hashlib.sha256(data).hexdigest())
    return equations
