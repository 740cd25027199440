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
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from backhand import __version__
from backhand.components.stringbed import GEOMETRY, LISTING_PARTICLE, POINTS, friction_region, layout, parse_point
from backhand.errors import InputError
from backhand.mechanics.model import LINEAR_DOWN, QUINTIC_DOWN, InputPlan, Ramp
from backhand.models.backhand import model
from backhand.motion import rotations
from backhand.motion.chain import ChainParameters, ChainState, chain_state_from_motion
from backhand.motion.external import Couple, ExternalLoads, PointForce
from backhand.motion.loads import joint_loads
from backhand.motion.trials import Trial, load_trial
from backhand.parameters import Spec
from backhand.parameters.ball import contact_coefficients, friction_parameters, load_ball
from backhand.parameters.racket import RACKET_SCHEMA, friction_coefficient, load_racket, racket_parameters

GRAVITY = 9.81
IMPACT_WINDOW_S = 0.015  # s: "the greatest difference ... occurred in the first 15 ms" (6.4.3)
INPUT_DT = 5e-5  # s: grid of the tabulated arm motion (linear interpolation inside the integrator)

# Grip geometry of the listing (L10, L11, L12, L14, L9H0..L20T0) and the head accelerometer (L34).
LISTING_GRIP = {"radius_m": 0.025, "hypothenar_offset_2_m": 0.0, "hypothenar_offset_3_m": -0.03,
                "half_eminence_spacing_m": 0.03, "natural_length_m": 0.025}
ACCELEROMETER_FROM_PIN_M = 0.052

# Wobbling masses: listing INPUT (MWB, IWB1..3, L5; MWC, IWC1..3, L8) and Table 4.3 springs.
WOBBLING_DEFAULTS = {
    "upper_arm": {"mass_kg": 1.755, "inertia_1_kgm2": 0.0025, "inertia_2_kgm2": 0.014, "inertia_3_kgm2": 0.014,
                  "com_from_proximal_m": 0.121, "stiffness_n_m3": 2.0e7, "damping_ns_m": 95.0},
    "forearm": {"mass_kg": 1.237, "inertia_1_kgm2": 0.0008, "inertia_2_kgm2": 0.008, "inertia_3_kgm2": 0.008,
                "com_from_proximal_m": 0.118, "stiffness_n_m3": 3.0e7, "damping_ns_m": 120.0},
}
WOBBLING_KEYS = tuple(WOBBLING_DEFAULTS["forearm"])
LISTING_WOBBLING_SPRINGS = {"upper_arm": (0.5e8, 35.0), "forearm": (3.0e8, 60.0)}

OPTIONS = {  # path: (default, spec)
    "options.ball_force_ramp_s": (1.0e-4, Spec("positive", "s")),
    "options.grip_ramp_s": (0.01, Spec("positive", "s")),
    "options.grip_torque_ramp": ("linear", Spec("choice", choices=("linear", "quintic"))),
    "options.forearm_tissue_anchor": ("upper_arm", Spec("choice", choices=("upper_arm", "forearm"))),
    "options.contact_couple_on_head": (False, Spec("bool")),
    "options.wobbling_springs": ("table-4.3", Spec("choice", choices=("table-4.3", "listing"))),
    "options.joint_load_method": ("kane", Spec("choice", choices=("kane", "newton-euler"))),
    "options.body": ("listing", Spec("choice", choices=("listing", "subject"))),
    "options.racket": (True, Spec("bool")),
    "options.ball": (True, Spec("bool")),
    "options.gravity": (True, Spec("bool")),
    "grip.damping_as_printed": (False, Spec("bool")),
}


@dataclass
class BackhandResult:
    """Time series (one row per sample, units in the column names) and the loading summary."""

    trial: int
    series: pd.DataFrame
    summary: dict[str, Any]
    parameters: dict[str, Any]
    timings: dict[str, float] = field(default_factory=dict)


def _grid(end_s: float) -> np.ndarray:
    return np.arange(0.0, end_s + 5 * INPUT_DT, INPUT_DT)


def base_inputs(body, origin, gravity_m_s2: float = GRAVITY) -> dict[str, np.ndarray]:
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
    """Everything a run needs, resolved and validated."""

    trial: Trial
    point: tuple[int, int]
    racket: Any
    ball: Any
    chain: ChainParameters
    grip: dict[str, float]
    wobbling: dict[str, dict[str, float]]
    options: dict[str, Any]
    end_s: float
    sample_s: float
    rtol: float
    atol: float


def prepare(trial: int | Trial, *, racket: str | None = None, point: str | tuple | None = None,
            overrides: dict[str, Any] | None = None, end_ms: float = 50.0, sample_ms: float = 0.5,
            rtol: float = 1e-7, atol: float = 1e-8) -> Setup:
    """Resolve a trial, its racket and every parameter override into a :class:`Setup`."""
    trial = trial if isinstance(trial, Trial) else load_trial(trial)
    if not (math.isfinite(end_ms) and 0 < end_ms <= 100):
        raise InputError("--end-ms", f"{end_ms:g} ms is outside the simulated window", "give 0 < end <= 100 ms")
    if not (math.isfinite(sample_ms) and 0 < sample_ms <= 5):
        raise InputError("--sample-ms", f"{sample_ms:g} ms is not a sampling interval", "give 0 < dt <= 5 ms")
    overrides = dict(overrides or {})
    racket_overrides = {k: overrides.pop(k) for k in list(overrides) if k.startswith("racket.")}
    racket_preset = load_racket(racket or trial.racket, racket_overrides)
    if isinstance(point, tuple):
        impact = point
    else:
        impact = parse_point(point or trial.impact_point)
    g = trial.grip
    grip = dict(LISTING_GRIP)
    grip.update({
        "hypothenar_stiffness_n_m": g.hypothenar_stiffness_n_m, "thenar_stiffness_n_m": g.thenar_stiffness_n_m,
        "hypothenar_damping_ns_m2": g.hypothenar_damping_ns_m2, "thenar_damping_ns_m2": g.thenar_damping_ns_m2,
        "hypothenar_preload_n": g.hypothenar_preload_n, "thenar_preload_n": g.thenar_preload_n,
        "torsion_stiffness_nm_rad": g.handle_torsion_stiffness_nm_rad,
        "torsion_damping_nms_rad": g.handle_torsion_damping_nms_rad2,
    })
    wobbling = {segment: dict(values) for segment, values in WOBBLING_DEFAULTS.items()}
    options = {path: default for path, (default, _) in OPTIONS.items()}
    for path, value in overrides.items():
        head, _, rest = path.partition(".")
        if path in OPTIONS:
            options[path] = OPTIONS[path][1].check(path, value)
        elif head == "grip" and rest in grip:
            grip[rest] = Spec("real" if rest.endswith("offset_2_m") or rest.endswith("offset_3_m") else
                              "nonnegative").check(path, value)
        elif head == "wobbling" and rest.partition(".")[0] in wobbling and rest.partition(".")[2] in WOBBLING_KEYS:
            segment, _, name = rest.partition(".")
            wobbling[segment][name] = Spec("positive").check(path, value)
        else:
            known = sorted([*OPTIONS, *(f"grip.{k}" for k in grip),
                            *(f"wobbling.{s}.{k}" for s in wobbling for k in wobbling[s])])
            raise InputError(path, "not a parameter of the backhand simulation",
                             f"racket.* paths as in the racket preset ({len(RACKET_SCHEMA.specs)} of them), or one of "
                             f"{', '.join(known[:6])}, ...")
    if options["options.wobbling_springs"] == "listing":
        for segment, (k, c) in LISTING_WOBBLING_SPRINGS.items():
            wobbling[segment].update(stiffness_n_m3=k, damping_ns_m=c)
    gravity = -GRAVITY if options["options.gravity"] else 0.0
    if options["options.body"] == "subject":
        chain, tissue = subject_body(gravity)
        for segment, values in tissue.items():
            wobbling[segment].update(values)
    else:
        chain = ChainParameters(gravity_m_s2=gravity)
    return Setup(trial, impact, racket_preset, load_ball(), chain, grip, wobbling, options,
                 end_ms * 1e-3, sample_ms * 1e-3, rtol, atol)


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
    chain = ChainParameters(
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
    return GRAVITY if setup.options["options.gravity"] else 0.0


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
    lateral, along = layout({n: r[f"stringbed.geometry.{n}"] for n in GEOMETRY})[LISTING_PARTICLE[setup.point]]
    pin = r["frame.pin_from_butt_m"] - r["frame.handle_point_from_butt_m"]
    node = handle + grip_axes @ np.array([lateral, 0.0, pin + along])
    return handle, node


def racket_parameter_values(setup: Setup, normal_speed: float, face: float) -> dict[str, float]:
    k, c = contact_coefficients(setup.ball, normal_speed)
    values = racket_parameters(setup.racket)
    values["racket.frame.accelerometer_from_pin_m"] = ACCELEROMETER_FROM_PIN_M
    values.update({"ball.mass_kg": setup.ball["mass_kg"], "ball.contact_stiffness_n_m": k,
                   "ball.contact_damping_ns_m": c, "ball.in_contact": 1.0, "ball.face": face,
                   **friction_parameters(setup.ball),
                   "ball.contact_couple_on_head": float(setup.options["options.contact_couple_on_head"])})
    for r, col in POINTS:
        values[f"ball.target.{r}_{col}"] = float((r, col) == setup.point)
        values[f"ball.friction_mu.{r}_{col}"] = friction_coefficient(setup.racket, friction_region((r, col)))
    angles = setup.trial.racket_in_hand_orientation_rad
    values.update({f"grip.{k}": v for k, v in setup.grip.items()})
    values.update({"grip.frame_angle_3_rad": angles[0], "grip.frame_angle_2_rad": angles[1],
                   "grip.frame_angle_1_rad": angles[2], "grip.handle_twist_rest_rad": angles[0],
                   "grip.damping_as_printed": float(setup.options["grip.damping_as_printed"])})
    for eminence in ("hypothenar", "thenar"):
        for i in (1, 2, 3):
            values[f"grip.{eminence}_initial_force_{i}_n"] = 0.0
    values["grip.torsion_initial_nm"] = 0.0
    return values


INITIAL_FORCES = tuple(f"grip.{e}_initial_force_{i}_n" for e in ("hypothenar", "thenar") for i in (1, 2, 3)) + (
    "grip.torsion_initial_nm",)
HANDLE_COORDINATES = ("racket.handle_x", "racket.handle_y", "racket.handle_z", "racket.handle_angle_3",
                      "racket.handle_angle_2", "racket.handle_angle_1")


def solve_initial_grip_forces(m, values: dict, y0: np.ndarray, plan: InputPlan) -> dict[str, float]:
    """The ramped initial grip forces and torque (the listing's R9H0..R19T0, TORE30) that give the
    handle no acceleration relative to the hand at impact: the racket then starts with the hand's
    own acceleration field, as the reconstructed trials assume. Least-norm, since the two axial
    forces act along one line."""
    rows = [m.n + m.coordinates.index(c) for c in HANDLE_COORDINATES]
    p = m.parameter_vector(values)
    base = m.derivative(p, y0, plan)[rows]
    columns = []
    for name in INITIAL_FORCES:
        probe = dict(values)
        probe[name] = 1.0
        columns.append(m.derivative(m.parameter_vector(probe), y0, plan)[rows] - base)
    solution, *_ = np.linalg.lstsq(np.array(columns).T, -base, rcond=None)
    return dict(zip(INITIAL_FORCES, solution.tolist(), strict=True))


@dataclass
class RacketProblem:
    """The racket group ready to integrate: model, parameters, initial state, inputs."""

    model: Any
    values: dict[str, float]
    y0: np.ndarray
    plan: InputPlan
    event: str
    inbound_normal_speed_m_s: float


def racket_problem(setup: Setup, chain: ChainState) -> RacketProblem:
    m = model("backhand-racket")
    hand = chain.bodies["hand"]
    hand_com = chain.points["hand_com"]
    plan = InputPlan(columns=base_inputs(hand, hand_com, _gravity(setup)), grid_t0=0.0, grid_dt=INPUT_DT)
    ramp = setup.options
    plan.ramps = {
        "ramp.ball_force": Ramp(0.0, ramp["options.ball_force_ramp_s"]),
        "ramp.grip_initial": Ramp(0.0, ramp["options.grip_ramp_s"], QUINTIC_DOWN),
        "ramp.grip_torque": Ramp(0.0, ramp["options.grip_ramp_s"],
                                 LINEAR_DOWN if ramp["options.grip_torque_ramp"] == "linear" else QUINTIC_DOWN),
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
    y0 = m.state(q0, {"ball.x": ball_velocity[0], "ball.y": ball_velocity[1], "ball.z": ball_velocity[2]})
    if not setup.options["options.ball"]:
        values["ball.in_contact"] = 0.0
    values.update(solve_initial_grip_forces(m, values, y0, plan))
    return RacketProblem(m, values, y0, plan, f"ball_leaves_{setup.point[0]}_{setup.point[1]}", abs(approach))


def run_racket(setup: Setup, chain: ChainState) -> dict[str, Any]:
    problem = racket_problem(setup, chain)
    m, values, y0, plan, event = problem.model, problem.values, problem.y0, problem.plan, problem.event
    p = m.parameter_vector(values)
    kwargs = dict(rtol=setup.rtol, atol=setup.atol, sample_dt=setup.sample_s, sample_origin=0.0, h_max=2e-4)
    contact = m.run(p, y0, setup.end_s, plan, events=(event,) if setup.options["options.ball"] else (), **kwargs)
    runs = [(contact, p)]
    if contact.event == event and contact.t < setup.end_s:
        p_free = p.copy()
        p_free[m.parameters.index("ball.in_contact")] = 0.0
        flight = m.run(p_free, contact.y, setup.end_s, plan, t0=contact.t, **kwargs)
        runs.append((flight, p_free))
    frames = []
    for i, (run, params) in enumerate(runs):
        frame = m.output_frame(run.times, run.states, params, plan)
        frames.append(frame.iloc[1:] if i > 0 else frame)  # the flight starts on the contact's last state
    series = pd.concat(frames, ignore_index=True)
    on_grid = np.isclose(np.round(series["time_s"] / setup.sample_s) * setup.sample_s, series["time_s"], atol=1e-12)
    contact_time = contact.t if contact.event == event else math.nan
    separation = _global_ball_velocity(contact.y, m, chain, contact.t) if contact.event == event else None
    return {"series": series[on_grid].reset_index(drop=True), "contact_time_s": contact_time,
            "ball_velocity_out": separation, "values": values,
            "inbound_normal_speed_m_s": problem.inbound_normal_speed_m_s,
            "n_rhs": sum(r.n_rhs for r, _ in runs)}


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

def run_wobbling(setup: Setup, chain: ChainState, segment: str) -> pd.DataFrame:
    m = model("backhand-wobbling-mass")
    body = chain.bodies[segment]
    origin = body.origin
    length = {"upper_arm": setup.chain.upper_arm_length_m, "forearm": setup.chain.forearm_length_m}[segment]
    plan = InputPlan(columns=base_inputs(body, origin, _gravity(setup)), grid_t0=0.0, grid_dt=INPUT_DT)
    values = {f"wobbling.{k}": v for k, v in setup.wobbling[segment].items()} | {"wobbling.length_m": length}
    p = m.parameter_vector(values)
    # The listing starts the tissue 10 micrometres off the bone: the spring direction is then defined.
    y0 = m.state({"wobbling.end_x": 1e-5, "wobbling.end_y": 1e-5, "wobbling.end_z": 1e-5})
    run = m.run(p, y0, setup.end_s, plan, rtol=setup.rtol, atol=setup.atol * 1e-3, sample_dt=setup.sample_s,
                sample_origin=0.0)
    return m.output_frame(run.times, run.states, p, plan)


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


def simulate(setup: Setup) -> BackhandResult:
    """Run a prepared setup."""
    timings = {}
    started = time.perf_counter()
    grid = _grid(setup.end_s)
    chain_fine = chain_state_from_motion(setup.trial.motion, grid, setup.chain)
    samples = np.round(np.arange(0.0, setup.end_s + 1e-12, setup.sample_s), 12)
    chain = chain_state_from_motion(setup.trial.motion, samples, setup.chain)
    timings["kinematics_s"] = time.perf_counter() - started

    racket = None
    racket_out = {}
    if setup.options["options.racket"]:
        started = time.perf_counter()
        racket_out = run_racket(setup, chain_fine)
        racket = racket_out["series"]
        timings["racket_s"] = time.perf_counter() - started
        if len(racket) != len(samples):
            raise RuntimeError("racket samples do not match the output grid")
    started = time.perf_counter()
    upper = run_wobbling(setup, chain_fine, "upper_arm")
    fore = run_wobbling(setup, chain_fine, "forearm")
    timings["wobbling_s"] = time.perf_counter() - started
    started = time.perf_counter()
    loads = joint_loads(chain, external=external_loads(setup, chain, racket, upper, fore),
                        method=setup.options["options.joint_load_method"])
    timings["joint_loads_s"] = time.perf_counter() - started

    columns = {"time_s": samples}
    columns.update({name: loads[name].to_numpy() for name in loads.columns})
    for segment, frame in (("upper_arm", upper), ("forearm", fore)):
        columns.update({f"{segment}_{c}": frame[c].to_numpy() for c in frame.columns if c.startswith("wobbling_")})
    if racket is not None:
        columns.update({c: racket[c].to_numpy() for c in racket.columns if c != "time_s"})
    series = pd.DataFrame(columns)
    summary = loading_summary(setup, series, racket_out)
    parameters = {"trial": setup.trial.number, "reconstructed": setup.trial.reconstructed,
                  "racket": setup.racket.name, "point": list(setup.point), "end_ms": setup.end_s * 1e3,
                  "sample_ms": setup.sample_s * 1e3, "rtol": setup.rtol, "atol": setup.atol,
                  "options": setup.options, "grip": setup.grip, "wobbling": setup.wobbling,
                  "backhand_version": __version__}
    if racket_out:
        parameters["initial_grip_forces"] = {k: racket_out["values"][k] for k in INITIAL_FORCES}
    return BackhandResult(setup.trial.number, series, summary, parameters, timings)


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
    if racket_out:
        v = racket_out["ball_velocity_out"]
        summary.update({
            "contact_time_ms": racket_out["contact_time_s"] * 1e3,
            "ball_speed_out_m_s": float(np.linalg.norm(v)) if v is not None else math.nan,
            "ball_velocity_out_m_s": v.tolist() if v is not None else None,
            "peak_grip_hypothenar_n": float(series["grip_hypothenar_force_n"].max()),
            "peak_grip_thenar_n": float(series["grip_thenar_force_n"].max()),
            "peak_ball_force_n": float(series[f"ball_force_{setup.point[0]}_{setup.point[1]}_n"].max()),
            "inbound_normal_speed_m_s": racket_out["inbound_normal_speed_m_s"],
            "peak_handle_twist_moment_nm": _peak_twist(setup, series),
        })
    else:
        summary.update({"contact_time_ms": math.nan, "ball_speed_out_m_s": math.nan,
                        "peak_grip_hypothenar_n": 0.0, "peak_grip_thenar_n": 0.0})
    return summary


def simulate_trial(trial: int | Trial, **kwargs) -> BackhandResult:
    """Prepare and run one trial; keyword arguments as :func:`prepare`."""
    return simulate(prepare(trial, **kwargs))
