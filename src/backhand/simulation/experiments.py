"""The chapter 5 experiments, simulated: ball on a force plate, ball on the clamped stringbed
(normal and oblique), a weight hung from the stringbed, and the suspended frame's vibration.

Each function returns a plain dict of results (units in the key names) and, where a trace says
more than a number, a pandas DataFrame of the time series under the key ``"trace"``.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from backhand.components.frame import frame_parameters
from backhand.components.stringbed import GEOMETRY, LISTING_PARTICLE, POINTS, friction_region, layout
from backhand.errors import InputError
from backhand.mechanics.model import InputPlan, Ramp
from backhand.models.rigs import model
from backhand.parameters.ball import contact_coefficients, friction_parameters, load_ball, speed_in_fitted_range
from backhand.parameters.racket import friction_coefficient, load_racket, racket_parameters

GRAVITY = 9.81


def _check_speed(speed: float) -> float:
    if not math.isfinite(speed) or speed <= 0:
        raise InputError("--speed", f"must be a positive speed in m/s, got {speed:g}")
    return float(speed)


def _ball_parameters(ball, normal_speed: float, ramp_s: float | None) -> tuple[dict, InputPlan]:
    k, c = contact_coefficients(ball, normal_speed)
    params = {"ball.mass_kg": ball["mass_kg"], "ball.contact_stiffness_n_m": k, "ball.contact_damping_ns_m": c,
              "ball.in_contact": 1.0, "ball.contact_couple_on_head": 0.0, **friction_parameters(ball)}
    plan = InputPlan(ramps={"ramp.ball_force": Ramp(0.0, ramp_s or ball["force_ramp_s"])})
    return params, plan


def _contact_then_flight(m, p_values: dict, y0, plan, event: str, rtol: float, atol: float,
                         t_contact_max: float = 0.02, sample_dt: float = 1e-5):
    """Integrate until the ball leaves (the event), sampling the contact phase."""
    p = m.parameter_vector(p_values)
    run = m.run(p, y0, t_contact_max, plan, rtol=rtol, atol=atol, sample_dt=sample_dt, events=(event,))
    if run.event != event:
        raise RuntimeError(f"the ball had not left the strings after {t_contact_max * 1e3:g} ms")
    times = np.append(run.times, run.t)
    states = np.vstack([run.states, run.y])
    trace = m.output_frame(times, states, p, plan)
    return run, trace


def plate(speed: float, ball_name: str = "pro-penn-titanium", *, damping: bool = True, ramp_s: float | None = None,
          rtol: float = 1e-9, atol: float = 1e-12) -> dict:
    """A ball fired normally at a rigid force plate (5.5.2)."""
    speed = _check_speed(speed)
    ball = load_ball(ball_name)
    m = model("plate")
    params, plan = _ball_parameters(ball, speed, ramp_s)
    if not damping:
        params["ball.contact_damping_ns_m"] = 0.0
    plan.constants["gravity.z"] = -GRAVITY
    run, trace = _contact_then_flight(m, params, m.state(u={"ball.x": -speed}), plan, "ball_leaves", rtol, atol)
    return {
        "speed_in_m_s": speed,
        "contact_time_ms": run.t * 1e3,
        "cor": float(run.y[m.n + m.coordinates.index("ball.x")] / speed),
        "peak_force_n": float(trace["ball_force_n"].max()),
        "stiffness_n_m": params["ball.contact_stiffness_n_m"],
        "damping_ns_m": params["ball.contact_damping_ns_m"],
        "speed_within_fitted_range": speed_in_fitted_range(ball, speed),
        "trace": trace[["time_s", "ball_force_n", "ball_penetration_m"]],
    }


def _racket_setup(racket_name: str, overrides: dict | None, point: tuple[int, int]):
    racket = load_racket(racket_name, overrides)
    params = racket_parameters(racket)
    for r, c in POINTS:
        params[f"ball.target.{r}_{c}"] = 1.0 if (r, c) == point else 0.0
        params[f"ball.friction_mu.{r}_{c}"] = friction_coefficient(racket, friction_region((r, c)))
    params["ball.face"] = 1.0
    return racket, params


def _node_position(racket, point) -> tuple[float, float]:
    pos = layout({n: racket[f"stringbed.geometry.{n}"] for n in GEOMETRY})
    return pos[LISTING_PARTICLE[point]]


def stringbed_impact(racket_name: str, point: tuple[int, int], speed: float, angle_deg: float = 0.0,
                     plane: str = "longitudinal", *, ball_name: str = "pro-penn-titanium",
                     overrides: dict | None = None, hold: str = "clamped", friction: bool = True,
                     ramp_s: float | None = None, rtol: float = 1e-9, atol: float = 1e-12) -> dict:
    """A ball fired at one of the nine stringbed points of the clamped racket (5.5.2, 5.6.2).

    ``angle_deg`` is measured from the stringbed normal, tilted towards the tip (plane
    'longitudinal', positive towards the tip) or across the face (plane 'lateral', positive
    towards column +1). The racket stands upright (tip up) in the rig."""
    speed = _check_speed(speed)
    if not -80 <= angle_deg <= 80:
        raise InputError("--angle", f"{angle_deg:g} degrees is not an impact angle", "give -80 to 80 degrees")
    if plane not in ("longitudinal", "lateral"):
        raise InputError("--plane", f"unknown plane {plane!r}", "choose longitudinal or lateral")
    ball = load_ball(ball_name)
    racket, params = _racket_setup(racket_name, overrides, point)
    theta = math.radians(angle_deg)
    normal_speed = speed * math.cos(theta)
    ball_params, plan = _ball_parameters(ball, normal_speed, ramp_s)
    params.update(ball_params)
    if not friction:
        params.update({f"ball.friction_mu.{r}_{c}": 0.0 for r, c in POINTS})
    plan.constants["gravity.z"] = -GRAVITY
    key = "racket-clamped" if hold == "clamped" else "racket-handle"
    m = model(key)
    lateral, along = _node_position(racket, point)
    tangent_axis = "ball.z" if plane == "longitudinal" else "ball.x"
    y0 = m.state(q={"ball.x": lateral, "ball.z": along},
                 u={"ball.y": -normal_speed, tangent_axis: speed * math.sin(theta)})
    run, trace = _contact_then_flight(m, params, y0, plan, f"ball_leaves_{point[0]}_{point[1]}", rtol, atol)
    v = run.y[m.n + m.coordinates.index("ball.x"): m.n + m.coordinates.index("ball.x") + 3]
    v_normal = v[1]
    v_tangent = v[2] if plane == "longitudinal" else v[0]
    tag = f"{point[0]}_{point[1]}"
    deflection = trace[f"string_deflection_{tag}_m"]
    return {
        "racket": racket.name, "point": list(point), "speed_in_m_s": speed, "angle_deg": angle_deg,
        "contact_time_ms": run.t * 1e3,
        "cor": float(v_normal / normal_speed),
        "peak_deflection_mm": float(np.max(np.abs(deflection)) * 1e3),
        "peak_force_n": float(trace[f"ball_force_{tag}_n"].max()),
        "speed_out_m_s": float(np.linalg.norm(v)),
        "rebound_angle_deg": float(math.degrees(math.atan2(v_tangent, v_normal))),
        "speed_within_fitted_range": speed_in_fitted_range(ball, normal_speed),
        "trace": pd.DataFrame({"time_s": trace["time_s"], "ball_force_n": trace[f"ball_force_{tag}_n"],
                               "string_deflection_m": deflection}),
    }


def static_load(racket_name: str, point: tuple[int, int], mass_kg: float, *, overrides: dict | None = None,
                tol: float = 1e-12) -> dict:
    """A weight hung from one stringbed point of the clamped, horizontal racket (5.6.2): the
    equilibrium deflection of that point, by a root solve of the string particles' forces."""
    if not math.isfinite(mass_kg) or mass_kg <= 0:
        raise InputError("--mass", f"must be a positive mass in kg, got {mass_kg:g}")
    m, p, plan, strings = _static_setup(racket_name, point, mass_kg, overrides)
    y = m.state()

    def residual(q):
        y[strings] = q
        return m.derivative(p, y, plan)[m.n + np.asarray(strings)]

    from scipy import optimize

    guess = np.full(len(strings), -0.005)
    solution = optimize.root(residual, guess, method="hybr", tol=tol)
    if not solution.success:
        raise RuntimeError(f"static solve failed: {solution.message}")
    deflection = solution.x[POINTS.index(point)]
    return {"racket": racket_name, "point": list(point), "mass_kg": mass_kg,
            "deflection_mm": float(-deflection * 1e3),
            "deflections_mm": {f"{r},{c}": float(-d * 1e3) for (r, c), d in zip(POINTS, solution.x, strict=True)}}


def _static_setup(racket_name, point, mass_kg, overrides):
    racket, params = _racket_setup(racket_name, overrides, point)
    ball = load_ball()
    ball_params, plan = _ball_parameters(ball, 25.0, None)
    params.update(ball_params)
    params["ball.in_contact"] = 0.0
    params[f"racket.stringbed.node_load_n.{point[0]}_{point[1]}"] = -mass_kg * GRAVITY
    plan.constants["gravity.y"] = -GRAVITY  # face horizontal, the weight hangs below it
    m = model("racket-clamped")
    strings = [m.coordinates.index(f"string_{r}_{c}") for r, c in POINTS]
    return m, m.parameter_vector(params), plan, strings


def settled_static_load(racket_name: str, point: tuple[int, int], mass_kg: float, damping_ns_m: float = 2.0,
                        duration_s: float = 0.3) -> float:
    """The same load applied dynamically to damped strings and left to settle: deflection (mm)
    at the end. A check on :func:`static_load`."""
    m, p, plan, strings = _static_setup(racket_name, point, mass_kg, None)
    p = p.copy()
    p[m.parameters.index("racket.stringbed.damping_ns_m")] = damping_ns_m
    run = m.run(p, m.state(), duration_s, plan, rtol=1e-8, atol=1e-11, sample_dt=1e-3)
    return float(-run.y[strings[POINTS.index(point)]] * 1e3)


# -- the suspended frame ---------------------------------------------------------------------------

def frame_linear_modes(racket_name: str, overrides: dict | None = None) -> dict:
    """Frequencies and decay of the frame's bending modes from the linearised equations of the
    free two-part frame (numerical Jacobian of the compiled equations at rest)."""
    racket = load_racket(racket_name, overrides)
    m = model("frame-suspended")
    values = frame_parameters(racket) | {f"hammer.direction_{i}": 0.0 for i in (1, 2, 3)}
    p = m.parameter_vector(values)
    plan = InputPlan()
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


def hammer_test(racket_name: str, mode: str, *, overrides: dict | None = None, peak_force_n: float = 50.0,
                pulse_s: float = 5e-4, duration_s: float = 0.1, sample_dt: float = 5e-5) -> dict:
    """The impact-hammer test of 5.4.2, simulated: a half-sine force pulse on the handle point,
    in (mode 'in_plane') or out of ('out_of_plane') the plane of the face, and the handle's
    acceleration along the blow. Frequency from the zero-padded spectrum; half-life from the
    decay of the acceleration envelope after the pulse."""
    racket = load_racket(racket_name, overrides)
    m = model("frame-suspended")
    direction = {"out_of_plane": (0.0, 1.0, 0.0), "in_plane": (1.0, 0.0, 0.0)}[mode]
    values = frame_parameters(racket) | {f"hammer.direction_{i}": d for i, d in zip((1, 2, 3), direction, strict=True)}
    p = m.parameter_vector(values)
    grid_dt = 1e-6
    t_grid = np.arange(0.0, duration_s + grid_dt, grid_dt)
    pulse = np.where(t_grid < pulse_s, peak_force_n * np.sin(np.pi * t_grid / pulse_s), 0.0)
    plan = InputPlan(columns={"hammer.force_n": pulse}, grid_t0=0.0, grid_dt=grid_dt)
    run = m.run(p, m.state(), duration_s, plan, rtol=1e-9, atol=1e-12, sample_dt=sample_dt, h_max=2e-5)
    trace = m.output_frame(run.times, run.states, p, plan)
    axis = 2 if mode == "out_of_plane" else 1
    acc = trace[f"handle_acceleration_{axis}_m_s2"].to_numpy()
    after = run.times > 3 * pulse_s
    series = acc[after] - acc[after].mean()
    n_fft = 1 << 18
    spectrum = np.abs(np.fft.rfft(series * np.hanning(series.size), n_fft))
    freqs = np.fft.rfftfreq(n_fft, sample_dt)
    peak_hz = float(freqs[np.argmax(spectrum)])
    from scipy import signal

    envelope = np.abs(signal.hilbert(series))
    t_after = run.times[after]
    core = slice(series.size // 10, series.size * 9 // 10)  # the Hilbert envelope is poor at the ends
    slope = np.polyfit(t_after[core], np.log(envelope[core]), 1)[0]
    return {
        "mode": mode, "peak_hz": peak_hz,
        "half_life_ms": float(np.log(2) / -slope * 1e3) if slope < 0 else math.inf,
        "peak_acceleration_m_s2": float(np.max(np.abs(acc))),
        "trace": pd.DataFrame({"time_s": run.times, "acceleration_m_s2": acc}),
    }
