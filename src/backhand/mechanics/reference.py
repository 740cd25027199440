"""The reference path: the same equations through ``sympy.lambdify`` (NumPy) and scipy's
``solve_ivp``. Slow and plain, it shares nothing with the fast path after derivation (not the
code generator, the compiled integrator, nor its input evaluation), which makes it the test
oracle for the fast path and the baseline of ``backhand bench``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy as sm
from scipy.integrate import solve_ivp

from backhand.mechanics.assembly import Equations
from backhand.mechanics.model import QUINTIC_DOWN, QUINTIC_UP, InputPlan, Model, derive_equations

_REFERENCES: dict[str, ReferenceModel] = {}


def reference_model(model: Model) -> ReferenceModel:
    """The reference twin of a compiled model: the same assembly's equations, lambdified."""
    if model.key not in _REFERENCES:
        _REFERENCES[model.key] = ReferenceModel(derive_equations(model.key, model.factory))
    return _REFERENCES[model.key]


def _smooth_step(w: float) -> float:
    w = min(1.0, max(0.0, w))
    return 6 * w**5 - 15 * w**4 + 10 * w**3


def input_values(plan: InputPlan, names: list[str], t: float) -> np.ndarray:
    out = np.empty(len(names))
    for i, name in enumerate(names):
        if name in plan.ramps:
            r = plan.ramps[name]
            w = (t - r.start) / (r.end - r.start)
            out[i] = (_smooth_step(w) if r.kind == QUINTIC_UP else _smooth_step(1 - w) if r.kind == QUINTIC_DOWN
                      else min(1.0, max(0.0, 1 - w)))
        elif name in plan.columns:
            column = np.asarray(plan.columns[name])
            grid = plan.grid_t0 + plan.grid_dt * np.arange(column.size)
            out[i] = np.interp(t, grid, column)
        else:
            out[i] = plan.constants.get(name, 0.0)
    return out


@dataclass
class ReferenceModel:
    equations: Equations

    def __post_init__(self):
        eq = self.equations
        args = [eq.q, eq.u, eq.parameter_symbols, eq.input_symbols]
        self._mass = sm.lambdify(args, eq.mass_matrix, "numpy", cse=True)
        # The load components first, then the forcing in terms of them (expanding them into the
        # forcing would repeat each force law in every equation).
        load_symbols = [symbol for symbol, _ in eq.intermediates]
        self._loads = sm.lambdify(args, [e for _, e in eq.intermediates], "numpy", cse=True)
        self._forcing = sm.lambdify(args + [load_symbols], eq.forcing, "numpy", cse=True)
        self._events = {name: sm.lambdify(args, e, "numpy", cse=True) for name, e in eq.events.items()}
        self._outputs = sm.lambdify(args + [eq.udot], [o.expr for o in eq.outputs.values()], "numpy", cse=True)
        self.n = len(eq.q)

    def derivative(self, t, y, p, plan: InputPlan) -> np.ndarray:
        x = input_values(plan, self.equations.inputs, t)
        q, u = y[: self.n], y[self.n:]
        mass = np.asarray(self._mass(q, u, p, x), dtype=float)
        loads = self._loads(q, u, p, x)
        force = np.asarray(self._forcing(q, u, p, x, loads), dtype=float).ravel()
        return np.concatenate([u, np.linalg.solve(mass, force)])

    def run(self, p, y0, t_end, plan: InputPlan, *, t0=0.0, rtol=1e-7, atol=1e-8, events=(), max_step=1e-3,
            t_eval=None):
        def event_function(name):
            g = self._events[name]

            def f(t, y):
                return float(g(y[: self.n], y[self.n:], p, input_values(plan, self.equations.inputs, t)))
            f.terminal = True
            f.direction = -1
            return f

        return solve_ivp(lambda t, y: self.derivative(t, y, p, plan), (t0, t_end), np.asarray(y0, float),
                         method="RK45", rtol=rtol, atol=atol, events=[event_function(e) for e in events] or None,
                         max_step=max_step, t_eval=t_eval, dense_output=False)

    def outputs(self, t, y, p, plan: InputPlan) -> dict[str, float]:
        ydot = self.derivative(t, y, p, plan)
        x = input_values(plan, self.equations.inputs, t)
        values = self._outputs(y[: self.n], y[self.n:], p, x, ydot[self.n:])
        return dict(zip(self.equations.outputs, (float(v) for v in values), strict=True))
