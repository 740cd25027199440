"""The torque-driven distal arm (``options.arm = "torque-driven"``; docs/arm.md).

From impact on, the forearm's long-axis rotation and the wrist (``options.torque_driven_joints``)
answer the ball instead of following the trial: the distal arm, its soft tissue and the racket
group are integrated together (``backhand.models.backhand.distal_arm``) on the forearm's
prescribed base. Each free joint is driven by the subject's torque generators times activations:

1. at impact the activations give the joint torques that make the joints follow the trial's
   motion (inverse dynamics of this same model), with the antagonist at the preparation's
   co-contraction (``backhand.simulation.preparation``: ``options.co_contraction`` once risen);
2. that torque is held for ``options.reaction_ms`` (no reflex or voluntary torque inside the
   window), the co-contraction following its preparation;
3. after it, ``options.after_reaction``: ``held`` keeps them, ``swing-plan`` takes them over
   ``options.activation_rise_ms`` (quintic) to the swing's plan, the activations that make the
   joints follow the trial's motion without the ball.

With the ball removed and the plan from the first instant (reaction 0), the arm follows the trial's
motion: the check that the inverse and forward dynamics are one model.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from backhand.components.arm import JOINTS, ArmJoint
from backhand.components.torque_generator import NINE
from backhand.errors import InputError
from backhand.mechanics.model import Columns, InputPlan
from backhand.mechanics.problem import Problem, Settings, solve
from backhand.models import rigs
from backhand.models.backhand import distal_arm_key, formulation_key, model
from backhand.motion import rotations
from backhand.motion.chain import BodyKinematics, ChainParameters, ChainState, chain_state
from backhand.motion.columns import ELBOW, INDEX
from backhand.player.strength import load_strength
from backhand.presets.run_defaults import defaults
from backhand.simulation import preparation
from backhand.simulation.preparation import quintic_up
from backhand.simulation.racket_group import global_ball_velocity, racket_problem
from backhand.simulation.setup import INPUT_DT, Setup, gravity_magnitude, prescribed_base
from backhand.simulation.wobbling import wobbling_problem

ARM_PARAMETERS = ("lower_limit_rad", "upper_limit_rad", "passive_stiffness_nm", "passive_exponent_per_rad",
                  "damping_nms_rad", "short_range_stiffness_per_rad", "short_range_limit_rad")
# per free joint, ``arm.<joint>.<name>`` of the parameter set


def free_joints(setup: Setup) -> tuple[str, ...]:
    """The torque-driven joints, checked against what the run can support."""
    joints = tuple(setup.parameters["options.torque_driven_joints"])
    if not setup.options["options.racket"]:
        raise InputError("options.arm", "the torque-driven arm answers the racket's loads; this run has no racket",
                         "set options.racket=true or options.arm=angle-driven")
    return joints


def forearm_base(chain: ChainState) -> BodyKinematics:
    """The forearm before its long-axis rotation (the elbow's first two angles on the upper arm),
    from the elbow: the distal arm's prescribed base."""
    q, qd, qdd = chain.inputs
    zero = np.zeros((len(chain), 1))
    upper = chain.bodies["upper_arm"]
    angles, rates, accelerations = (np.hstack([a[:, ELBOW][:, :2], zero]) for a in (q, qd, qdd))
    r, w, a = rotations.compose(upper.rotation, upper.angular_velocity, upper.angular_acceleration, angles, rates,
                                accelerations)
    return BodyKinematics(r, w, a, chain.points["elbow"])


def strength_values(joints: tuple[ArmJoint, ...], preset: str | None = None) -> dict[str, float]:
    """The generator parameters of the subject's strength preset (default: the thesis subject's),
    as model parameters."""
    strength = load_strength(preset)
    values = {}
    for joint in joints:
        for movement in joint.generators():
            p = strength[joint.strength_joint][movement]
            prefix = f"strength.{joint.strength_joint}.{movement}"
            values.update({f"{prefix}.{name}": getattr(p, name) for name in NINE})
            values[f"{prefix}.eccentric_slope_ratio"] = p.k
    return values


def activation_names(joints: tuple[ArmJoint, ...]) -> list[str]:
    return [f"activation.{j.angle}.{m}" for j in joints for m in j.generators()]


@dataclass
class DistalProblem:
    """The distal arm's problem and what its runs need."""

    problem: Problem
    joints: tuple[ArmJoint, ...]
    event: str
    inbound_normal_speed_m_s: float
    time: np.ndarray  # the input grid
    columns: dict[str, np.ndarray] = field(repr=False)  # its input columns (activations included)


def distal_problem(setup: Setup, chain: ChainState) -> DistalProblem:
    """The distal arm with the racket group, starting as the trial at impact, activations zero."""
    free = free_joints(setup)
    joints = tuple(j for j in JOINTS if j.angle in free)
    m = model(formulation_key(distal_arm_key(free), setup.options["options.formulation"]))
    racket = racket_problem(setup, chain)  # the same racket start, grip forces and phases
    racket_m = racket.problem.model
    values = dict(zip(racket_m.parameters, racket.problem.parameters.tolist(), strict=True))
    values.update({f"chain.{name}": getattr(setup.chain, name) for name in setup.chain.__dataclass_fields__
                   if f"chain.{name}" in m.parameter_index})
    values.update({f"arm.{j.angle}.{name}": setup.parameters[f"arm.{j.angle}.{name}"] for j in joints
                   for name in ARM_PARAMETERS})
    if not setup.parameters["options.short_range_stiffness"]:
        values.update({f"arm.{j.angle}.short_range_stiffness_per_rad": 0.0 for j in joints})
    values.update({f"arm.{j.angle}.applied_torque_nm": 0.0 for j in joints})
    values.update(strength_values(joints, setup.strength))
    tissue = wobbling_problem(setup, chain, "forearm")
    values.update(dict(zip(tissue.model.parameters, tissue.parameters.tolist(), strict=True)))

    q, qd, qdd = chain.inputs
    columns = prescribed_base(chain, "forearm_base", gravity_magnitude(setup),
                              lambda: (forearm_base(chain), chain.points["elbow"]))
    for joint in JOINTS:
        if joint.angle not in free:
            i = INDEX[joint.angle]
            columns |= {f"chain.{joint.angle}": q[:, i], f"chain.{joint.angle}_rate": qd[:, i],
                        f"chain.{joint.angle}_acceleration": qdd[:, i]}
    columns |= {name: np.zeros(len(chain)) for name in activation_names(joints)}
    # The swing's planned angles, from which the muscles' short-range stretch is counted.
    columns |= {f"arm.{j.angle}.planned_rad": q[:, INDEX[j.angle]] for j in joints}
    plan = InputPlan(ramps=dict(racket.problem.inputs.ramps), columns=columns, grid_t0=0.0, grid_dt=INPUT_DT)

    # The racket and the tissue start as they would on the prescribed arm; the free joints as the trial.
    start, speeds = {}, {}
    for group in (racket.problem, tissue):
        n, names = group.model.n, group.model.coordinates
        start |= dict(zip(names, group.initial_state[:n], strict=True))
        speeds |= dict(zip(names, group.initial_state[n:], strict=True))
    for joint in joints:
        start[f"arm.{joint.angle}"] = q[0, INDEX[joint.angle]]
        speeds[f"arm.{joint.angle}"] = qd[0, INDEX[joint.angle]]
    problem = Problem(m, m.parameter_vector(values), m.state(start, speeds), plan, setup.end_s,
                      phases=racket.problem.phases, settings=racket.problem.settings)
    return DistalProblem(problem, joints, racket.event, racket.inbound_normal_speed_m_s, chain.time, columns)


# -- activations ----------------------------------------------------------------------------------

def required_torques(problem: Problem, joints: tuple[ArmJoint, ...], states: np.ndarray, times: np.ndarray,
                     accelerations: np.ndarray) -> np.ndarray:
    """Inverse dynamics of the distal model: the torque beyond passive and damping (the active
    torque, chain sense) each free joint needs for the given accelerations, at each state.
    The accelerations are linear in the torques, so one probe per joint gives the map."""
    m = problem.model
    rows = [m.n + m.coordinates.index(f"arm.{j.angle}") for j in joints]
    names = [f"arm.{j.angle}.applied_torque_nm" for j in joints]
    probes = np.array([problem.parameters] + [problem.with_parameters({name: 1.0}).parameters for name in names])
    n_probes = len(probes)
    # every state with every probe, in one call: point k * n_probes + j is state k with probe j
    derivatives = m.derivatives(np.tile(probes, (len(times), 1)), np.repeat(states, n_probes, axis=0),
                                problem.packed_inputs, np.repeat(times, n_probes))
    accel = derivatives[:, rows].reshape(len(times), n_probes, len(joints))
    base = accel[:, 0, :]
    gain = np.transpose(accel[:, 1:, :] - base[:, None, :], (0, 2, 1))  # (k, accelerations, torques)
    return np.linalg.solve(gain, (accelerations - base)[..., None])[..., 0]


def generator_torques(problem: Problem, joints: tuple[ArmJoint, ...], states: np.ndarray,
                      times: np.ndarray) -> dict[str, np.ndarray]:
    """Each generator's torque at full activation at the given states (the model's own outputs)."""
    m = problem.model
    values = m.output_values(times, states, problem.parameters, problem.packed_inputs)
    return {f"{j.angle}.{mv}": values[:, m.outputs.index(f"arm_{j.angle}_max_{mv}_torque_nm")] for j in joints
            for mv in j.generators()}


def activations_for(joint: ArmJoint, torque: np.ndarray, generators: dict[str, np.ndarray], co_contraction,
                    warnings: list[str] | None = None) -> dict[str, np.ndarray]:
    """Activations of a joint's two generators that give ``torque`` (active, chain sense), with the
    one opposing it at ``co_contraction``. An activation the subject cannot reach is held at 1
    (and said in ``warnings``)."""
    positive, negative = (generators[f"{joint.angle}.{m}"] for m in joint.generators())
    demand = joint.sign * np.asarray(torque, dtype=float)  # in 3.4.2's sense
    with np.errstate(divide="ignore", invalid="ignore"):
        a_pos = np.where(demand >= 0, (demand + co_contraction * negative) / positive, co_contraction)
        a_neg = np.where(demand < 0, (-demand + co_contraction * positive) / negative, co_contraction)
    out = {}
    for movement, a in zip(joint.generators(), (a_pos, a_neg), strict=True):
        a = np.where(np.isfinite(a), a, 1.0)
        if warnings is not None and (a > 1 + 1e-9).any():
            warnings.append(f"torque-driven {joint.angle.replace('_', ' ')}: the trial's motion needs more than the "
                            f"subject's {movement.replace('_', ' ')} strength (activation {float(a.max()):.2f}): "
                            "held at full activation")
        out[f"activation.{joint.angle}.{movement}"] = np.clip(a, 0.0, 1.0)
    return out


def trial_accelerations(chain: ChainState, joints: tuple[ArmJoint, ...], index: np.ndarray) -> np.ndarray:
    _, _, qdd = chain.inputs
    return qdd[index][:, [INDEX[j.angle] for j in joints]]


def activations_at_impact(distal: DistalProblem, chain: ChainState, co_contraction: np.ndarray,
                          warnings: list[str]) -> dict[str, np.ndarray]:
    """The activations, on the input grid, that give the free joints the torques that start them
    with the trial's accelerations, the antagonists at ``co_contraction`` (one value per grid time)."""
    problem, joints = distal.problem, distal.joints
    y0, t0 = problem.initial_state[None, :], np.zeros(1)
    torque = required_torques(problem, joints, y0, t0, trial_accelerations(chain, joints, np.array([0])))
    generators = generator_torques(problem, joints, y0, t0)
    out = {}
    for i, joint in enumerate(joints):
        out |= activations_for(joint, np.full(len(co_contraction), torque[0, i]), generators, co_contraction,
                               warnings)
    return out


def swing_plan(setup: Setup, chain: ChainState, distal: DistalProblem, co_contraction: np.ndarray,
               warnings: list[str]) -> dict[str, np.ndarray]:
    """The activations, on the input grid, that make the joints follow the trial's motion without the
    ball: inverse dynamics of the distal model on the states of the angle-driven racket and
    tissue (which move exactly so when the joints do)."""
    no_ball = replace(setup, parameters=setup.parameters.with_overrides({"options.ball": False}))
    fine = Settings(rtol=setup.rtol, atol=setup.atol, sample_dt=INPUT_DT, sample_origin=0.0, h_max=2e-4)
    racket = solve(replace(racket_problem(no_ball, chain).problem, settings=fine))
    tissue_problem = wobbling_problem(setup, chain, "forearm")
    tissue = solve(replace(tissue_problem, settings=replace(tissue_problem.settings, sample_dt=INPUT_DT)))
    m = distal.problem.model
    n_steps = min(int(racket.on_grid.sum()), int(tissue.on_grid.sum()), len(chain))
    times = chain.time[:n_steps]
    states = np.zeros((n_steps, 2 * m.n))
    q, qd, _ = chain.inputs
    for solution in (racket, tissue):
        sub = solution.problem.model
        grid_states = solution.states[solution.on_grid][:n_steps]
        for i, name in enumerate(sub.coordinates):
            j = m.coordinates.index(name)
            states[:, j], states[:, m.n + j] = grid_states[:, i], grid_states[:, sub.n + i]
    for joint in distal.joints:
        j = m.coordinates.index(f"arm.{joint.angle}")
        states[:, j], states[:, m.n + j] = q[:n_steps, INDEX[joint.angle]], qd[:n_steps, INDEX[joint.angle]]
    problem = distal.problem.with_parameters({"ball.in_contact": 0.0})
    torque = required_torques(problem, distal.joints, states, times,
                              trial_accelerations(chain, distal.joints, np.arange(n_steps)))
    generators = generator_torques(problem, distal.joints, states, times)
    plan = {}
    for i, joint in enumerate(distal.joints):
        plan |= activations_for(joint, torque[:, i], generators, co_contraction[:n_steps], warnings)
    # Past the last state (a grid a step longer than the run), the plan holds its last value.
    return {name: np.concatenate([a, np.full(len(chain) - n_steps, a[-1])]) for name, a in plan.items()}


def activation_columns(setup: Setup, chain: ChainState, distal: DistalProblem, warnings: list[str]
                       ) -> dict[str, np.ndarray]:
    """Every activation on the input grid: from impact the torques that start the trial's
    accelerations, with the antagonists following the preparation's co-contraction; then the law
    after the reaction."""
    t = distal.time
    co = preparation.co_contraction(setup.parameters, t)
    held = activations_at_impact(distal, chain, co, warnings)
    reaction_s = float(setup.parameters["options.reaction_ms"]) * 1e-3
    if setup.parameters["options.after_reaction"] == "held" or reaction_s >= t[-1]:
        return held
    plan = swing_plan(setup, chain, distal, co, warnings)
    rise = quintic_up((t - reaction_s) / (float(setup.parameters["options.activation_rise_ms"]) * 1e-3))
    return {name: held[name] + (plan[name] - held[name]) * rise for name in held}


def fixed_elbow_problem(activations: dict | None = None, q: dict | None = None, u: dict | None = None,
                        changes: dict | None = None, gravity=(0.0, 0.0, -9.81), t_end: float = 0.2,
                        sample_dt=1e-4, planned: dict | None = None) -> Problem:
    """The distal arm alone on a fixed elbow (rig ``arm-fixed-elbow``): the listing's segments, the
    defaults' joint parameters and the subject's strength; constant activations (default zero),
    gravity in base axes, start angles and rates by coordinate name (``arm.<joint>``), the planned
    angles of the short-range stiffness (``arm.<joint>.planned_rad``; default the start angles)."""
    m = rigs.model("arm-fixed-elbow")
    chain = ChainParameters.listing()
    values = {f"chain.{name}": getattr(chain, name) for name in chain.__dataclass_fields__
              if f"chain.{name}" in m.parameter_index}
    values |= {f"arm.{j.angle}.{name}": defaults()[f"arm.{j.angle}.{name}"] for j in JOINTS for name in ARM_PARAMETERS}
    values |= {f"arm.{j.angle}.applied_torque_nm": 0.0 for j in JOINTS} | strength_values(JOINTS)
    values |= changes or {}
    start = {"arm.forearm_supination": -1.5, "arm.wrist_flexion": 0.1, "arm.wrist_ulnar_deviation": 0.2} | (q or {})
    # The planned angles default to the start: the short-range stretch is counted from where it begins.
    planned = {f"arm.{j.angle}.planned_rad": start[f"arm.{j.angle}"] for j in JOINTS} | (planned or {})
    plan = InputPlan(constants={f"gravity.{a}": g for a, g in zip("xyz", gravity, strict=True)}
                     | {name: 0.0 for name in activation_names(JOINTS)} | (activations or {}) | planned)
    return Problem(m, m.parameter_vector(values), m.state(start, u or {}), plan, t_end,
                   settings=Settings(rtol=1e-10, atol=1e-12, sample_dt=sample_dt, h_max=1e-3))


# -- a run ----------------------------------------------------------------------------------------

@dataclass(frozen=True)
class PreparedDistal:
    """A distal run ready to integrate: its problem with the activations, and what its set-up said."""

    distal: DistalProblem
    problem: Problem
    activations: dict[str, np.ndarray]
    warnings: list[str]


def prepare_distal(setup: Setup, chain: ChainState) -> PreparedDistal:
    """The distal problem with its activations on the input grid (:func:`activation_columns`)."""
    warnings: list[str] = []
    distal = distal_problem(setup, chain)
    columns = activation_columns(setup, chain, distal, warnings)
    plan = replace(distal.problem.inputs, columns=distal.columns | columns)
    return PreparedDistal(distal, replace(distal.problem, inputs=plan), columns, warnings)


def run_distal(setup: Setup, chain: ChainState, backend: str = "compiled",
               prepared: PreparedDistal | None = None) -> dict[str, Any]:
    """Integrate the distal arm with the racket group: its outputs on the sample grid (the free
    joints' motion, the racket's, the forearm tissue's, the activations), contact and separation.
    ``prepared``: the run's :func:`prepare_distal`, where it was made beforehand."""
    prepared = prepared or prepare_distal(setup, chain)
    distal, problem, columns, warnings = prepared.distal, prepared.problem, prepared.activations, prepared.warnings
    solution = solve(problem, backend)
    series = solution.output_columns(grid_only=True)
    contact_end = solution.event_time(distal.event)
    separation = None
    if contact_end is not None:
        y = solution.states[int(np.flatnonzero(solution.times == contact_end)[0])]
        m = problem.model
        at_end = {INDEX[j.angle]: (y[m.coordinates.index(f"arm.{j.angle}")], y[m.n + m.coordinates.index(
            f"arm.{j.angle}")]) for j in distal.joints}
        separation = global_ball_velocity(y, m, chain, contact_end, at_end)
    for name, values in columns.items():
        series[name.replace(".", "_")] = np.interp(series["time_s"], distal.time, values)
    return {"series": series, "contact_time_s": contact_end, "ball_velocity_out": separation,
            "solution": solution, "joints": distal.joints,
            "values": dict(zip(problem.model.parameters, problem.parameters.tolist(), strict=True)),
            "inbound_normal_speed_m_s": distal.inbound_normal_speed_m_s, "n_rhs": solution.n_rhs,
            "warnings": warnings}


def run_motion(chain: ChainState, series: Columns, joints: tuple[ArmJoint, ...], samples: np.ndarray,
               prescribed: ChainState | None = None) -> ChainState:
    """The chain at ``samples`` with the free joints' angles, rates and accelerations from the run;
    ``prescribed``: the prescribed chain at ``samples``, whose thorax and upper arm it shares."""
    k = np.rint(samples / INPUT_DT).astype(int)
    out = [a[k] for a in chain.inputs]  # fancy indexing copies
    for joint in joints:
        i = INDEX[joint.angle]
        for array, suffix in zip(out, ("rad", "rate_rad_s", "acceleration_rad_s2"), strict=True):
            array[:, i] = series[f"arm_{joint.angle}_{suffix}"]
    return chain_state(samples, *out, chain.params, upper=prescribed)
