"""The optimisers behind every ``backhand identify`` procedure.

An :class:`Objective` is a set of free parameters (bounds, start, linear or log scale) and a
batch function from parameter vectors to residuals (one row of residuals per vector; the score
the thesis defines is a function of a row). :func:`optimise` runs one method on it:

``sa``
    Simulated annealing of Corana et al. (1987), as the thesis used it (2.4.4, 4.5.2, 5.6.2).
    Moves one coordinate at a time, ``x'_h = x_h + r v_h`` with r uniform in [-1, 1] (redrawn
    while x' leaves the bounds); downhill moves are accepted, uphill ones with probability
    exp(-(f' - f) / T) (Metropolis). After ``ns`` sweeps over the coordinates each step v_h is
    adjusted so that about half of the moves are accepted: acceptance ratio a > 0.6 multiplies
    v_h by 1 + c (a - 0.6) / 0.4, a < 0.4 divides it by 1 + c (0.4 - a) / 0.4 (c = 2). After
    ``nt`` step adjustments the temperature drops, T <- rT T, and the walk restarts from the
    best point. It stops when the current score at the end of the last ``n_eps`` + 1
    temperatures agreed within ``eps`` and with the best score (Corana's rule), or when the
    evaluation budget is spent. Defaults are Corana's: ns 20, nt max(100, 5 d), rT 0.85,
    eps 1e-6, n_eps 4. SA is sequential by nature: one parameter vector at a time, the
    rows (impacts, trials) of that vector run on every core.
``lsq``
    scipy's trust-region least squares on the residuals, from the start and then from Latin
    hypercube points until the budget is spent; its finite-difference Jacobian is one batch of
    d + 1 vectors (every core busy).
``de``
    scipy's differential evolution on the score, one batch per generation.

Every method works in the unit cube (each free parameter mapped from its bounds, linearly or in
log), so steps and tolerances do not depend on units.

Checkpoints: with ``checkpoint=DIR`` every model evaluation is appended to a journal in DIR as
it completes. All three methods are deterministic for a given seed, so a rerun of the same
command replays the journal instead of re-running the model (only the evaluations in flight at
a kill are lost) and ends with the same answer as an uninterrupted run.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np

from backhand.errors import InputError
from backhand.files import write_atomic

METHODS = ("sa", "lsq", "de")


@dataclass(frozen=True)
class FreeParameter:
    """One parameter the optimiser may vary: its path, bounds and start value."""

    name: str
    lower: float
    upper: float
    start: float
    log: bool = False

    def __post_init__(self):
        if not (math.isfinite(self.lower) and math.isfinite(self.upper) and self.lower < self.upper):
            raise InputError(self.name, f"bounds [{self.lower:g}, {self.upper:g}] are not an interval",
                             "give a lower bound below the upper bound")
        if self.log and self.lower <= 0:
            raise InputError(self.name, "a log-scaled parameter needs a positive lower bound")
        if not self.lower <= self.start <= self.upper:
            raise InputError(self.name, f"start {self.start:g} lies outside [{self.lower:g}, {self.upper:g}]",
                             "widen the bounds or move the start")


@dataclass(frozen=True)
class Objective:
    """What to minimise. ``residuals`` maps a (k, d) array of parameter values (physical units,
    the columns in ``parameters`` order) to a (k, m) array; ``score`` maps a (k, m) array of
    residual rows to k scores. ``fingerprint`` names the data, so a checkpoint of another fit
    is refused."""

    parameters: tuple[FreeParameter, ...]
    residuals: Callable[[np.ndarray], np.ndarray]
    score: Callable[[np.ndarray], np.ndarray]
    fingerprint: str = ""

    @property
    def names(self) -> list[str]:
        return [p.name for p in self.parameters]

    @cached_property
    def _scale(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        lower = np.array([p.lower for p in self.parameters])
        upper = np.array([p.upper for p in self.parameters])
        log = np.array([p.log for p in self.parameters])
        return np.where(log, np.log(np.where(log, lower, 1.0)), lower), np.where(
            log, np.log(np.where(log, upper, 2.0) / np.where(log, lower, 1.0)), upper - lower), log

    def to_unit(self, x: np.ndarray) -> np.ndarray:
        offset, width, log = self._scale
        x = np.array(x, float)
        if log.any():
            x[..., log] = np.log(x[..., log])
        return (x - offset) / width

    def from_unit(self, u: np.ndarray) -> np.ndarray:
        offset, width, log = self._scale
        y = offset + np.clip(np.asarray(u, float), 0.0, 1.0) * width
        if log.any():
            y[..., log] = np.exp(y[..., log])
        return y


@dataclass(frozen=True)
class SASettings:
    """Corana et al. (1987) settings; ``t0`` None = the score at the start point."""

    t0: float | None = None
    rt: float = 0.85
    ns: int = 20
    nt: int | None = None  # None = max(100, 5 d)
    c: float = 2.0
    eps: float = 1e-6
    n_eps: int = 4
    step: float = 0.5  # initial step, in unit-cube widths


@dataclass
class Result:
    method: str
    seed: int
    names: list[str]
    x: np.ndarray
    score: float
    residuals: np.ndarray
    evaluations: int
    evaluations_replayed: int
    wall_s: float
    stopped_by: str
    history: list[tuple[int, float]] = field(default_factory=list)  # (evaluations, best score) at each gain

    @property
    def parameters(self) -> dict[str, float]:
        return {n: float(v) for n, v in zip(self.names, self.x, strict=True)}

    def evaluations_to_reach(self, score: float) -> int | None:
        """Evaluations this run needed before its best score was at or below ``score``."""
        return next((n for n, s in self.history if s <= score), None)


class _BudgetSpent(Exception):
    pass


class _Journal:
    """Append-only record of evaluations (unit vector, residual row) in a checkpoint directory."""

    def __init__(self, directory: Path, header: dict, d: int):
        self.directory, self.d = Path(directory), d
        self.directory.mkdir(parents=True, exist_ok=True)
        head = self.directory / "header.json"
        self.path = self.directory / "evaluations.f64"
        if head.exists():
            try:
                saved = json.loads(head.read_text())
            except (OSError, ValueError):
                saved = None
            if saved != header:
                raise InputError("--checkpoint", f"{self.directory} holds another fit (other data, parameters, "
                                 "method or seed)", "give a new directory, or delete this one to start again")
        else:
            write_atomic(head, json.dumps(header, indent=1))
        self.records: dict[bytes, np.ndarray] = {}
        if self.path.exists():
            self._load()

    def _load(self) -> None:
        # Layout: the residual width m as one float, then records of d + m floats.
        raw = np.fromfile(self.path, dtype="<f8")
        if raw.size == 0:
            return
        m = int(raw[0])
        width = self.d + m
        whole = (raw.size - 1) // width * width
        if whole + 1 != raw.size:  # a record torn by a kill: drop it
            with open(self.path, "r+b") as f:
                f.truncate((whole + 1) * 8)
        for row in raw[1:whole + 1].reshape(-1, width):
            self.records[row[:self.d].tobytes()] = row[self.d:].copy()

    def append(self, units: np.ndarray, residuals: np.ndarray) -> None:
        fresh = not self.path.exists() or self.path.stat().st_size < 8
        with open(self.path, "wb" if fresh else "ab") as f:
            if fresh:
                f.write(np.array([residuals.shape[1]], "<f8").tobytes())
            f.write(np.hstack([units, residuals]).astype("<f8").tobytes())
            f.flush()
            os.fsync(f.fileno())


def fingerprint(*parts) -> str:
    """A short hash of the data a fit uses (arrays, strings, numbers), for checkpoint headers."""
    digest = hashlib.sha256()
    for part in parts:
        digest.update(np.ascontiguousarray(part).tobytes() if isinstance(part, np.ndarray) else repr(part).encode())
    return digest.hexdigest()[:16]


class _Evaluator:
    """Counts, budgets, memoises and journals evaluations; keeps the best point and a progress bar."""

    def __init__(self, objective: Objective, max_evaluations: int, journal: _Journal | None, progress: bool,
                 method: str):
        self.objective, self.max, self.journal = objective, max_evaluations, journal
        self.count = self.replayed = 0
        self.memo: dict[bytes, np.ndarray] = {}
        self.best_u: np.ndarray | None = None
        self.best_score, self.best_residuals = math.inf, None
        self.history: list[tuple[int, float]] = []
        self.bar = None
        if progress:
            from tqdm import tqdm

            self.bar = tqdm(total=max_evaluations, desc=f"identify ({method})", unit="run", file=sys.stderr,
                            mininterval=0.5, leave=False)

    def __call__(self, units: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Residual rows and scores of a (k, d) batch of unit vectors."""
        units = np.clip(np.atleast_2d(np.asarray(units, float)), 0.0, 1.0)
        keys = [u.tobytes() for u in units]
        missing = list(dict.fromkeys(k for k in keys if k not in self.memo))  # a repeated vector runs once
        room = self.max - self.count
        spent = len(missing) > room
        missing = missing[:max(room, 0)]
        if missing:
            first: dict[bytes, int] = {}
            for i, k in enumerate(keys):
                first.setdefault(k, i)
            todo = [first[k] for k in missing]
            replay = [i for i in todo if self.journal is not None and keys[i] in self.journal.records]
            run = [i for i in todo if i not in set(replay)]
            for i in replay:
                self.memo[keys[i]] = self.journal.records[keys[i]]
            if run:
                rows = np.asarray(self.objective.residuals(self.objective.from_unit(units[run])), float)
                if rows.ndim != 2 or rows.shape[0] != len(run):
                    raise ValueError("an objective must return one residual row per parameter vector")
                if self.journal is not None:
                    self.journal.append(units[run], rows)
                for i, row in zip(run, rows, strict=True):
                    self.memo[keys[i]] = row
            for i in todo:  # in batch order, so the history is the same replayed or not
                self.count += 1
                score = float(self.objective.score(self.memo[keys[i]][None, :])[0])
                if score < self.best_score:
                    self.best_score, self.best_u, self.best_residuals = score, units[i].copy(), self.memo[keys[i]]
                    self.history.append((self.count, score))
            self.replayed += len(replay)
            if self.bar is not None:
                self.bar.update(len(todo))
                self.bar.set_postfix(best=f"{self.best_score:.4g}", refresh=False)
        if spent:
            raise _BudgetSpent
        residuals = np.array([self.memo[k] for k in keys])
        return residuals, np.asarray(self.objective.score(residuals), float)

    def close(self):
        if self.bar is not None:
            self.bar.close()


def optimise(objective: Objective, method: str = "lsq", *, seed: int = 0, max_evaluations: int = 2000,
             checkpoint: str | Path | None = None, progress: bool = False, sa: SASettings | None = None,
             target_score: float | None = None) -> Result:
    """Minimise ``objective``'s score with ``method`` ('sa', 'lsq' or 'de'). ``target_score``
    stops as soon as the best score reaches it (for benchmarks)."""
    if method not in METHODS:
        raise InputError("--method", f"unknown method {method!r}", f"choose one of {', '.join(METHODS)}")
    if not (isinstance(max_evaluations, int) and max_evaluations >= 1):
        raise InputError("--max-evaluations", f"{max_evaluations!r} is not a positive whole number")
    if not objective.parameters:
        raise InputError("--free", "no free parameters", "name at least one parameter to identify")
    sa = sa or SASettings()
    journal = None
    if checkpoint is not None:
        header = {"method": method, "seed": int(seed), "names": objective.names,
                  "bounds": [[p.lower, p.upper, p.start, p.log] for p in objective.parameters],
                  "fingerprint": objective.fingerprint, "sa": sa.__dict__ if method == "sa" else None,
                  "target_score": target_score}
        journal = _Journal(Path(checkpoint), header, len(objective.parameters))
    evaluator = _Evaluator(objective, max_evaluations, journal, progress, method)
    if target_score is not None:
        evaluator = _Targeted(evaluator, target_score)
    started = time.perf_counter()
    rng = np.random.default_rng(seed)
    u0 = objective.to_unit(np.array([p.start for p in objective.parameters]))
    stopped_by = "converged"
    try:
        {"sa": _anneal, "lsq": _least_squares, "de": _evolve}[method](evaluator, u0, rng, sa, seed)
    except _BudgetSpent:
        stopped_by = "max-evaluations"
    except _TargetReached:
        stopped_by = "target-score"
    finally:
        evaluator.close()
    base = evaluator.inner if isinstance(evaluator, _Targeted) else evaluator
    return Result(method, int(seed), objective.names, objective.from_unit(base.best_u), base.best_score,
                  np.asarray(base.best_residuals), base.count, base.replayed, time.perf_counter() - started,
                  stopped_by, base.history)


class _TargetReached(Exception):
    pass


class _Targeted:
    def __init__(self, inner: _Evaluator, target: float):
        self.inner, self.target = inner, target

    def __call__(self, units):
        out = self.inner(units)
        if self.inner.best_score <= self.target:
            raise _TargetReached
        return out

    @property
    def best_score(self) -> float:
        return self.inner.best_score

    def close(self):
        self.inner.close()


# -- simulated annealing (Corana et al. 1987) -------------------------------------------------------

def adjusted_step(step: float, accepted_ratio: float, c: float = 2.0) -> float:
    """Corana's step adjustment: aim for an acceptance ratio between 0.4 and 0.6."""
    if accepted_ratio > 0.6:
        step *= 1.0 + c * (accepted_ratio - 0.6) / 0.4
    elif accepted_ratio < 0.4:
        step /= 1.0 + c * (0.4 - accepted_ratio) / 0.4
    return min(step, 1.0)  # never wider than the box (Goffe et al. 1994)


def _anneal(evaluate, u0, rng, sa: SASettings, _seed):
    d = u0.size
    nt = sa.nt or max(100, 5 * d)
    x = u0.copy()
    f = float(evaluate(x[None, :])[1][0])
    x_best, f_best = x.copy(), f
    temperature = sa.t0 if sa.t0 is not None else max(abs(f), 1e-12)
    step = np.full(d, sa.step)
    ends = [f]  # the current score at the end of each temperature
    while True:
        for _ in range(nt):
            accepted = np.zeros(d, dtype=int)
            for _ in range(sa.ns):
                for h in range(d):
                    trial = x.copy()
                    while True:
                        trial[h] = x[h] + rng.uniform(-1.0, 1.0) * step[h]
                        if 0.0 <= trial[h] <= 1.0:
                            break
                    f_trial = float(evaluate(trial[None, :])[1][0])
                    if f_trial <= f or rng.uniform() < math.exp(-(f_trial - f) / temperature):
                        x, f = trial, f_trial
                        accepted[h] += 1
                        if f < f_best:
                            x_best, f_best = x.copy(), f
            step = np.array([adjusted_step(s, a / sa.ns, sa.c) for s, a in zip(step, accepted, strict=True)])
        ends.append(f)
        recent = ends[-(sa.n_eps + 1):]
        if (len(ends) > sa.n_eps and all(abs(recent[-1] - e) <= sa.eps for e in recent[:-1])
                and f - f_best <= sa.eps):
            return
        temperature *= sa.rt
        x, f = x_best.copy(), f_best


# -- modern methods ---------------------------------------------------------------------------------

LSQ_STARTS = 64  # Latin hypercube starts after the given one, while the budget lasts
LSQ_PATIENCE = 3  # ... and until this many starts in a row improve nothing
DIFF_STEP = 1e-4  # unit-cube widths: well above the integrator's noise (rtol 1e-9), small against curvature


def _least_squares(evaluate, u0, rng, _sa, seed):
    from scipy.optimize import least_squares
    from scipy.stats import qmc

    d = u0.size

    def residuals(u):
        return evaluate(u[None, :])[0][0]

    def jacobian(u):
        h = np.where(u + DIFF_STEP <= 1.0, DIFF_STEP, -DIFF_STEP)  # step inward at the upper bound
        batch = np.vstack([u, u + np.diag(h)])
        rows = evaluate(batch)[0]
        return ((rows[1:] - rows[0]) / h[:, None]).T

    starts = qmc.LatinHypercube(d=d, seed=seed).random(LSQ_STARTS)
    stale = 0
    for u_start in [u0, *starts]:
        before = evaluate.best_score
        least_squares(residuals, u_start, jac=jacobian, bounds=(0.0, 1.0), x_scale=1.0, method="trf",
                      xtol=1e-10, ftol=1e-10, gtol=1e-10, max_nfev=200)
        gained = before - evaluate.best_score > 1e-6 * max(abs(before), 1e-12) if math.isfinite(before) else True
        stale = 0 if gained else stale + 1
        if stale >= LSQ_PATIENCE:
            return


def _evolve(evaluate, u0, rng, _sa, seed):
    from scipy.optimize import differential_evolution

    d = u0.size

    def scores(u):  # (d, S) -> (S,): one generation in one batch
        return evaluate(np.asarray(u).T)[1]

    popsize = max(5, 15 // max(1, d // 4))
    differential_evolution(scores, [(0.0, 1.0)] * d, rng=np.random.default_rng(seed), maxiter=100_000,
                           popsize=popsize, tol=1e-12, atol=0.0, polish=False, vectorized=True,
                           updating="deferred", x0=u0, init="latinhypercube")
