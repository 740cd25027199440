"""The chapter 5 experiments, simulated: ball on a force plate, ball on the clamped stringbed
(normal and oblique), a weight hung from the stringbed, and the suspended frame's vibration.

Each function returns a plain dict of results (units in the key names) and, where a trace says
more than a number, a pandas DataFrame of the time series under the key ``"trace"``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import partial

import numpy as np
import pandas as pd

from backhand.components import face
from backhand.components.face import POINTS, Impact
from backhand.components.frame import frame_parameters
from backhand.errors import InputError
from backhand.mechanics.assembly import FORMULATIONS
from backhand.mechanics.model import InputPlan, Ramp, column_index
from backhand.mechanics.problem import Phase, Problem, Settings, Solution, solve, solve_batch
from backhand.models.backhand import formulation_key
from backhand.models.rigs import model
from backhand.presets import Preset
from backhand.presets.ball import contact_coefficients, friction_parameters, load_ball, speed_in_fitted_range
from backhand.presets.racket import (
    load_racket,
    particle_friction,
    racket_parameters,
    racket_with,
    split_overrides,
    stringbed_geometry,
)

GRAVITY_M_S2 = 9.81  # magnitude; every model takes gravity as an input vector, pointing down


def gravity(down: str = "z") -> dict[str, float]:
    """Gravity inputs (base components) for a rig whose -``down`` axis points down."""
    return {f"gravity.{a}": (-GRAVITY_M_S2 if a == down else 0.0) for a in "xyz"}


def _check_speed(speed: float) -> float:
    if not math.isfinite(speed) or not 0 < speed <= 100:
        raise InputError("--speed", f"{speed:g} m/s is not an impact speed", "give a speed in (0, 100] m/s")
    return float(speed)


def _ball_values(ball, normal_speed: float) -> tuple[dict, InputPlan]:
    k, c = contact_coefficients(ball, normal_speed)
    params = {"ball.mass_kg": ball["mass_kg"], "ball.contact_stiffness_n_m": k, "ball.contact_damping_ns_m": c,
              "ball.in_contact": 1.0, "ball.contact_couple_on_head": 0.0, **friction_parameters(ball)}
    plan = InputPlan(ramps={"ramp.ball_force": Ramp(0.0, ball["force_ramp_s"])})
    return params, plan


def _contact(m, values: dict, y0, plan: InputPlan, event: str, rtol: float, atol: float, t_contact_max: float = 0.02,
             sample_dt: float = 1e-5) -> Problem:
    """The ball on a surface until it leaves (the event), sampled through the contact."""
    return Problem(m, m.vector_from(values), y0, plan, t_contact_max,
                   phases=(Phase("contact", until=event, must_end_by_event=True),),
                   settings=Settings(rtol=rtol, atol=atol, sample_dt=sample_dt))


def plate(speed: float, ball_name: str = "pro-penn-titanium", *, damping: bool = True, ramp_s: float | None = None,
          overrides: dict | None = None, rtol: float = 1e-9, atol: float = 1e-12) -> dict:
    """A ball fired normally at a rigid force plate (5.5.2); ``overrides``: ``ball.*`` paths."""
    speed = _check_speed(speed)
    racket_overrides, ball_overrides = split_overrides(overrides)
    if racket_overrides:
        raise InputError(f"racket.{next(iter(racket_overrides))}", "the force plate has no racket",
                         "give ball.* paths only")
    ball = load_ball(ball_name, ball_overrides | ({"force_ramp_s": ramp_s} if ramp_s else {}))
    problem = plate_problem(ball, speed, rtol, atol)
    if not damping:
        problem = problem.with_parameters({"ball.contact_damping_ns_m": 0.0})
    solution = solve(problem)
    m, values = problem.model, dict(zip(problem.model.parameters, problem.parameters, strict=True))
    trace = solution.outputs()
    return {
        "speed_in_m_s": speed,
        "contact_time_ms": solution.t_final * 1e3,
        "cor": float(solution.final_state[m.n + m.coordinates.index("ball.x")] / speed),
        "peak_force_n": float(trace["ball_force_n"].max()),
        "stiffness_n_m": values["ball.contact_stiffness_n_m"],
        "damping_ns_m": values["ball.contact_damping_ns_m"],
        "speed_within_fitted_range": speed_in_fitted_range(ball, speed),
        "trace": trace[["time_s", "ball_force_n", "ball_penetration_m"]],
    }


def plate_problem(ball: Preset, speed: float, rtol: float = 1e-9, atol: float = 1e-12) -> Problem:
    """The ball fired along -x at the plate at ``speed`` until it leaves."""
    m = model("plate")
    values, plan = _ball_values(ball, speed)
    plan.constants.update(gravity("z"))
    return _contact(m, values, m.state(u={"ball.x": -speed}), plan, "ball_leaves", rtol, atol)


def _impact(point) -> Impact:
    """A stringbed particle ``(R, C)`` or an :class:`~backhand.components.face.Impact` as given."""
    return point if isinstance(point, Impact) else face.at_node(point)


def impact_at(racket_name: str, along_mm: float, across_mm: float, overrides: dict | None = None) -> Impact:
    """The impact ``along_mm``, ``across_mm`` from the centre particle of this racket's stringbed."""
    racket = load_racket(racket_name, split_overrides(overrides)[0])
    return face.at_offset(stringbed_geometry(racket), along_mm, across_mm)


def racket_values(racket, point: tuple[int, int] | Impact) -> dict[str, float]:
    """Run-time values of a racket struck at one stringbed point (a particle or a blend of them)."""
    impact = _impact(point)
    values = racket_parameters(racket)
    values |= impact.target_values() | particle_friction(racket)
    values["ball.face"] = 1.0
    return values


def _node_position(racket, point) -> tuple[float, float]:
    return _impact(point).position(stringbed_geometry(racket))


@dataclass(frozen=True)
class StringbedImpact:
    """A prepared stringbed impact: the problem and what its summary needs. Solving it again with
    other racket values (:meth:`with_racket`) reads no file."""

    problem: Problem
    racket: Preset
    ball: Preset
    point: tuple[int, int] | Impact
    speed: float
    angle_deg: float
    plane: str

    @property
    def normal_speed(self) -> float:
        return self.speed * math.cos(math.radians(self.angle_deg))

    def with_racket(self, overrides: dict) -> StringbedImpact:
        """The same impact with racket preset values changed (paths as in the preset, validated)."""
        return self.with_checked_racket(racket_with(self.racket, overrides))

    def with_checked_racket(self, racket: Preset) -> StringbedImpact:
        """The same impact with another racket preset, already validated (:func:`racket_with`)."""
        values = racket_values(racket, self.point)
        return replace(self, problem=self.problem.with_parameters(
            {k: v for k, v in values.items() if k in self.problem.model.parameter_index}), racket=racket)

    def summarise(self, solution: Solution) -> dict:
        m = self.problem.model
        i = m.n + m.coordinates.index("ball.x")
        v = solution.final_state[i:i + 3]
        v_tangent = v[2] if self.plane == "longitudinal" else v[0]
        impact = _impact(self.point)
        trace = solution.output_columns()  # arrays, not a frame: a batch's threads share the GIL here
        deflection = sum(w * trace[f"string_deflection_{r}_{c}_m"] for (r, c), w in impact.weights)
        return {
            "racket": self.racket.name, "point": list(impact.nearest), "impact_mm": impact.place_mm,
            "speed_in_m_s": self.speed,
            "angle_deg": self.angle_deg, "contact_time_ms": solution.t_final * 1e3,
            "cor": float(v[1] / self.normal_speed),
            "peak_deflection_mm": float(np.max(np.abs(deflection)) * 1e3),
            "peak_force_n": float(trace["ball_force_n"].max()),
            "speed_out_m_s": float(np.linalg.norm(v)),
            "rebound_angle_deg": float(math.degrees(math.atan2(v_tangent, v[1]))),
            "speed_within_fitted_range": speed_in_fitted_range(self.ball, self.normal_speed),
            "trace": pd.DataFrame(np.column_stack([trace["time_s"], trace["ball_force_n"], deflection]),
                                  columns=column_index(("time_s", "ball_force_n", "string_deflection_m"))),
        }


def prepare_stringbed_impact(racket_name: str, point: tuple[int, int], speed: float, angle_deg: float = 0.0,
                             plane: str = "longitudinal", *, ball_name: str = "pro-penn-titanium",
                             overrides: dict | None = None, hold: str = "clamped", friction: bool = True,
                             rtol: float = 1e-9, atol: float = 1e-12, formulation: str = "lean") -> StringbedImpact:
    """A ball fired at one of the nine stringbed points of the clamped racket (5.5.2, 5.6.2).

    ``angle_deg`` is measured from the stringbed normal, tilted towards the tip (plane
    'longitudinal', positive towards the tip) or across the face (plane 'lateral', positive
    towards column +1). The racket stands upright (tip up) in the rig. ``overrides`` maps
    parameter paths (``racket.*`` and ``ball.*``, as ``backhand parameters`` lists them) to values.
    ``formulation`` picks the rig's model (``options.formulation``: lean or reference)."""
    speed = _check_speed(speed)
    if not (math.isfinite(angle_deg) and -80 <= angle_deg <= 80):
        raise InputError("--angle", f"{angle_deg:g} degrees is not an impact angle", "give -80 to 80 degrees")
    if plane not in ("longitudinal", "lateral"):
        raise InputError("--plane", f"unknown plane {plane!r}", "choose longitudinal or lateral")
    if hold not in ("clamped", "handle"):
        raise InputError("--hold", f"unknown hold {hold!r}", "choose clamped or handle")
    if formulation not in FORMULATIONS:
        raise InputError("formulation", f"unknown formulation {formulation!r}",
                         f"choose one of {', '.join(FORMULATIONS)}")
    racket_overrides, ball_overrides = split_overrides(overrides)
    racket = load_racket(racket_name, racket_overrides)
    ball = load_ball(ball_name, ball_overrides)
    normal_speed = speed * math.cos(math.radians(angle_deg))
    values = racket_values(racket, point)
    ball_values, plan = _ball_values(ball, normal_speed)
    values.update(ball_values)
    if not friction:
        values.update({f"ball.friction_mu.{r}_{c}": 0.0 for r, c in POINTS})
    plan.constants.update(gravity("z"))
    m = model(formulation_key("racket-clamped" if hold == "clamped" else "racket-handle", formulation))
    lateral, along = _node_position(racket, point)
    theta = math.radians(angle_deg)
    tangent_axis = "ball.z" if plane == "longitudinal" else "ball.x"
    y0 = m.state(q={"ball.x": lateral, "ball.z": along},
                 u={"ball.y": -normal_speed, tangent_axis: speed * math.sin(theta)})
    return StringbedImpact(_contact(m, values, y0, plan, "ball_leaves", rtol, atol), racket, ball, point, speed,
                           angle_deg, plane)


def stringbed_impact(racket_name: str, point: tuple[int, int], speed: float, angle_deg: float = 0.0,
                     plane: str = "longitudinal", **kwargs) -> dict:
    """Prepare, solve and summarise one stringbed impact (arguments as :func:`prepare_stringbed_impact`)."""
    impact = prepare_stringbed_impact(racket_name, point, speed, angle_deg, plane, **kwargs)
    return impact.summarise(solve(impact.problem))


def stringbed_impact_batch(impact: StringbedImpact, racket_overrides: list[dict],
                           workers: int | None = None) -> list[dict]:
    """One prepared impact for many sets of racket values (all validated before any run), on every
    core: each thread makes, solves and summarises its impacts (integration and outputs release the
    GIL). Making a variant's problem is a fifth of an impact's time, all of it Python: made on the
    threads, the first impacts integrate while the next are made, where made beforehand the second
    core waited for all of them."""
    rackets = [racket_with(impact.racket, o) for o in racket_overrides]  # validated before any run
    variants: list[StringbedImpact | None] = [None] * len(rackets)

    def make(k: int) -> Problem:
        variants[k] = impact.with_checked_racket(rackets[k])
        return variants[k].problem

    return solve_batch(impact.problem, [partial(make, k) for k in range(len(rackets))], workers=workers,
                       then=lambda k, solution: variants[k].summarise(solution))


def static_load(racket_name: str, point: tuple[int, int], mass_kg: float, *, overrides: dict | None = None,
                tol: float = 1e-12) -> dict:
    """A weight hung from one stringbed point of the clamped, horizontal racket (5.6.2): the
    equilibrium deflection of that point, by a root solve of the string particles' forces."""
    if not (math.isfinite(mass_kg) and 0 < mass_kg <= 100):
        raise InputError("--mass", f"{mass_kg:g} kg is not a load for a stringbed", "give a mass in (0, 100] kg")
    m, p, plan, strings = _static_setup(racket_name, point, mass_kg, overrides)
    packed = plan.arrays(list(m.inputs))
    y = m.state()

    def residual(q):
        y[strings] = q
        return m.derivative(p, y, packed)[m.n + np.asarray(strings)]

    from scipy import optimize

    guess = np.full(len(strings), -0.005)
    solution = optimize.root(residual, guess, method="hybr", tol=tol)
    if not solution.success:
        raise RuntimeError(f"static solve failed: {solution.message}")
    impact = _impact(point)
    deflection = sum(w * solution.x[POINTS.index(p)] for p, w in impact.weights)
    return {"racket": racket_name, "point": list(impact.nearest), "impact_mm": impact.place_mm, "mass_kg": mass_kg,
            "deflection_mm": float(-deflection * 1e3),
            "deflections_mm": {f"{r},{c}": float(-d * 1e3) for (r, c), d in zip(POINTS, solution.x, strict=True)}}


def _static_setup(racket_name, point, mass_kg, overrides):
    racket_overrides, ball_overrides = split_overrides(overrides)
    params = racket_values(load_racket(racket_name, racket_overrides), point)
    ball_params, plan = _ball_values(load_ball("pro-penn-titanium", ball_overrides), 25.0)
    params.update(ball_params)
    params["ball.in_contact"] = 0.0
    for (r, c), share in _impact(point).weights:  # a place between particles: shared as the ball's force
        params[f"racket.stringbed.node_load_n.{r}_{c}"] = -share * mass_kg * GRAVITY_M_S2
    plan.constants.update(gravity("y"))  # face horizontal, the weight hangs below it
    m = model("racket-clamped")
    strings = [m.coordinates.index(f"string_{r}_{c}") for r, c in POINTS]
    return m, m.vector_from(params), plan, strings


def settled_static_load(racket_name: str, point: tuple[int, int], mass_kg: float, damping_ns_m: float = 2.0,
                        duration_s: float = 0.3) -> float:
    """The same load applied dynamically to damped strings and left to settle: deflection (mm)
    at the end. A check on :func:`static_load`."""
    m, p, plan, strings = _static_setup(racket_name, point, mass_kg, None)
    p = p.copy()
    p[m.parameters.index("racket.stringbed.damping_ns_m")] = damping_ns_m
    solution = solve(Problem(m, p, m.state(), plan, duration_s, settings=Settings(rtol=1e-8, atol=1e-11,
                                                                                  sample_dt=1e-3)))
    return float(-sum(w * solution.final_state[strings[POINTS.index(p)]] for p, w in _impact(point).weights)
                 * 1e3)


# -- the suspended frame ---------------------------------------------------------------------------

def frame_linear_modes(racket_name: str, overrides: dict | None = None) -> dict:
    """Frequencies and decay of the frame's bending modes from the linearised equations of the
    free two-part frame (numerical Jacobian of the compiled equations at rest)."""
    racket = load_racket(racket_name, overrides)
    m = model("frame-suspended")
    values = frame_parameters(racket) | {f"hammer.direction_{i}": 0.0 for i in (1, 2, 3)}
    p = m.parameter_vector(values)
    plan = InputPlan(constants={"hammer.force_n": 0.0, **{f"gravity.{a}": 0.0 for a in "xyz"}}).arrays(list(m.inputs))
    y0 = m.state()
    n2 = 2 * m.n
    jac = np.empty((n2, n2))
    h = 1e-7
    for j in range(n2):
        step = np.zeros(n2)
        step[j] = h
        jac[:, j] = (m.derivative(p, y0 + step, plan) - m.derivative(p, y0 - step, plan)) / (2 * h)
    eigenvalues, vectors = np.linalg.eig(jac)
    result = {}
    for mode, coordinate in (("out_of_plane", "racket.bend_out_of_plane"), ("in_plane", "racket.bend_in_plane")):
        index = m.coordinates.index(coordinate)
        weight = np.abs(vectors[index]) * (np.abs(eigenvalues.imag) > 1.0)
        lam = eigenvalues[int(np.argmax(weight))]
        result[f"{mode}_hz"] = float(abs(lam.imag) / (2 * np.pi))
        result[f"{mode}_half_life_ms"] = float(np.log(2) / -lam.real * 1e3) if lam.real < 0 else math.inf
    return result


def two_body_modes(racket) -> dict:
    """Closed-form bending frequency and half-life of two rigid bodies on a torsional pin, free
    in space (an independent check of the linearised model)."""
    out = {}
    m_e, m_f = racket["frame.handle_mass_kg"], racket["frame.head_mass_kg"]
    d_e = racket["frame.pin_from_butt_m"] - racket["frame.handle_com_from_butt_m"]
    d_f = racket["frame.head_com_from_pin_m"]
    reduced = m_e * m_f / (m_e + m_f)
    for mode, axis in (("out_of_plane", "transverse"), ("in_plane", "frontal")):
        a = racket[f"frame.handle_inertia_{axis}_kgm2"] + reduced * d_e**2
        d = racket[f"frame.head_inertia_{axis}_kgm2"] + reduced * d_f**2
        b = reduced * d_e * d_f
        k, c = racket[f"frame.{mode}_stiffness_nm_rad"], racket[f"frame.{mode}_damping_nms_rad"]
        omega2 = k * (a + d + 2 * b) / (a * d - b * b)
        sigma = c * omega2 / (2 * k)
        out[f"{mode}_hz"] = math.sqrt(omega2 - sigma**2) / (2 * math.pi)
        out[f"{mode}_half_life_ms"] = math.log(2) / sigma * 1e3 if sigma > 0 else math.inf
    return out


def hammer_problem(racket: Preset, mode: str, peak_force_n: float = 50.0, pulse_s: float = 5e-4,
                   duration_s: float = 0.1, sample_dt: float = 5e-5) -> Problem:
    """The suspended frame struck by a half-sine hammer pulse on the handle point, in or out of plane."""
    m = model("frame-suspended")
    direction = {"out_of_plane": (0.0, 1.0, 0.0), "in_plane": (1.0, 0.0, 0.0)}[mode]
    values = frame_parameters(racket) | {f"hammer.direction_{i}": d for i, d in zip((1, 2, 3), direction, strict=True)}
    grid_dt = 1e-6
    t_grid = np.arange(0.0, duration_s + grid_dt, grid_dt)
    pulse = np.where(t_grid < pulse_s, peak_force_n * np.sin(np.pi * t_grid / pulse_s), 0.0)
    plan = InputPlan(columns={"hammer.force_n": pulse}, constants={f"gravity.{a}": 0.0 for a in "xyz"},
                     grid_t0=0.0, grid_dt=grid_dt)
    return Problem(m, m.parameter_vector(values), m.state(), plan, duration_s,
                   settings=Settings(rtol=1e-9, atol=1e-12, sample_dt=sample_dt, h_max=2e-5))


def hammer_test(racket_name: str, mode: str, *, overrides: dict | None = None, peak_force_n: float = 50.0,
                pulse_s: float = 5e-4, duration_s: float = 0.1, sample_dt: float = 5e-5) -> dict:
    """The impact-hammer test of 5.4.2, simulated: a half-sine force pulse on the handle point,
    in (mode 'in_plane') or out of ('out_of_plane') the plane of the face, and the handle's
    acceleration along the blow. Frequency from the zero-padded spectrum; half-life from the
    decay of the acceleration envelope after the pulse."""
    solution = solve(hammer_problem(load_racket(racket_name, overrides), mode, peak_force_n, pulse_s, duration_s,
                                    sample_dt))
    trace = solution.outputs(grid_only=True)
    times = trace["time_s"].to_numpy()
    axis = 2 if mode == "out_of_plane" else 1
    acc = trace[f"handle_acceleration_{axis}_m_s2"].to_numpy()
    after = times > 3 * pulse_s
    series = acc[after] - acc[after].mean()
    n_fft = 1 << 18
    spectrum = np.abs(np.fft.rfft(series * np.hanning(series.size), n_fft))
    freqs = np.fft.rfftfreq(n_fft, sample_dt)
    peak_hz = float(freqs[np.argmax(spectrum)])
    from scipy import signal

    envelope = np.abs(signal.hilbert(series))
    t_after = times[after]
    core = slice(series.size // 10, series.size * 9 // 10)  # the Hilbert envelope is poor at the ends
    slope = np.polyfit(t_after[core], np.log(envelope[core]), 1)[0]
    return {
        "mode": mode, "peak_hz": peak_hz,
        "half_life_ms": float(np.log(2) / -slope * 1e3) if slope < 0 else math.inf,
        "peak_acceleration_m_s2": float(np.max(np.abs(acc))),
        "trace": pd.DataFrame({"time_s": times, "acceleration_m_s2": acc}),
    }
