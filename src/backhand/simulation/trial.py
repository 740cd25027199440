"""The full backhand: one trial from ball impact to ``end_ms`` after it (thesis chapter 3, 6).

Steps, each a function of this module:

1. the prescribed chain's kinematics on a fine time grid (``backhand.motion``);
2. the racket group (handle, head, strings, ball, grip) integrated on the moving hand, in two
   phases: ball on the strings until it leaves (an event), then free;
3. each wobbling mass integrated on its bone;
4. the joint loads from the forces those groups put on the bones (Kane's method with auxiliary
   speeds, as the listing), and the chapter 6 elbow loading measures.

Parameters come from the trial, the racket preset, the ball preset and the subject's wobbling
masses; any of them can be overridden by path (``racket.stringbed.initial_tension_n``,
``grip.hypothenar_stiffness_n_m``, ``wobbling.forearm.stiffness_n_m3``, ...), validated.
"""

from __future__ import annotations

import math
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import pandas as pd

from backhand import __version__
from backhand.components.stringbed import GEOMETRY, POINTS, friction_region, node_position, parse_point
from backhand.errors import InputError
from backhand.mechanics.model import LINEAR_DOWN, QUINTIC_DOWN, InputPlan, Ramp
from backhand.mechanics.problem import Phase, Problem, Settings, solve
from backhand.models.backhand import model
from backhand.motion import rotations
from backhand.motion.chain import ChainParameters, ChainState, chain_state_from_motion
from backhand.motion.columns import INDEX
from backhand.motion.external import Couple, ExternalLoads, PointForce
from backhand.motion.loads import joint_loads
from backhand.motion.racket_in_hand import relative_point_velocity
from backhand.motion.strength_check import strength_check
from backhand.motion.trials import IN_HAND_SPEEDS, Trial, load_trial
from backhand.parameters.backhand import LISTING_WOBBLING_SPRINGS, SEGMENTS, SPECS, defaults
from backhand.parameters.ball import BALL_SCHEMA, contact_coefficients, friction_parameters, load_ball
from backhand.parameters.parameter_set import Parameter, ParameterSet
from backhand.parameters.racket import (
    RACKET_SCHEMA,
    friction_coefficient,
    load_racket,
    racket_parameters,
    split_overrides,
)
from backhand.simulation.performance import racket_kinematics

IMPACT_WINDOW_S = 0.015  # s: "the greatest difference ... occurred in the first 15 ms" (6.4.3)
INPUT_DT = 5e-5  # s: grid of the tabulated arm motion (linear interpolation inside the integrator)
# A trial file's grip section (Table 4.7) -> the parameter paths.
TRIAL_GRIP_PATHS = {"hypothenar_stiffness_n_m": "grip.hypothenar_stiffness_n_m",
                    "thenar_stiffness_n_m": "grip.thenar_stiffness_n_m",
                    "hypothenar_damping_ns_m2": "grip.hypothenar_damping_ns_m2",
                    "thenar_damping_ns_m2": "grip.thenar_damping_ns_m2",
                    "handle_torsion_stiffness_nm_rad": "grip.torsion_stiffness_nm_rad",
                    "handle_torsion_damping_nms_rad2": "grip.torsion_damping_nms_rad",
                    "hypothenar_preload_n": "grip.hypothenar_preload_n", "thenar_preload_n": "grip.thenar_preload_n"}
# The trial's racket speeds in the hand at impact (listing U17..U22) -> Trial fields; the parameter
# paths are the trial file's own.
TRIAL_IN_HAND_FIELDS = {"racket_in_hand.handle_velocity_m_s": "racket_in_hand_handle_velocity_m_s",
                        "racket_in_hand.angle_rates_rad_s": "racket_in_hand_angle_rates_rad_s"}


@dataclass
class BackhandResult:
    """Time series (one row per sample, units in the column names) and the loading summary."""

    trial: int
    series: pd.DataFrame
    summary: dict[str, Any]
    parameters: dict[str, Any]
    timings: dict[str, float] = field(default_factory=dict)
    racket_kinematics: pd.DataFrame | None = None  # the racket relative to the hand, 4.5.2's format


def _grid(end_s: float) -> np.ndarray:
    return np.arange(0.0, end_s + 5 * INPUT_DT, INPUT_DT)


def base_inputs(body, origin, gravity_m_s2: float) -> dict[str, np.ndarray]:
    """Moving-base inputs for a prescribed body: its angular velocity and origin velocity in body
    components, their time derivatives, and gravity in body components."""
    rot = body.rotation
    to_body = lambda v: np.einsum("kji,kj->ki", rot, v)  # noqa: E731
    w = to_body(body.angular_velocity)
    v = to_body(origin.velocity)
    columns = {}
    for i, axis in enumerate("xyz"):
        columns[f"base.angular_velocity_{axis}"] = w[:, i]
        columns[f"base.angular_acceleration_{axis}"] = to_body(body.angular_acceleration)[:, i]
        columns[f"base.origin_velocity_{axis}"] = v[:, i]
    rate = to_body(origin.acceleration) - np.cross(w, v)
    gravity = to_body(np.broadcast_to([0.0, 0.0, -gravity_m_s2], w.shape))
    for i, axis in enumerate("xyz"):
        columns[f"base.origin_velocity_rate_{axis}"] = rate[:, i]
        columns[f"gravity.{axis}"] = gravity[:, i]
    return columns


@dataclass
class Setup:
    """Everything a run needs, resolved and validated: the trial, the equipment presets and the
    one parameter set (``parameters``: every path ``backhand parameters`` lists, with sources)."""

    trial: Trial
    point: tuple[int, int]
    racket: Any
    ball: Any
    parameters: ParameterSet
    chain: ChainParameters
    end_s: float
    sample_s: float
    rtol: float
    atol: float

    @property
    def options(self) -> dict[str, Any]:
        return {f"options.{k}": v for k, v in self.parameters.section("options").items()}

    @property
    def grip(self) -> dict[str, Any]:
        return self.parameters.section("grip")

    @property
    def wobbling(self) -> dict[str, dict[str, float]]:
        return {segment: self.parameters.section(f"wobbling.{segment}") for segment in SEGMENTS}


def trial_parameters(trial: Trial, racket, ball) -> ParameterSet:
    """The parameter set of one trial with these presets, before any override."""
    grip = ParameterSet(Parameter(path, float(getattr(trial.grip, field_name)), SPECS[path],
                                  trial.sources.get(f"grip.{field_name}", ""))
                        for field_name, path in TRIAL_GRIP_PATHS.items())
    in_hand = ParameterSet(Parameter(path, [float(x) for x in getattr(trial, field_name)], IN_HAND_SPEEDS[path],
                                     trial.sources.get(path, ""))
                           for path, field_name in TRIAL_IN_HAND_FIELDS.items())
    return (defaults().merged(grip).merged(in_hand).merged(ParameterSet.from_preset("racket.", racket, RACKET_SCHEMA))
            .merged(ParameterSet.from_preset("ball.", ball, BALL_SCHEMA)))


def prepare(trial: int | Trial, *, racket: str | None = None, point: str | tuple | None = None,
            overrides: dict[str, Any] | None = None, end_ms: float = 50.0, sample_ms: float = 0.5,
            rtol: float = 1e-7, atol: float = 1e-8) -> Setup:
    """Resolve a trial, its racket and every parameter override into a :class:`Setup`.
    ``overrides`` maps any path of :func:`trial_parameters` to a value (validated by its spec)."""
    trial = trial if isinstance(trial, Trial) else load_trial(trial)
    if not (math.isfinite(end_ms) and 0 < end_ms <= 100):
        raise InputError("--end-ms", f"{end_ms:g} ms is outside the simulated window", "give 0 < end <= 100 ms")
    if not (math.isfinite(sample_ms) and 0 < sample_ms <= 5):
        raise InputError("--sample-ms", f"{sample_ms:g} ms is not a sampling interval", "give 0 < dt <= 5 ms")
    overrides = dict(overrides or {})
    equipment = {k: overrides.pop(k) for k in list(overrides) if k.startswith(("racket.", "ball."))}
    racket_overrides, ball_overrides = split_overrides(equipment)
    racket_preset = load_racket(racket or trial.racket, racket_overrides)
    ball_preset = load_ball("pro-penn-titanium", ball_overrides)
    impact = point if isinstance(point, tuple) else parse_point(point or trial.impact_point)
    parameters = trial_parameters(trial, racket_preset, ball_preset).with_overrides(overrides)
    if parameters["options.wobbling_springs"] == "listing":
        parameters = parameters.with_overrides(
            {f"wobbling.{s}.{name}": v for s, (k, c) in LISTING_WOBBLING_SPRINGS.items()
             for name, v in (("stiffness_n_m3", k), ("damping_ns_m", c))})
    chain_values = parameters.section("chain")
    if not parameters["options.gravity"]:
        chain_values["gravity_m_s2"] = 0.0
    if parameters["options.body"] == "subject":
        chain, tissue = subject_body(chain_values["gravity_m_s2"])
        parameters = parameters.with_overrides({f"wobbling.{s}.{k}": v for s, values in tissue.items()
                                                for k, v in values.items()})
    else:
        chain = ChainParameters(**chain_values)
    return Setup(trial, impact, racket_preset, ball_preset, parameters, chain, end_ms * 1e-3, sample_ms * 1e-3,
                 rtol, atol)


def subject_body(gravity_m_s2: float) -> tuple[ChainParameters, dict[str, dict[str, float]]]:
    """The bundled subject's segments (backhand.player: yeadon inertia, Table 4.2 lengths, bone
    and soft tissue split by Eqs. 4.1-4.5) as chain parameters and wobbling masses. Inertia
    axes: the listing's axis 1 is each segment's long axis. The reconstructed trials were built
    on the listing's lengths, so with this body the ball starts a few millimetres from the
    trial's ball position (it is always placed on the struck particle)."""
    from backhand.player import subject_parameters

    s = subject_parameters()
    torso, arm, fore, hand = s["torso"], s["upper_arm"], s["forearm"], s["hand"]
    longest_first = lambda i: (i[2], i[0], i[1])  # noqa: E731  (lateral, frontal, long) -> listing 1, 2, 3
    ia, ib, ic = longest_first(torso["inertia_kgm2"]), longest_first(arm["fixed_inertia_kgm2"]), longest_first(
        fore["fixed_inertia_kgm2"])
    chain = ChainParameters.listing(
        thorax_mass_kg=torso["mass_kg"], upper_arm_mass_kg=arm["fixed_mass_kg"], forearm_mass_kg=fore["fixed_mass_kg"],
        hand_mass_kg=hand["mass_kg"],
        thorax_inertia_1_kg_m2=ia[0], thorax_inertia_2_kg_m2=ia[1], thorax_inertia_3_kg_m2=ia[2],
        upper_arm_inertia_1_kg_m2=ib[0], upper_arm_inertia_2_kg_m2=ib[1], upper_arm_inertia_3_kg_m2=ib[2],
        forearm_inertia_1_kg_m2=ic[0], forearm_inertia_2_kg_m2=ic[1], forearm_inertia_3_kg_m2=ic[2],
        hand_inertia_1_kg_m2=hand["inertia_kgm2"][0], hand_inertia_2_kg_m2=hand["inertia_kgm2"][1],
        hand_inertia_3_kg_m2=hand["inertia_kgm2"][2],
        shoulder_to_upper_arm_com_m=arm["fixed_com_m"], upper_arm_length_m=arm["length_m"],
        elbow_to_forearm_com_m=fore["fixed_com_m"], forearm_length_m=fore["length_m"],
        wrist_to_hand_com_m=hand["com_m"], gravity_m_s2=gravity_m_s2)
    tissue = {}
    for name, segment in (("upper_arm", arm), ("forearm", fore)):
        i1, i2, i3 = longest_first(segment["wobbling_inertia_kgm2"])
        tissue[name] = {"mass_kg": segment["wobbling_mass_kg"], "com_from_proximal_m": segment["wobbling_com_m"],
                        "inertia_1_kgm2": i1, "inertia_2_kgm2": i2, "inertia_3_kgm2": i3}
    return chain, tissue


def _gravity(setup: Setup) -> float:
    return setup.chain.gravity_m_s2


# -- the racket group ------------------------------------------------------------------------------

def _grip_rotation(trial: Trial) -> np.ndarray:
    return rotations.matrix(*trial.racket_in_hand_orientation_rad)


def racket_initial_pose(setup: Setup) -> tuple[np.ndarray, np.ndarray]:
    """Handle point (the listing's PRDO) and the struck string particle at impact, in hand axes
    from the hand's mass centre: the handle midway between the eminences, along the grip axis."""
    grip_axes = _grip_rotation(setup.trial)
    g = setup.grip
    handle = grip_axes @ np.array([0.0, g["hypothenar_offset_2_m"], g["hypothenar_offset_3_m"]
                                   + g["half_eminence_spacing_m"]])
    r = setup.racket
    lateral, along = node_position({n: r[f"stringbed.geometry.{n}"] for n in GEOMETRY}, setup.point)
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
    for r, col in POINTS:
        values[f"ball.target.{r}_{col}"] = float((r, col) == setup.point)
        values[f"ball.friction_mu.{r}_{col}"] = friction_coefficient(setup.racket, friction_region((r, col)))
    angles = setup.trial.racket_in_hand_orientation_rad
    values.update({f"grip.{k}": float(v) for k, v in setup.grip.items() if k != "ramp_s"})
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
    base = m.derivative(problem.parameters, problem.initial_state, problem.packed_inputs)[rows]
    columns = []
    for name in INITIAL_FORCES:
        probe = problem.with_parameters({name: 1.0})
        columns.append(m.derivative(probe.parameters, probe.initial_state, probe.packed_inputs)[rows] - base)
    solution, *_ = np.linalg.lstsq(np.array(columns).T, -base, rcond=None)
    return dict(zip(INITIAL_FORCES, solution.tolist(), strict=True))


@dataclass(frozen=True)
class RacketProblem:
    """The racket group ready to solve, and what its summary needs."""

    problem: Problem
    event: str
    inbound_normal_speed_m_s: float


def racket_problem(setup: Setup, chain: ChainState) -> RacketProblem:
    m = model("backhand-racket")
    hand = chain.bodies["hand"]
    hand_com = chain.points["hand_com"]
    grip_ramp = setup.grip["ramp_s"]
    plan = InputPlan(columns=base_inputs(hand, hand_com, _gravity(setup)), grid_t0=0.0, grid_dt=INPUT_DT)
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
    normal = _grip_rotation(setup.trial)[:, 1]  # the face normal F2 at impact, hand axes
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


def run_racket(setup: Setup, chain: ChainState, backend: str = "compiled") -> dict[str, Any]:
    racket = racket_problem(setup, chain)
    solution = solve(racket.problem, backend)
    series = solution.outputs(grid_only=True)
    contact_end = solution.event_time(racket.event)
    separation = None
    if contact_end is not None:
        at = int(np.flatnonzero(solution.times == contact_end)[0])
        separation = _global_ball_velocity(solution.states[at], racket.problem.model, chain, contact_end)
    return {"series": series, "contact_time_s": contact_end, "ball_velocity_out": separation,
            "values": dict(zip(racket.problem.model.parameters, racket.problem.parameters.tolist(), strict=True)),
            "inbound_normal_speed_m_s": racket.inbound_normal_speed_m_s, "n_rhs": solution.n_rhs}


def _global_ball_velocity(y: np.ndarray, m, chain: ChainState, t: float) -> np.ndarray:
    """The ball's velocity in N from its hand-frame state."""
    from backhand.motion.chain import chain_state

    values, rates, accelerations = chain.inputs
    k = int(round(t / INPUT_DT))
    one = chain_state(chain.time[k:k + 1], values[k:k + 1], rates[k:k + 1], accelerations[k:k + 1], chain.params)
    hand, com = one.bodies["hand"], one.points["hand_com"]
    i = m.coordinates.index("ball.x")
    r_b, v_b = y[i:i + 3], y[m.n + i:m.n + i + 3]
    w_b = hand.rotation[0].T @ hand.angular_velocity[0]
    return com.velocity[0] + hand.rotation[0] @ (v_b + np.cross(w_b, r_b))


# -- wobbling masses -------------------------------------------------------------------------------

def wobbling_problem(setup: Setup, chain: ChainState, segment: str) -> Problem:
    m = model("backhand-wobbling-mass")
    body = chain.bodies[segment]
    length = {"upper_arm": setup.chain.upper_arm_length_m, "forearm": setup.chain.forearm_length_m}[segment]
    plan = InputPlan(columns=base_inputs(body, body.origin, _gravity(setup)), grid_t0=0.0, grid_dt=INPUT_DT)
    values = {f"wobbling.{k}": v for k, v in setup.wobbling[segment].items()} | {"wobbling.length_m": length}
    # The listing starts the tissue 10 micrometres off the bone: the spring direction is then defined.
    y0 = m.state({"wobbling.end_x": 1e-5, "wobbling.end_y": 1e-5, "wobbling.end_z": 1e-5})
    return Problem(m, m.parameter_vector(values), y0, plan, setup.end_s,
                   settings=Settings(rtol=setup.rtol, atol=setup.atol * 1e-3, sample_dt=setup.sample_s,
                                     sample_origin=0.0))


def run_wobbling(setup: Setup, chain: ChainState, segment: str, backend: str = "compiled") -> pd.DataFrame:
    return solve(wobbling_problem(setup, chain, segment), backend).outputs(grid_only=True)


# -- joint loads -----------------------------------------------------------------------------------

def _to_n(body, frame: pd.DataFrame, pattern: str) -> np.ndarray:
    """Columns ``pattern`` (with {} for x, y, z) in body axes, as vectors in N."""
    local = frame[[pattern.format(a) for a in "xyz"]].to_numpy()
    return np.einsum("kij,kj->ki", body.rotation, local)


def external_loads(setup: Setup, chain: ChainState, racket: pd.DataFrame | None,
                   upper: pd.DataFrame, fore: pd.DataFrame) -> ExternalLoads:
    b, c, d = (chain.bodies[n] for n in ("upper_arm", "forearm", "hand"))
    length_b, length_c = setup.chain.upper_arm_length_m, setup.chain.forearm_length_m
    forces = [
        PointForce("upper_arm", _to_n(b, upper, "bone_proximal_force_{}_n"), offset_m=[0.0, 0.0, 0.0],
                   label="upper-arm tissue, shoulder"),
        PointForce("upper_arm", _to_n(b, upper, "bone_distal_force_{}_n"), offset_m=[length_b, 0.0, 0.0],
                   label="upper-arm tissue, elbow"),
        PointForce("forearm", _to_n(c, fore, "bone_distal_force_{}_n"), offset_m=[length_c, 0.0, 0.0],
                   label="forearm tissue, wrist"),
    ]
    # The listing ties the forearm tissue's proximal spring to P2, a point of the upper arm.
    if setup.options["options.forearm_tissue_anchor"] == "upper_arm":
        forces.append(PointForce("upper_arm", _to_n(b, fore, "bone_proximal_force_{}_n"), offset_m=[length_b, 0.0, 0.0],
                                 label="forearm tissue, elbow (on the upper arm, as the listing)"))
    else:
        forces.append(PointForce("forearm", _to_n(c, fore, "bone_proximal_force_{}_n"), offset_m=[0.0, 0.0, 0.0],
                                 label="forearm tissue, elbow"))
    couples = []
    if racket is not None:
        forces.append(PointForce("hand", _to_n(d, racket, "hand_reaction_force_{}_n"),
                                 offset_m=setup.chain.com_offset("hand"), label="grip"))
        moment = np.einsum("kij,kj->ki", d.rotation,
                           racket[[f"hand_reaction_moment_{a}_nm" for a in "xyz"]].to_numpy())
        couples.append(Couple("hand", moment, label="grip moment about the hand's centre"))
    return ExternalLoads(tuple(forces), tuple(couples))


def _rename_force_columns(frame: pd.DataFrame, prefix: str) -> pd.DataFrame:
    return frame.rename(columns={c: f"{prefix}{c}" for c in frame.columns if c != "time_s"})


def _no_ball(setup: Setup) -> Setup:
    """The same run without the ball: the swing's own loads, the baseline of the impact's."""
    return replace(setup, parameters=setup.parameters.with_overrides({"options.ball": False}))


def simulate(setup: Setup, *, no_ball_baseline: bool = True) -> BackhandResult:
    """Run a prepared setup. With ``no_ball_baseline`` (and a ball and racket in the run) the racket
    group is also solved without the ball, on a second thread, for the ``no_ball_*`` and
    ``impact_increment_*`` keys of the summary."""
    timings = {}
    started = time.perf_counter()
    grid = _grid(setup.end_s)
    chain_fine = chain_state_from_motion(setup.trial.motion, grid, setup.chain)
    samples = np.round(np.arange(0.0, setup.end_s + 1e-12, setup.sample_s), 12)
    timings["kinematics_s"] = time.perf_counter() - started
    with_racket = bool(setup.options["options.racket"])
    baseline = no_ball_baseline and with_racket and bool(setup.options["options.ball"])

    # The racket group's integration releases the GIL: the wobbling masses and the output-grid
    # kinematics are computed meanwhile on this thread (models loaded first: one compiler at a time).
    model("backhand-racket"), model("backhand-wobbling-mass")
    racket_out, no_ball_out = {}, {}
    with ThreadPoolExecutor(max_workers=2) as pool:
        started = time.perf_counter()
        racket_job = pool.submit(run_racket, setup, chain_fine) if with_racket else None
        no_ball_job = pool.submit(run_racket, _no_ball(setup), chain_fine) if baseline else None
        chain = chain_state_from_motion(setup.trial.motion, samples, setup.chain)
        upper = run_wobbling(setup, chain_fine, "upper_arm")
        fore = run_wobbling(setup, chain_fine, "forearm")
        timings["wobbling_s"] = time.perf_counter() - started
        if racket_job is not None:
            racket_out = racket_job.result()
            timings["racket_s"] = time.perf_counter() - started
        if no_ball_job is not None:
            no_ball_out = no_ball_job.result()
            timings["no_ball_racket_s"] = time.perf_counter() - started
    racket = racket_out.get("series")
    if racket is not None and len(racket) != len(samples):
        raise RuntimeError("racket samples do not match the output grid")
    started = time.perf_counter()
    method = setup.options["options.joint_load_method"]
    loads = joint_loads(chain, external=external_loads(setup, chain, racket, upper, fore), method=method)
    timings["joint_loads_s"] = time.perf_counter() - started

    columns = {"time_s": samples}
    columns.update({name: loads[name].to_numpy() for name in loads.columns})
    columns["elbow_torque_humeral_flexion_nm"] = humeral_flexion_torque(chain, loads)
    for segment, frame in (("upper_arm", upper), ("forearm", fore)):
        columns.update({f"{segment}_{c}": frame[c].to_numpy() for c in frame.columns if c.startswith("wobbling_")})
    if racket is not None:
        columns.update({c: racket[c].to_numpy() for c in racket.columns if c != "time_s"})
    series = pd.DataFrame(columns)
    summary = loading_summary(setup, series, racket_out)
    summary.update(strength_summary(chain, series, summary["warnings"]))
    if no_ball_out:
        no_ball_series = _no_ball_series(setup, chain, no_ball_out["series"], upper, fore, method)
        summary.update(impact_separation(summary, no_ball_series))
    parameters = {"trial": setup.trial.number, "reconstructed": setup.trial.reconstructed,
                  "racket": setup.racket.name, "point": list(setup.point), "end_ms": setup.end_s * 1e3,
                  "sample_ms": setup.sample_s * 1e3, "rtol": setup.rtol, "atol": setup.atol,
                  "options": setup.options, "grip": setup.grip, "wobbling": setup.wobbling,
                  "parameter_set": setup.parameters.rows(), "backhand_version": __version__}
    if racket_out:
        parameters["initial_grip_forces"] = {k: racket_out["values"][k] for k in INITIAL_FORCES}
    kinematics = racket_kinematics(chain, series) if racket is not None else None
    return BackhandResult(setup.trial.number, series, summary, parameters, timings, kinematics)


def humeral_flexion_torque(chain: ChainState, loads: pd.DataFrame) -> np.ndarray:
    """The elbow's net torque about the humeral flexion axis B3 (the axis ABC3 turns about), beside
    the listing's component along the forearm's C3."""
    along_c = loads[["elbow_torque_supination_nm", "elbow_torque_adduction_nm", "elbow_torque_flexion_nm"]]
    in_n = np.einsum("kij,kj->ki", chain.bodies["forearm"].rotation, along_c.to_numpy())
    return np.einsum("ki,ki->k", in_n, chain.bodies["upper_arm"].axis(3))


def strength_summary(chain: ChainState, series: pd.DataFrame, warnings: list[str]) -> dict[str, Any]:
    """``torque_limit_violations``: every checked joint movement's peak torque ratio (6.2.5)."""
    values, rates, _ = chain.inputs
    angles = {name: values[:, i] for name, i in INDEX.items()}
    speeds = {name: rates[:, i] for name, i in INDEX.items()}
    entries, notes = strength_check(series["time_s"].to_numpy(), angles, speeds, series)
    warnings.extend(notes)
    exceeded = [f"{e['joint']} {e['movement']}" for e in entries if e["exceeds"]]
    return {"torque_limit_violations": entries, "torque_limits_exceeded": exceeded}


def _no_ball_series(setup: Setup, chain: ChainState, racket: pd.DataFrame, upper: pd.DataFrame,
                    fore: pd.DataFrame, method: str) -> pd.DataFrame:
    loads = joint_loads(chain, external=external_loads(setup, chain, racket, upper, fore), method=method)
    columns = {"time_s": racket["time_s"].to_numpy()} | {name: loads[name].to_numpy() for name in loads.columns}
    columns |= {c: racket[c].to_numpy() for c in ("grip_hypothenar_force_n", "grip_thenar_force_n")}
    return pd.DataFrame(columns)


IMPACT_MEASURES = {  # summary key -> (no-ball series column, how its peak is taken)
    "mijf_n": ("elbow_force_n", "max"),
    "mfet_nm": ("elbow_torque_flexion_nm", "signed"),
    "mpst_nm": ("elbow_torque_supination_nm", "signed"),
    "peak_grip_hypothenar_n": ("grip_hypothenar_force_n", "max"),
    "peak_grip_thenar_n": ("grip_thenar_force_n", "max"),
    "mean_grip_hypothenar_n": ("grip_hypothenar_force_n", "mean"),
    "mean_grip_thenar_n": ("grip_thenar_force_n", "mean"),
}


def impact_separation(summary: dict[str, Any], no_ball: pd.DataFrame) -> dict[str, float]:
    """The swing's own peaks (``no_ball_*``: the same run without the ball) and what the impact adds
    (``impact_increment_*``: the with-ball value minus the no-ball one). For the signed peaks (MFET,
    MPST) ``impact_increment_magnitude_*`` also compares magnitudes, since the two peaks can have
    opposite signs."""
    out = {}
    for key, (column, kind) in IMPACT_MEASURES.items():
        values = no_ball[column].to_numpy()
        peak = {"max": lambda v: float(v.max()), "signed": _signed_peak,
                "mean": lambda v: time_average(no_ball["time_s"].to_numpy(), v)}[kind](values)
        out[f"no_ball_{key}"] = peak
        out[f"impact_increment_{key}"] = summary[key] - peak
        if kind == "signed":
            out[f"impact_increment_magnitude_{key}"] = abs(summary[key]) - abs(peak)
    return out


def time_average(time_s: np.ndarray, values: np.ndarray) -> float:
    """Mean over the run's window (trapezoids), as Table 6.13's "average" over 0-50 ms."""
    time_s, values = np.asarray(time_s, dtype=float), np.asarray(values, dtype=float)
    if len(time_s) < 2:
        return float(values.mean())
    area = float(np.sum(0.5 * (values[1:] + values[:-1]) * np.diff(time_s)))
    return area / float(time_s[-1] - time_s[0])


def _signed_peak(values: np.ndarray) -> float:
    """The sample of largest magnitude, with its sign (the thesis reports MFET as -75.2 N m)."""
    return float(values[int(np.argmax(np.abs(values)))])


def _peak_twist(setup: Setup, series: pd.DataFrame) -> float:
    """Largest moment of the racket on the hand about the handle's axis (the grip cylinder's)."""
    axis = _grip_rotation(setup.trial)[:, 2]
    moment = series[[f"hand_reaction_moment_{a}_nm" for a in "xyz"]].to_numpy()
    return float(np.abs(moment @ axis).max())


def loading_summary(setup: Setup, series: pd.DataFrame, racket_out: dict) -> dict[str, Any]:
    summary = {
        "trial": setup.trial.number, "reconstructed": setup.trial.reconstructed, "racket": setup.racket.name,
        "point": f"{setup.point[0]},{setup.point[1]}",
        "mfet_nm": _signed_peak(series["elbow_torque_flexion_nm"].to_numpy()),
        "mpst_nm": _signed_peak(series["elbow_torque_supination_nm"].to_numpy()),
        "mijf_n": float(series["elbow_force_n"].max()),
        "mfet_humeral_nm": _signed_peak(series["elbow_torque_humeral_flexion_nm"].to_numpy()),
        "mwmf_n": _signed_peak(series["forearm_wobbling_proximal_spring_n"].to_numpy()),
        "peak_wrist_force_n": float(series["wrist_force_n"].max()),
    }
    # The impact phase alone (the thesis's peaks come some 7 ms after impact, 6.2.5): later
    # peaks belong to the follow-through of the (reconstructed) arm motion.
    early = series["time_s"].to_numpy() <= IMPACT_WINDOW_S + 1e-12
    summary.update({
        "mfet_first_15ms_nm": _signed_peak(series["elbow_torque_flexion_nm"].to_numpy()[early]),
        "mpst_first_15ms_nm": _signed_peak(series["elbow_torque_supination_nm"].to_numpy()[early]),
        "mijf_first_15ms_n": float(series["elbow_force_n"].to_numpy()[early].max()),
    })
    warnings = []
    if racket_out:
        v = racket_out["ball_velocity_out"]
        contact = racket_out["contact_time_s"]
        if contact is None:
            warnings.append("the ball was still on the strings at the end of the window: no contact time or "
                            "outbound velocity (lengthen --end-ms)")
        summary.update({
            "contact_time_ms": contact * 1e3 if contact is not None else None,
            "ball_speed_out_m_s": float(np.linalg.norm(v)) if v is not None else None,
            "ball_velocity_out_m_s": v.tolist() if v is not None else None,
            "peak_grip_hypothenar_n": float(series["grip_hypothenar_force_n"].max()),
            "peak_grip_thenar_n": float(series["grip_thenar_force_n"].max()),
            "mean_grip_hypothenar_n": time_average(series["time_s"], series["grip_hypothenar_force_n"]),
            "mean_grip_thenar_n": time_average(series["time_s"], series["grip_thenar_force_n"]),
            "peak_ball_force_n": float(series[f"ball_force_{setup.point[0]}_{setup.point[1]}_n"].max()),
            "inbound_normal_speed_m_s": racket_out["inbound_normal_speed_m_s"],
            "peak_handle_twist_moment_nm": _peak_twist(setup, series),
        })
    else:
        warnings.append("options.racket = false: no racket, so no contact time, ball speed or grip forces")
        summary.update({"contact_time_ms": None, "ball_speed_out_m_s": None,
                        "peak_grip_hypothenar_n": 0.0, "peak_grip_thenar_n": 0.0,
                        "mean_grip_hypothenar_n": 0.0, "mean_grip_thenar_n": 0.0})
    summary["warnings"] = warnings
    return summary


SIGN_CONVENTIONS = ("chain", "thesis")
# Summary keys of the pronation-supination torque: positive supination in the chain's sense,
# positive pronation in section 3.4.2's (docs/motion.md, "Sign conventions").
PRONATION_SUPINATION_KEYS = ("mpst_nm", "mpst_first_15ms_nm", "no_ball_mpst_nm", "impact_increment_mpst_nm",
                             "mpst_range_nm")


def in_sign_convention(summary: dict[str, Any], convention: str) -> dict[str, Any]:
    """The summary with its signed torques in ``convention``: ``chain`` (as computed; supination
    positive) or ``thesis`` (3.4.2: pronation positive, the sense in which the thesis's MPST values
    are negative). Flexion is positive in both, so MFET keeps its sign."""
    if convention not in SIGN_CONVENTIONS:
        raise InputError("--signs", f"unknown sign convention {convention!r}", "choose chain or thesis")
    out = dict(summary)
    out["sign_convention"] = ("chain: supination positive (the listing's TORC1)" if convention == "chain" else
                              "thesis: pronation positive (section 3.4.2); flexion positive in both")
    if convention == "thesis":
        for key in PRONATION_SUPINATION_KEYS:
            if isinstance(out.get(key), list):
                out[key] = sorted(-v for v in out[key])
            elif isinstance(out.get(key), int | float):
                out[key] = -out[key]
    return out


def simulate_trial(trial: int | Trial, **kwargs) -> BackhandResult:
    """Prepare and run one trial; keyword arguments as :func:`prepare`."""
    return simulate(prepare(trial, **kwargs))
