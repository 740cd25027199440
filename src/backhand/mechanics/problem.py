"""A prepared problem and one way to solve it.

A :class:`Problem` is everything one integration needs, resolved to arrays: the compiled model,
the parameter vector, the initial state, the time-varying inputs, the time span, the solver
settings and the *phases* (a run may stop at an event and go on with some parameters changed,
as the ball leaving the strings switches the contact off). :func:`solve` integrates it with the
compiled backend or the reference backend (sympy.lambdify + scipy ``solve_ivp``) and returns a
:class:`Solution`; :func:`solve_batch` integrates one problem for many parameter sets on every
core. A problem is immutable: :meth:`Problem.with_parameters` makes a new one from run-time
values by name, reading and parsing nothing.
"""

from __future__ import annotations

import itertools
import math
import os
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import Any

import numpy as np
import pandas as pd

from backhand.errors import InputError
from backhand.mechanics.model import InputPlan, Model, unknown_name

BACKENDS = ("compiled", "reference")


class SolveError(RuntimeError):
    """A run that failed numerically: what failed, when, and which parameters to look at."""

    def __init__(self, what: str, t: float, hint: str = ""):
        self.what, self.t, self.hint = what, t, hint
        message = f"{what} at t = {t * 1e3:.4g} ms"
        super().__init__(message + (f" ({hint})" if hint else ""))


@dataclass(frozen=True)
class Phase:
    """One stretch of a run: it ends at the event ``until`` (or at the end time) and starts with
    ``set_parameters`` applied on top of the previous phase's values."""

    name: str
    until: str | None = None
    must_end_by_event: bool = False
    set_parameters: Mapping[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class Settings:
    rtol: float = 1e-7
    atol: float = 1e-8
    sample_dt: float = 5e-5
    sample_origin: float | None = None  # default: the start time
    h_initial: float = 1e-6
    h_max: float = 1e-3
    max_steps: int = 2_000_000


@dataclass(frozen=True)
class Problem:
    """One integration, ready to run."""

    model: Model
    parameters: np.ndarray
    initial_state: np.ndarray
    inputs: InputPlan
    t_end: float
    t0: float = 0.0
    phases: tuple[Phase, ...] = (Phase("run"),)
    settings: Settings = Settings()

    def __post_init__(self):
        p = np.asarray(self.parameters, dtype=float)
        y0 = np.asarray(self.initial_state, dtype=float)
        if p.shape != (len(self.model.parameters),):
            raise ValueError(f"{self.model.key}: parameter vector of length {p.size}, model has "
                             f"{len(self.model.parameters)}")
        if y0.shape != (2 * self.model.n,):
            raise ValueError(f"{self.model.key}: state of length {y0.size}, model has {2 * self.model.n}")
        object.__setattr__(self, "parameters", p)
        object.__setattr__(self, "initial_state", y0)
        for phase in self.phases:
            if phase.until is not None and phase.until not in self.model.events:
                raise unknown_name("event", phase.until, self.model.events, self.model.key)
            for name in phase.set_parameters:
                self.index(name)
        if not (math.isfinite(self.t_end) and self.t_end > self.t0):
            raise InputError("t_end", f"{self.t_end:g} s does not follow the start {self.t0:g} s")

    @cached_property
    def packed_inputs(self) -> tuple:
        """The input plan as the compiled integrator's arrays (checked once, reused by every solve)."""
        return self.inputs.arrays(list(self.model.inputs))

    def index(self, name: str) -> int:
        try:
            return self.model.parameter_index[name]
        except KeyError:
            raise unknown_name("parameter", name, self.model.parameters, self.model.key) from None

    def value(self, name: str) -> float:
        return float(self.parameters[self.index(name)])

    def with_parameters(self, values: Mapping[str, float]) -> Problem:
        """The same problem with some run-time parameters changed (names checked)."""
        p = self.parameters.copy()
        for name, value in values.items():
            p[self.index(name)] = float(value)
        return self._sharing_inputs(replace(self, parameters=p))

    def with_state(self, initial_state: np.ndarray) -> Problem:
        return self._sharing_inputs(replace(self, initial_state=np.asarray(initial_state, dtype=float)))

    def _sharing_inputs(self, problem: Problem) -> Problem:
        """``problem`` reusing this one's packed inputs (the same arrays: nothing is packed again)."""
        if "packed_inputs" in self.__dict__:
            problem.__dict__["packed_inputs"] = self.packed_inputs
        return problem


@dataclass(frozen=True)
class PhaseResult:
    name: str
    t_start: float
    t_end: float
    event: str | None
    parameters: np.ndarray
    n_rhs: int
    n_steps: int | None = None  # accepted steps (the compiled backends count them; None for the reference)


@dataclass(frozen=True)
class Solution:
    """The sampled states of every phase, one after the other. ``on_grid`` marks the samples on
    the output grid; the others are the state where a phase ended (an event or the end)."""

    problem: Problem
    times: np.ndarray
    states: np.ndarray
    on_grid: np.ndarray
    sample_phase: np.ndarray
    phases: tuple[PhaseResult, ...]
    backend: str

    @property
    def final_state(self) -> np.ndarray:
        return self.states[-1]

    @property
    def t_final(self) -> float:
        return float(self.times[-1])

    @property
    def n_rhs(self) -> int:
        return sum(p.n_rhs for p in self.phases)

    @property
    def n_steps(self) -> int | None:
        steps = [p.n_steps for p in self.phases]
        return None if None in steps else sum(steps)

    def event_time(self, name: str) -> float | None:
        """When the event ended a phase, or None if it never did."""
        for phase in self.phases:
            if phase.event == name:
                return phase.t_end
        return None

    def outputs(self, grid_only: bool = False) -> pd.DataFrame:
        """The model's named outputs at the samples (each phase with its own parameters)."""
        table = self._output_table(grid_only)
        return pd.DataFrame(table, columns=["time_s", *self.problem.model.outputs])

    def output_columns(self, grid_only: bool = False) -> dict[str, np.ndarray]:
        """:meth:`outputs` as name -> array (``time_s`` first), without pandas (``model.results_frame``)."""
        table = np.asfortranarray(self._output_table(grid_only))  # each column contiguous
        return dict(zip(["time_s", *self.problem.model.outputs], table.T, strict=True))

    def _output_table(self, grid_only: bool) -> np.ndarray:
        model, plan = self.problem.model, self.problem.packed_inputs
        parts = []
        for k, phase in enumerate(self.phases):
            rows = self.sample_phase == k
            if grid_only:
                rows &= self.on_grid
            if rows.any():
                times = self.times[rows]
                parts.append(np.column_stack([times, model.output_values(times, self.states[rows],
                                                                         phase.parameters, plan)]))
        return np.vstack(parts)


def solve(problem: Problem, backend: str = "compiled") -> Solution:
    """Integrate a prepared problem through its phases."""
    if backend not in BACKENDS:
        raise InputError("backend", f"unknown backend {backend!r}", f"choose one of {', '.join(BACKENDS)}")
    integrate = _compiled_phase if backend == "compiled" else _reference_phase
    s = problem.settings
    origin = problem.t0 if s.sample_origin is None else s.sample_origin
    p = problem.parameters
    t, y = problem.t0, problem.initial_state
    times, states, grid, owner, results = [], [], [], [], []
    for k, phase in enumerate(problem.phases):
        if phase.set_parameters:
            p = p.copy()
            for name, value in phase.set_parameters.items():
                p[problem.index(name)] = float(value)
        ts, ys, t_stop, y_stop, event, n_rhs, n_steps = integrate(problem, p, y, t, phase, origin)
        if k > 0:  # the phase starts on the previous phase's last state
            ts, ys = ts[1:], ys[1:]
        times.append(ts)
        states.append(ys)
        grid.append(np.ones(len(ts), dtype=bool))
        owner.append(np.full(len(ts), k))
        if not len(ts) or ts[-1] < t_stop - 1e-12 * max(1.0, abs(t_stop)):
            times.append(np.array([t_stop]))
            states.append(y_stop[None, :])
            grid.append(np.zeros(1, dtype=bool))
            owner.append(np.full(1, k))
        results.append(PhaseResult(phase.name, t, t_stop, event, p, n_rhs, n_steps))
        if phase.must_end_by_event and event != phase.until:
            raise SolveError(f"{phase.name}: the event {phase.until!r} did not happen before the end",
                             t_stop, "lengthen the window or check the initial conditions")
        t, y = t_stop, y_stop
        if event is None or t >= problem.t_end:
            break
    return Solution(problem, np.concatenate(times), np.vstack(states), np.concatenate(grid), np.concatenate(owner),
                    tuple(results), backend)


_STATUS = {-1: "too many integration steps", -2: "step size underflow", -3: "non-finite state"}


def _compiled_phase(problem: Problem, p, y, t0, phase: Phase, origin):
    s = problem.settings
    model = problem.model
    mask = np.array([name == phase.until for name in model.events], dtype=np.bool_)
    status, t, y_end, ts, ys, n_samples, n_rhs, ev, n_steps = model.integrate(
        y, float(t0), float(problem.t_end), p, problem.packed_inputs, float(s.rtol), float(s.atol),
        float(s.h_initial), float(s.h_max), float(s.sample_dt), float(origin), mask, int(s.max_steps))
    if status < 0:
        raise SolveError(f"{model.key}: {_STATUS.get(status, f'integration failed ({status})')}", float(t),
                         "check the parameters for extreme values, or loosen --rtol/--atol")
    return (ts[:n_samples], ys[:n_samples], float(t), y_end, (model.events[ev] if ev >= 0 else None), int(n_rhs),
            int(n_steps))


def _reference_phase(problem: Problem, p, y, t0, phase: Phase, origin):
    from backhand.mechanics.reference import reference_model

    s = problem.settings
    reference = reference_model(problem.model)
    k0 = math.floor((t0 - origin) / s.sample_dt + 1e-9) + 1
    grid = origin + s.sample_dt * np.arange(k0, int((problem.t_end - origin) / s.sample_dt + 1e-9) + 1)
    grid = grid[(grid > t0) & (grid <= problem.t_end + 1e-12)]
    run = reference.run(p, y, problem.t_end, problem.inputs, rtol=s.rtol, atol=s.atol, t0=t0,
                        events=(phase.until,) if phase.until else (), max_step=s.h_max, t_eval=grid)
    if run.status < 0:
        raise SolveError(f"{problem.model.key} (reference): {run.message}", float(run.t[-1] if len(run.t) else t0))
    fired = phase.until is not None and run.t_events and len(run.t_events[0]) > 0
    t_stop = float(run.t_events[0][0]) if fired else float(problem.t_end)
    y_stop = run.y_events[0][0] if fired else (run.y[:, -1] if len(run.t) else y)
    ts = np.concatenate([[t0], run.t])
    ys = np.vstack([y[None, :], run.y.T])
    n_rhs = int(run.nfev)
    return ts, ys, t_stop, np.asarray(y_stop, float), (phase.until if fired else None), n_rhs, None


def solve_batch(problem: Problem, parameter_sets: Sequence[Mapping[str, float] | Problem | Callable[[], Problem]],
                backend: str = "compiled", workers: int | None = None,
                then: Callable[[int, Solution], Any] | None = None) -> list:
    """One problem solved for many sets of run-time parameter values (names checked before any
    run; a prepared variant of the problem may stand for a set, or a function that makes one from
    values already checked, called on the thread that solves it), one integration per thread on
    every core: the compiled integrator releases the GIL. ``then(index, solution)``, when given,
    runs in the worker too and its results are returned instead of the solutions."""
    problem.packed_inputs  # noqa: B018 (pack once, before the threads share them)
    problems = [p if isinstance(p, Problem) or callable(p) else problem.with_parameters(p) for p in parameter_sets]
    for p in problems:
        if isinstance(p, Problem):
            p.packed_inputs  # noqa: B018
    finish = then or (lambda _, solution: solution)

    def one(k: int):
        made = problems[k] if isinstance(problems[k], Problem) else problems[k]()
        return finish(k, solve(made, backend))

    workers = min(workers or os.cpu_count() or 1, len(problems))
    if workers <= 1 or backend != "compiled":
        return [one(k) for k in range(len(problems))]
    # Each thread takes the next problem as it finishes one (a shared counter: next() is atomic
    # under the GIL), rather than a future per problem: a batch's impacts last half a millisecond,
    # and the pool's bookkeeping and hand-overs per item cost a fifth of that and serialise.
    results: list = [None] * len(problems)
    order = itertools.count()

    def worker():
        while (k := next(order)) < len(problems):
            results[k] = one(k)

    with ThreadPoolExecutor(max_workers=workers) as pool:
        for job in [pool.submit(worker) for _ in range(workers)]:
            job.result()
    return results
