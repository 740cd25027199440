"""Assemblies: model components joined into one system, and their equations of motion.

An :class:`Assembly` collects what the components add: generalised coordinates (each with its
speed ``u = q'``, as the thesis's Autolev listing does), bodies and particles, loads, named
parameters, named time-varying inputs and named outputs. :meth:`Assembly.derive` forms the
equations of motion once by Kane's method (``sympy.physics.mechanics.KanesMethod``)::

    M(q, p, x) u' = f(q, u, p, x),    q' = u

with parameters ``p`` and inputs ``x`` left as symbols, so that the compiled numerics take them
at run time and a sensitivity sweep never re-derives or recompiles.

The *base* frame is the frame the components are described in. It is the laboratory for the
chapter 5 experiments, and a prescribed body (the hand, a bone) in the full backhand; then its
motion is an input: the base components of its angular velocity and of its origin's velocity,
the time derivatives of those components, and gravity in base components. (The derivative of
the angular velocity's components is the angular acceleration; that of the origin velocity's
components is the origin's acceleration minus omega x v, both in base components.)
"""

from __future__ import annotations

import hashlib
from contextlib import contextmanager
from dataclasses import dataclass, field

import sympy as sm
import sympy.physics.mechanics as me

TIME = me.dynamicsymbols._t

# Inputs that describe the motion of a moving base, in base components.
BASE_INPUTS = (
    "base.angular_velocity_x", "base.angular_velocity_y", "base.angular_velocity_z",
    "base.angular_acceleration_x", "base.angular_acceleration_y", "base.angular_acceleration_z",
    "base.origin_velocity_x", "base.origin_velocity_y", "base.origin_velocity_z",
    "base.origin_velocity_rate_x", "base.origin_velocity_rate_y", "base.origin_velocity_rate_z",
)
GRAVITY_INPUTS = ("gravity.x", "gravity.y", "gravity.z")

# How components hand their loads to Kane's method (the same equations of motion either way):
# "lean" gives a load only the speeds it does work through (a spring inside the racket head as a
# generalised force on its string particles, the ball's reaction at the struck point), which cuts
# the generated racket's operations by 28 %; "reference" is the formulation of the first two
# waves (every load a force at its points, projected on every speed), kept as the check.
FORMULATIONS = ("lean", "reference")


@dataclass
class Output:
    expr: sm.Expr
    unit: str
    description: str = ""


@dataclass
class Equations:
    """What :meth:`Assembly.derive` returns: everything code generation needs, as sympy."""

    name: str
    coordinates: list[str]
    q: list[sm.Symbol]
    u: list[sm.Symbol]
    udot: list[sm.Symbol]
    parameters: list[str]
    parameter_symbols: list[sm.Symbol]
    inputs: list[str]
    input_symbols: list[sm.Symbol]
    mass_matrix: sm.Matrix
    forcing: sm.Matrix
    outputs: dict[str, Output]
    events: dict[str, sm.Expr]
    fingerprint: str
    intermediates: list[tuple[sm.Symbol, sm.Expr]] = field(default_factory=list)  # load components


@dataclass
class Assembly:
    """A system under construction. Components call the ``add_*`` methods."""

    name: str
    moving_base: bool = False
    formulation: str = "lean"
    N: me.ReferenceFrame = field(init=False)
    base: me.ReferenceFrame = field(init=False)
    origin: me.Point = field(init=False)

    def __post_init__(self):
        if self.formulation not in FORMULATIONS:
            raise ValueError(f"formulation must be one of {FORMULATIONS}")
        self.N = me.ReferenceFrame("N")
        self.origin = me.Point("base_origin")
        self._parameters: dict[str, sm.Symbol] = {}
        self._inputs: dict[str, sm.Symbol] = {}
        self._coordinates: list[tuple[str, sm.Function, sm.Function]] = []
        self._bodies: list = []
        self._loads: list = []
        self.outputs: dict[str, Output] = {}
        self.events: dict[str, sm.Expr] = {}
        self._base_functions: dict[str, sm.Function] = {}
        self._prescribed: dict[str, sm.Function] = {}
        self._potential: list[sm.Expr] = []
        self._carriers: dict[me.Point, me.ReferenceFrame] = {}  # the frame each point's loads are given in
        self._invariants = False
        if self.moving_base:
            self.base = me.ReferenceFrame("Base")
            self._set_base_motion()
        else:
            self.base = self.N
            self.origin.set_vel(self.N, 0)
        self.gravity = sum((self.input(name) * axis for name, axis in
                            zip(GRAVITY_INPUTS, (self.base.x, self.base.y, self.base.z), strict=True)),
                           sm.S.Zero * self.base.x)

    # -- declarations -------------------------------------------------------------------------
    def param(self, name: str) -> sm.Symbol:
        """The symbol of a named run-time parameter (declared on first use)."""
        if name not in self._parameters:
            self._parameters[name] = sm.Symbol(_identifier("p", name, len(self._parameters)), real=True)
        return self._parameters[name]

    def input(self, name: str) -> sm.Symbol:
        """The symbol of a named time-varying input (declared on first use)."""
        if name not in self._inputs:
            self._inputs[name] = sm.Symbol(_identifier("x", name, len(self._inputs)), real=True)
        return self._inputs[name]

    def coordinate(self, name: str) -> tuple[sm.Function, sm.Function]:
        """A new generalised coordinate ``q`` and its speed ``u = q'``."""
        index = len(self._coordinates)
        q = me.dynamicsymbols(f"q{index}")
        u = me.dynamicsymbols(f"u{index}")
        self._coordinates.append((name, q, u))
        return q, u

    def coordinate_symbol(self, name: str) -> tuple[sm.Function, sm.Function]:
        """The coordinate and speed of an existing coordinate, by name."""
        for existing, q, u in self._coordinates:
            if existing == name:
                return q, u
        raise KeyError(f"{self.name}: no coordinate {name!r}")

    def prescribed(self, name: str) -> sm.Function:
        """A prescribed coordinate: a function of time whose value, rate and acceleration are the
        inputs ``name``, ``name_rate`` and ``name_acceleration`` (an angle-driven joint inside a
        system whose other joints are free). Kane's method differentiates it as a function of
        time; after derivation it and its derivatives become plain input symbols."""
        if name not in self._prescribed:
            self._prescribed[name] = me.dynamicsymbols(f"s{len(self._prescribed)}")
            for suffix in ("", "_rate", "_acceleration"):
                self.input(name + suffix)
        return self._prescribed[name]

    @contextmanager
    def carried_by(self, frame: me.ReferenceFrame, point: me.Point):
        """Components added inside this block are described in ``frame`` from ``point`` (a body of
        the assembly, moving in N) instead of the base: the same racket or soft-tissue component
        then hangs from a free hand or a free bone. ``point`` must have its velocity in N set."""
        saved = self.base, self.origin
        self.base, self.origin = frame, point
        try:
            yield
        finally:
            self.base, self.origin = saved

    def carry(self, point: me.Point, from_point: me.Point, frame: me.ReferenceFrame, moving: bool = False) -> None:
        """Set ``point``'s velocity in N from ``from_point``'s, the two fixed in ``frame``
        (two-point theory) or ``point`` moving in it (one-point theory, its velocity in ``frame``
        already set).

        The lean formulation also sets the acceleration by the same theory (which keeps what
        points share, ``from_point``'s acceleration and ``frame``'s angular velocity and
        acceleration, as common factors, where differentiating each velocity expands them again),
        writes both in ``frame``'s components, and gives the loads at ``point`` in ``frame``'s
        components too (:meth:`_loads_through_symbols`): Kane's method then dots vectors of one
        frame, with no direction cosines between them. The reference formulation keeps the
        first two waves' expressions (velocities differentiated, loads in base components)."""
        theories = (point.v1pt_theory, point.a1pt_theory) if moving else (point.v2pt_theory, point.a2pt_theory)
        theories[0](from_point, self.N, frame)
        if self.formulation == "lean":
            theories[1](from_point, self.N, frame)
            point.set_vel(self.N, point.vel(self.N).express(frame))
            point.set_acc(self.N, point.acc(self.N).express(frame))
            self._carriers[point] = frame

    def stretch_rate(self, point: me.Point, anchor: me.Point, span: me.Vector, length: sm.Expr,
                     frame: me.ReferenceFrame | None = None) -> sm.Expr:
        """The rate at which the distance ``length`` from ``anchor``, a point fixed in the base, to
        ``point`` grows (``span`` = point - anchor, written in ``frame``'s components if given).
        The lean formulation takes ``point``'s velocity in the base (which must be set), written
        in ``frame``: the base's own motion moves both ends alike and turns the span without
        stretching it, terms the difference of the velocities in N carries only for them to
        cancel (the reference formulation's)."""
        if self.formulation == "lean":
            relative = point.vel(self.base)
            if frame is not None:
                relative = relative.express(frame)
        else:
            relative = point.vel(self.N) - anchor.vel(self.N)
        return relative.dot(span) / length

    def add_body(self, body) -> None:
        self._bodies.append(body)

    def add_force(self, point: me.Point, vector: me.Vector) -> None:
        self._loads.append((point, vector))

    def add_torque(self, frame: me.ReferenceFrame, vector: me.Vector) -> None:
        self._loads.append((frame, vector))

    def add_generalised_force(self, speed: sm.Function, expr) -> None:
        """A generalised active force on one speed alone: what a load contributes when its work
        is done through that speed only (a spring between two points of a body whose relative
        motion is the speed's). Applied at a point that moves with the speed along a base axis,
        so Kane's method projects it onto that speed and nothing else."""
        point = me.Point(f"generalised_{len(self._loads)}")
        point.set_vel(self.N, speed * self.base.x)
        self._loads.append((point, sm.sympify(expr) * self.base.x))

    def add_output(self, name: str, expr, unit: str, description: str = "") -> None:
        self.outputs[name] = Output(sm.sympify(expr), unit, description)

    def add_event(self, name: str, expr) -> None:
        """An event fires when ``expr`` falls through zero after having been positive."""
        self.events[name] = sm.sympify(expr)

    def add_potential(self, expr) -> None:
        """Potential energy stored by a conservative part of a force law (for energy checks)."""
        self._potential.append(sm.sympify(expr))

    def add_invariants(self) -> None:
        """Output the total energy, linear momentum and angular momentum about the base origin, in
        base components: conserved quantities that tests check."""
        self._invariants = True

    def _invariant_outputs(self) -> None:
        kinetic = sum((body.kinetic_energy(self.N) for body in self._bodies), sm.S.Zero)
        gravity_pe = sum((-body.mass * self.gravity.dot(body.masscenter.pos_from(self.origin))
                          for body in self._bodies), sm.S.Zero)
        self.add_output("kinetic_energy_j", kinetic, "J")
        self.add_output("potential_energy_j", sum(self._potential, sm.S.Zero) + gravity_pe, "J")
        momentum = me.linear_momentum(self.N, *self._bodies)
        angular = me.angular_momentum(self.origin, self.N, *self._bodies)
        for axis, unit_vector in zip("xyz", (self.base.x, self.base.y, self.base.z), strict=True):
            self.add_output(f"linear_momentum_{axis}_kg_m_s", momentum.dot(unit_vector), "kg m/s")
            self.add_output(f"angular_momentum_{axis}_kg_m2_s", angular.dot(unit_vector), "kg m^2/s")

    @property
    def coordinate_names(self) -> list[str]:
        return [name for name, _, _ in self._coordinates]

    # -- the moving base ----------------------------------------------------------------------
    def _set_base_motion(self) -> None:
        # The base's kinematics enter as functions of time so that Kane's method differentiates
        # them; after derivation they and their derivatives become plain input symbols.
        funcs = {name: me.dynamicsymbols("b_" + name.split(".")[1]) for name in BASE_INPUTS[0:3] + BASE_INPUTS[6:9]}
        self._base_functions = funcs
        w = [funcs[n] for n in BASE_INPUTS[0:3]]
        v = [funcs[n] for n in BASE_INPUTS[6:9]]
        axes = (self.base.x, self.base.y, self.base.z)
        self.base.set_ang_vel(self.N, sum((wi * a for wi, a in zip(w, axes, strict=True)), 0 * self.base.x))
        self.origin.set_vel(self.N, sum((vi * a for vi, a in zip(v, axes, strict=True)), 0 * self.base.x))

    def _base_substitutions(self) -> dict:
        subs = {}
        for name, func in self._prescribed.items():  # second derivatives first (xreplace is one pass)
            subs[func.diff(TIME, 2)] = self.input(name + "_acceleration")
            subs[func.diff(TIME)] = self.input(name + "_rate")
            subs[func] = self.input(name)
        if not self.moving_base:
            return subs
        for rate_name, acc_name in zip(BASE_INPUTS[0:3] + BASE_INPUTS[6:9], BASE_INPUTS[3:6] + BASE_INPUTS[9:12],
                                       strict=True):
            func = self._base_functions[rate_name]
            subs[func.diff(TIME)] = self.input(acc_name)
            subs[func] = self.input(rate_name)
        return subs

    # -- derivation ---------------------------------------------------------------------------
    def derive(self) -> Equations:
        """Kane's equations of the assembly, with parameters and inputs as symbols."""
        if self._invariants:
            self._invariant_outputs()
        names = self.coordinate_names
        qf = [q for _, q, _ in self._coordinates]
        uf = [u for _, _, u in self._coordinates]
        kane = me.KanesMethod(self.N, q_ind=qf, u_ind=uf,
                              kd_eqs=[q.diff(TIME) - u for q, u in zip(qf, uf, strict=True)])
        loads, intermediates = self._loads_through_symbols()
        kane.kanes_equations(self._bodies, loads)
        mass = kane.mass_matrix
        forcing = kane.forcing

        q_sym = [sm.Symbol(f"q_{i}", real=True) for i in range(len(qf))]
        u_sym = [sm.Symbol(f"u_{i}", real=True) for i in range(len(uf))]
        ud_sym = [sm.Symbol(f"ud_{i}", real=True) for i in range(len(uf))]
        subs = self._base_substitutions()
        subs.update({u.diff(TIME): s for u, s in zip(uf, ud_sym, strict=True)})
        subs.update({q.diff(TIME, 2): s for q, s in zip(qf, ud_sym, strict=True)})
        subs.update({q.diff(TIME): s for q, s in zip(qf, u_sym, strict=True)})
        subs.update({u: s for u, s in zip(uf, u_sym, strict=True)})
        subs.update({q: s for q, s in zip(qf, q_sym, strict=True)})

        def symbolic(expr):
            # xreplace swaps whole nodes at once, so q'' and q' go before q(t) would; it is far
            # faster than msubs on expressions of this size.
            return sm.sympify(expr).xreplace(subs)

        outputs = {name: Output(symbolic(o.expr), o.unit, o.description) for name, o in self.outputs.items()}
        events = {name: symbolic(e) for name, e in self.events.items()}
        mass_s = symbolic(mass)
        forcing_s = symbolic(forcing)
        intermediates_s = [(symbol, symbolic(expr)) for symbol, expr in intermediates]
        known = set(q_sym) | set(u_sym) | set(self._parameters.values()) | set(self._inputs.values())
        leftover = (mass_s.free_symbols | forcing_s.free_symbols) - known - {s for s, _ in intermediates}
        leftover |= set().union(*(e.free_symbols for _, e in intermediates_s)) - known
        if leftover:
            raise RuntimeError(f"{self.name}: unresolved symbols in the equations: {sorted(map(str, leftover))}")
        fingerprint = hashlib.sha256(
            "|".join([self.name, *names, *self._parameters, *self._inputs, *outputs, *events]).encode()
        ).hexdigest()[:16]
        return Equations(
            name=self.name, coordinates=names, q=q_sym, u=u_sym, udot=ud_sym,
            parameters=list(self._parameters), parameter_symbols=list(self._parameters.values()),
            inputs=list(self._inputs), input_symbols=list(self._inputs.values()),
            mass_matrix=mass_s, forcing=forcing_s, outputs=outputs, events=events,
            fingerprint=fingerprint, intermediates=intermediates_s,
        )

    def _loads_through_symbols(self):
        """Each load's components as new symbols, with their expressions aside.

        Kane's method then dots partial velocities with short symbolic vectors instead of the
        full force laws (grip, strings, contacts), which cuts derivation time several-fold; the
        generated code computes each force once and projects it."""
        loads, intermediates = [], []
        for target, vector in self._loads:
            frame = self.base
            if self.formulation == "lean":  # in the frame the point's velocity is written in (carry)
                frame = target if isinstance(target, me.ReferenceFrame) else self._carriers.get(target, self.base)
            axes = (frame.x, frame.y, frame.z)
            vector_out = 0 * self.base.x
            for axis in axes:
                component = vector.dot(axis)
                if component == 0:
                    continue
                symbol = sm.Symbol(f"f_{len(intermediates)}", real=True)
                intermediates.append((symbol, component))
                vector_out += symbol * axis
            loads.append((target, vector_out))
        return loads, intermediates


def _identifier(prefix: str, name: str, index: int) -> str:
    """A symbol name that is a valid Python identifier and still hints at the parameter."""
    clean = "".join(c if c.isalnum() else "_" for c in name.split(".")[-1])[:24]
    return f"{prefix}{index}_{clean}"
