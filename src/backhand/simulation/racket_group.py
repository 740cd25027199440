"""The racket group (handle, head, strings, ball, grip) integrated on the moving hand, in two
phases: ball on the strings until it leaves (an event), then free."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from backhand.errors import InputError
from backhand.mechanics.model import LINEAR_DOWN, QUINTIC_DOWN, InputPlan, Ramp
from backhand.mechanics.problem import Phase, Problem, Settings, solve
from backhand.models.backhand import formulation_key, model
from backhand.motion import rotations
from backhand.motion.chain import ChainState
from backhand.motion.racket_in_hand import relative_point_velocity
from backhand.presets.ball import contact_coefficients, friction_parameters
from backhand.presets.racket import (
    particle_friction,
    racket_parameters,
    stringbed_geometry,
)
from backhand.simulation.preparation import grip_factor, scaled_grip
from backhand.simulation.setup import INPUT_DT, Setup, gravity_magnitude, prescribed_base
from backhand.trials.trial_file import Trial


def grip_rotation(trial: Trial) -> np.ndarray:
    return rotations.matrix(*trial.racket_in_hand_orientation_rad)


def racket_initial_pose(setup: Setup) -> tuple[np.ndarray, np.ndarray]:
    """Handle point (the listing's PRDO) and the struck point on the strings at impact, in hand axes
    from the hand's mass centre: the handle midway between the eminences, along the grip axis."""
    grip_axes = grip_rotation(setup.trial)
    g = setup.grip
    handle = grip_axes @ np.array([0.0, g["hypothenar_offset_2_m"], g["hypothenar_offset_3_m"]
                                   + g["half_eminence_spacing_m"]])
    r = setup.racket
    lateral, along = setup.impact.position(stringbed_geometry(r))
    pin = r["frame.pin_from_butt_m"] - r["frame.handle_point_from_butt_m"]
    node = handle + grip_axes @ np.array([lateral, 0.0, pin + along])
    return handle, node


def handle_from_hand_point(setup: Setup) -> np.ndarray:
    """The handle point PRDO from the listing's hand point P9 (the first hypothenar spring end,
    +radius along GRIP1 from the eminence centre) at impact, in handle axes E = GRIP: the
    listing's Q17..Q19 (-0.025, 0, 0.03 with its geometry)."""
    g = setup.grip
    return np.array([-g["radius_m"], 0.0, g["half_eminence_spacing_m"]])


def racket_initial_speeds(setup: Setup) -> dict[str, float]:
    """The handle's generalised speeds at impact from the trial's in-hand speeds (listing U17..U22).

    The model's handle coordinates are the hand-axis components of PRDO from the hand's mass
    centre, and E's body-321 angles in the hand in the listing's order (handle_angle_3/2/1 =
    Q20/Q21/Q22). The angle speeds are therefore the listing's U20..U22 as they are; the position
    speeds are PRDO's velocity relative to the hand in hand axes, R U + w x R Q (the listing's
    measure numbers Q17..Q19 turn with E: backhand.motion.racket_in_hand)."""
    u = np.asarray(setup.parameters["racket_in_hand.handle_velocity_m_s"], dtype=float)
    rates = np.asarray(setup.parameters["racket_in_hand.angle_rates_rad_s"], dtype=float)
    v = relative_point_velocity(setup.trial.racket_in_hand_orientation_rad, u, rates, np.zeros(3),
                                handle_from_hand_point_m=handle_from_hand_point(setup))
    return {"racket.handle_x": v[0], "racket.handle_y": v[1], "racket.handle_z": v[2],
            "racket.handle_angle_3": rates[0], "racket.handle_angle_2": rates[1], "racket.handle_angle_1": rates[2]}


def racket_parameter_values(setup: Setup, normal_speed: float, face: float) -> dict[str, float]:
    k, c = contact_coefficients(setup.ball, normal_speed)
    values = racket_parameters(setup.racket)
    values["racket.frame.accelerometer_from_pin_m"] = setup.parameters["instrument.accelerometer_from_pin_m"]
    values.update({"ball.mass_kg": setup.ball["mass_kg"], "ball.contact_stiffness_n_m": k,
                   "ball.contact_damping_ns_m": c, "ball.in_contact": 1.0, "ball.face": face,
                   **friction_parameters(setup.ball),
                   "ball.contact_couple_on_head": float(setup.options["options.contact_couple_on_head"])})
    values |= setup.impact.target_values() | particle_friction(setup.racket)
    angles = setup.trial.racket_in_hand_orientation_rad
    values.update({f"grip.{k}": float(v) for k, v in setup.grip.items() if k != "ramp_s"})
    values.update(scaled_grip(values, grip_factor(setup.parameters)))
    values.update({"grip.frame_angle_3_rad": angles[0], "grip.frame_angle_2_rad": angles[1],
                   "grip.frame_angle_1_rad": angles[2], "grip.handle_twist_rest_rad": angles[0]})
    for eminence in ("hypothenar", "thenar"):
        for i in (1, 2, 3):
            values[f"grip.{eminence}_initial_force_{i}_n"] = 0.0
    values["grip.torsion_initial_nm"] = 0.0
    return values


INITIAL_FORCES = tuple(f"grip.{e}_initial_force_{i}_n" for e in ("hypothenar", "thenar") for i in (1, 2, 3)) + (
    "grip.torsion_initial_nm",)


HANDLE_COORDINATES = ("racket.handle_x", "racket.handle_y", "racket.handle_z", "racket.handle_angle_3",
                      "racket.handle_angle_2", "racket.handle_angle_1")


def solve_initial_grip_forces(problem: Problem) -> dict[str, float]:
    """The ramped initial grip forces and torque (the listing's R9H0..R19T0, TORE30) that give the
    handle no acceleration relative to the hand at impact: the racket then starts with the hand's
    own acceleration field, as the reconstructed trials assume. Least-norm, since the two axial
    forces act along one line."""
    m = problem.model
    rows = [m.n + m.coordinates.index(c) for c in HANDLE_COORDINATES]
    probes = [problem.parameters] + [problem.with_parameters({name: 1.0}).parameters for name in INITIAL_FORCES]
    base, *probed = m.derivatives(np.array(probes), problem.initial_state, problem.packed_inputs)[:, rows]
    solution, *_ = np.linalg.lstsq(np.array(probed).T - base[:, None], -base, rcond=None)
    return dict(zip(INITIAL_FORCES, solution.tolist(), strict=True))


@dataclass(frozen=True)
class RacketProblem:
    """The racket group ready to solve, and what its summary needs."""

    problem: Problem
    event: str
    inbound_normal_speed_m_s: float


def racket_problem(setup: Setup, chain: ChainState) -> RacketProblem:
    m = model(formulation_key("backhand-racket", setup.options["options.formulation"]))
    hand = chain.bodies["hand"]
    hand_com = chain.points["hand_com"]
    grip_ramp = setup.grip["ramp_s"]
    columns = prescribed_base(chain, "hand", gravity_magnitude(setup), lambda: (hand, hand_com))
    plan = InputPlan(columns=columns, grid_t0=0.0, grid_dt=INPUT_DT)
    plan.ramps = {
        "ramp.ball_force": Ramp(0.0, setup.ball["force_ramp_s"]),
        "ramp.grip_initial": Ramp(0.0, grip_ramp, QUINTIC_DOWN),
        "ramp.grip_torque": Ramp(0.0, grip_ramp, LINEAR_DOWN if setup.options["options.grip_torque_ramp"] == "linear"
                                 else QUINTIC_DOWN),
    }
    handle, node = racket_initial_pose(setup)
    rot0, w0 = hand.rotation[0], hand.angular_velocity[0]
    w_body = rot0.T @ w0
    ball_velocity = rot0.T @ (setup.trial.ball_inbound_velocity_m_s - hand_com.velocity[0]) - np.cross(w_body, node)
    normal = grip_rotation(setup.trial)[:, 1]  # the face normal F2 at impact, hand axes
    approach = float(ball_velocity @ normal)
    if approach == 0:
        raise InputError("trial.impact", "the ball is not moving towards the strings at impact")
    face = -math.copysign(1.0, approach)  # the contact normal points to the side the ball comes from
    values = racket_parameter_values(setup, abs(approach), face)
    angles = setup.trial.racket_in_hand_orientation_rad
    q0 = {"racket.handle_x": handle[0], "racket.handle_y": handle[1], "racket.handle_z": handle[2],
          "racket.handle_angle_3": angles[0], "racket.handle_angle_2": angles[1],
          "racket.handle_angle_1": angles[2], "ball.x": node[0], "ball.y": node[1], "ball.z": node[2]}
    u0 = {"ball.x": ball_velocity[0], "ball.y": ball_velocity[1], "ball.z": ball_velocity[2],
          **racket_initial_speeds(setup)}
    y0 = m.state(q0, u0)
    with_ball = setup.options["options.ball"]
    if not with_ball:
        values["ball.in_contact"] = 0.0
    event = "ball_leaves"
    phases = ((Phase("contact", until=event), Phase("flight", set_parameters={"ball.in_contact": 0.0}))
              if with_ball else (Phase("no ball"),))
    problem = Problem(m, m.parameter_vector(values), y0, plan, setup.end_s, phases=phases,
                      settings=Settings(rtol=setup.rtol, atol=setup.atol, sample_dt=setup.sample_s, sample_origin=0.0,
                                        h_max=2e-4))
    # Without them (Table 6.13's "no additional force term", 6.4.8) the handle's acceleration at
    # impact is only what the springs' preloads give it, not the hand's.
    if setup.options["options.grip_initial_forces"]:
        problem = problem.with_parameters(solve_initial_grip_forces(problem))
    return RacketProblem(problem, event, abs(approach))


def run_racket(setup: Setup, chain: ChainState, backend: str = "compiled",
               prepared: RacketProblem | None = None) -> dict[str, Any]:
    """Integrate the racket group on the prescribed hand. ``prepared``: the run's
    :func:`racket_problem`, where it was made beforehand."""
    racket = prepared or racket_problem(setup, chain)
    solution = solve(racket.problem, backend)
    series = solution.output_columns(grid_only=True)
    contact_end = solution.event_time(racket.event)
    separation = None
    if contact_end is not None:
        at = int(np.flatnonzero(solution.times == contact_end)[0])
        separation = global_ball_velocity(solution.states[at], racket.problem.model, chain, contact_end)
    return {"series": series, "contact_time_s": contact_end, "ball_velocity_out": separation,
            "values": dict(zip(racket.problem.model.parameters, racket.problem.parameters.tolist(), strict=True)),
            "inbound_normal_speed_m_s": racket.inbound_normal_speed_m_s, "n_rhs": solution.n_rhs}


def global_ball_velocity(y: np.ndarray, m, chain: ChainState, t: float,
                         joints: dict[int, tuple[float, float]] | None = None) -> np.ndarray:
    """The ball's velocity in N from its hand-frame state. ``joints``: chain input index -> (angle,
    rate) where the run's arm departs from the prescribed motion (the torque-driven joints)."""
    from backhand.motion.chain import chain_state

    k = int(round(t / INPUT_DT))
    if joints:  # the arm has left the prescribed motion: its state at t, from its own angles
        values, rates, accelerations = chain.inputs
        values, rates = values[k:k + 1].copy(), rates[k:k + 1].copy()
        for i, (angle, rate) in joints.items():
            values[0, i], rates[0, i] = angle, rate
        one = chain_state(chain.time[k:k + 1], values, rates, accelerations[k:k + 1], chain.params)
        hand, com, k = one.bodies["hand"], one.points["hand_com"], 0
    else:  # the prescribed chain at its own grid time
        hand, com = chain.bodies["hand"], chain.points["hand_com"]
    i = m.coordinates.index("ball.x")
    r_b, v_b = y[i:i + 3], y[m.n + i:m.n + i + 3]
    w_b = hand.rotation[k].T @ hand.angular_velocity[k]
    return com.velocity[k] + hand.rotation[k] @ (v_b + np.cross(w_b, r_b))
