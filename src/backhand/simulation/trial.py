"""The full backhand: one trial from ball impact to ``end_ms`` after it (thesis chapter 3, 6).

Steps, each in a module of its own (``setup``, ``racket_group``, ``wobbling``, ``body_loads``,
``summary``, ``conventions``; the torque-driven arm in ``arm``), run here by :func:`simulate`:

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

import os
import threading
import time
from collections import OrderedDict
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import pandas as pd

from backhand.loads import kane
from backhand.loads.chain_loads import joint_load_columns
from backhand.mechanics.model import Columns, compile_assemblies, results_frame
from backhand.models.backhand import FACTORIES, distal_arm_key, formulation_key
from backhand.motion.chain import ChainParameters, ChainState, chain_state_from_motion
from backhand.motion.columns import INDEX
from backhand.muscles import RunMuscles, prepare_muscles, run_muscles, sharing
from backhand.muscles.paths import COORDINATES as MUSCLE_ANGLES
from backhand.simulation.arm import free_joints, prepare_distal, run_distal, run_motion
from backhand.simulation.body_loads import external_loads, humeral_flexion_torque
from backhand.simulation.conventions import in_sign_convention
from backhand.simulation.preparation import co_contraction
from backhand.simulation.racket_group import (
    HANDLE_COORDINATES,
    INITIAL_FORCES,
    RacketProblem,
    global_ball_velocity,
    handle_from_hand_point,
    racket_initial_pose,
    racket_problem,
    run_racket,
    solve_initial_grip_forces,
)
from backhand.simulation.s_mod_score import racket_kinematics
from backhand.simulation.setup import Setup, grid_rows, prepare, subject_body, time_grid, trial_parameters
from backhand.simulation.summary import (
    arm_summary,
    chain_strength,
    distal_angles,
    impact_separation,
    loading_summary,
    strength_summary,
    time_average,
)
from backhand.simulation.wobbling import run_wobbling, wobbling_problem
from backhand.trials.trial_file import Trial
from backhand.version import __version__

# The steps live in the modules named above; these are the names callers reach through this one.
__all__ = ["BackhandResult", "ChainParameters", "HANDLE_COORDINATES", "INITIAL_FORCES", "RacketProblem", "Setup",
           "global_ball_velocity", "chain_state_from_motion", "handle_from_hand_point", "humeral_flexion_torque",
           "in_sign_convention", "prepare", "racket_initial_pose", "racket_problem", "simulate", "simulate_trial",
           "grid_rows", "solve_initial_grip_forces", "subject_body", "time_average", "time_grid", "trial_parameters",
           "wobbling_problem", "without_ball"]


@dataclass
class BackhandResult:
    """Time series (one row per sample, units in the column names) and the loading summary."""

    trial: int
    series: pd.DataFrame
    summary: dict[str, Any]
    parameters: dict[str, Any]
    timings: dict[str, float] = field(default_factory=dict)
    racket_kinematics: pd.DataFrame | None = None  # the racket relative to the hand, 4.5.2's format


def without_ball(setup: Setup) -> Setup:
    """The same run without the ball: the swing's own loads, the baseline of the impact's."""
    return replace(setup, parameters=setup.parameters.with_overrides({"options.ball": False}))


def load_models(setup: Setup) -> None:
    """Load (and on a first run compile) the models a run of this setup needs, before any thread."""
    formulation = setup.options["options.formulation"]
    # (the racket's model also sets up the distal arm's)
    keys = [formulation_key("backhand-racket", formulation), "backhand-wobbling-mass"]
    if setup.parameters["options.arm"] == "torque-driven":
        keys.insert(0, formulation_key(distal_arm_key(free_joints(setup)), formulation))
    compile_assemblies({key: FACTORIES[key] for key in keys})  # the integrator compiles meanwhile
    kane.joint_load_kernel()  # (compiled once per machine, about half a second)
    if setup.parameters["options.muscles"]:
        sharing.load_compiled()


_CHAINS: OrderedDict[tuple, tuple] = OrderedDict()  # (id(motion), end, sample, params) -> (motion, chains...)
_CHAINS_LOCK = threading.Lock()
KEPT_CHAINS = 8


def prescribed_chain(motion, end_s: float, sample_s: float, params: ChainParameters
                     ) -> tuple[ChainState, ChainState, np.ndarray]:
    """The prescribed arm's kinematics on the input grid (the racket's and tissues' inputs) and on
    the output grid, with the output grid's times. The last few are kept for the next run of the
    same motion object (a sweep's runs over rackets, impacts or tensions share one), read-only
    since they are shared; a motion is any object with ``evaluate``, so it is known by identity."""
    key = (id(motion), end_s, sample_s, params)
    with _CHAINS_LOCK:  # runs on threads (a Dask worker's) share the table
        kept = _CHAINS.get(key)
        if kept is not None and kept[0] is motion:
            _CHAINS.move_to_end(key)
            return kept[1:]
    fine = chain_state_from_motion(motion, time_grid(end_s), params)
    samples = np.round(np.arange(0.0, end_s + 1e-12, sample_s), 12)
    rows = grid_rows(samples)  # the output grid is every few rows of the fine one, as a rule
    out = fine.at(rows, samples) if rows is not None else chain_state_from_motion(motion, samples, params)
    samples.flags.writeable = False
    entry = (motion, fine.read_only(), out.read_only(), samples)  # the motion held: its id stays its own
    with _CHAINS_LOCK:
        _CHAINS[key] = entry
        while len(_CHAINS) > KEPT_CHAINS:
            _CHAINS.popitem(last=False)
    return entry[1:]


_HELPERS = threading.local()  # per calling thread: its racket's thread


def _forget_helpers() -> None:
    global _HELPERS  # a forked child (a sweep's worker process) has none of its parent's threads
    _HELPERS = threading.local()


os.register_at_fork(after_in_child=_forget_helpers)


def racket_thread() -> ThreadPoolExecutor:
    """The calling thread's helper, on which a run's racket integrates, kept for its next run:
    starting a thread took some 0.13 ms of every run, before the racket could start. One per
    calling thread, so that runs on several threads (a Dask worker's) never wait for each other."""
    pool = getattr(_HELPERS, "pool", None)
    if pool is None:
        pool = _HELPERS.pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="backhand-racket")
    return pool


def simulate(setup: Setup, *, no_ball_baseline: bool = True) -> BackhandResult:
    """Run a prepared setup. With ``no_ball_baseline`` (and a ball and racket in the run) the racket
    group is also solved without the ball, beside the run with it, for the ``no_ball_*`` and
    ``impact_increment_*`` keys of the summary (and, with the torque-driven arm, the forced wrist
    flexion, which is measured against the same arm without the ball)."""
    timings = {}
    started = time.perf_counter()
    chain_fine, chain, shared_samples = prescribed_chain(setup.trial.motion, setup.end_s, setup.sample_s, setup.chain)
    samples = shared_samples.copy()  # this run's own, handed on in its results
    timings["kinematics_s"] = time.perf_counter() - started
    with_racket = bool(setup.options["options.racket"])
    baseline = no_ball_baseline and with_racket and bool(setup.options["options.ball"])
    torque_driven = setup.parameters["options.arm"] == "torque-driven"
    run_group, prepare_group = (run_distal, prepare_distal) if torque_driven else (run_racket, racket_problem)

    # The racket group's integration releases the GIL: with the ball it runs on a second thread while
    # this one computes the output-grid kinematics, the wobbling masses and the run without the ball
    # (the shorter: no contact to ring the frame and strings), so that two cores are busy and no more.
    # Its problem is set up here first: Python on two threads takes turns (in slices of up to 5 ms),
    # which held the longest run's start back by several milliseconds.
    load_models(setup)  # before any thread: one compiler at a time
    method = setup.options["options.joint_load_method"]
    racket_out, no_ball_out, no_ball_series = {}, {}, None
    started = time.perf_counter()
    racket_job = None
    if with_racket:
        racket_job = racket_thread().submit(run_group, setup, chain_fine, "compiled", prepare_group(setup, chain_fine))
    upper = run_wobbling(setup, chain_fine, "upper_arm")
    fore = None if torque_driven else run_wobbling(setup, chain_fine, "forearm")
    timings["wobbling_s"] = time.perf_counter() - started
    if baseline:
        no_ball_out = run_group(without_ball(setup), chain_fine)
        timings["no_ball_racket_s"] = time.perf_counter() - started
        no_ball_chain, no_ball_fore = chain, fore
        if torque_driven:  # the arm's own motion, and the forearm tissue integrated with it
            no_ball_chain = run_motion(chain_fine, no_ball_out["series"], no_ball_out["joints"], samples, chain)
            no_ball_fore = no_ball_out["series"]
        no_ball_series = _no_ball_series(setup, no_ball_chain, no_ball_out["series"], upper, no_ball_fore, method)
    # The muscles' geometry and the strength check's capacities need only the motion: where the
    # arm is prescribed, they are computed while the racket runs.
    muscle_run = (prepared_muscles(setup, chain, samples)
                  if setup.parameters["options.muscles"] and not torque_driven else None)
    capacity = chain_strength(chain, setup.strength, free_joints(setup) if torque_driven else ())
    if racket_job is not None:
        racket_out = racket_job.result()
        timings["racket_s"] = time.perf_counter() - started
    racket = racket_out.get("series")
    if racket is not None and len(racket["time_s"]) != len(samples):
        raise RuntimeError("racket samples do not match the output grid")
    if torque_driven:
        chain, fore = run_motion(chain_fine, racket, racket_out["joints"], samples, chain), racket
    started = time.perf_counter()
    loads = joint_load_columns(chain, external=external_loads(setup, chain, racket, upper, fore), method=method)
    timings["joint_loads_s"] = time.perf_counter() - started

    # The series pass as name -> array until the end (mechanics.model.results_frame says why).
    columns = {"time_s": samples} | loads
    columns["elbow_torque_humeral_flexion_nm"] = humeral_flexion_torque(chain, loads)
    columns.update(distal_angles(chain))
    for segment, tissue in (("upper_arm", upper), ("forearm", fore)):
        columns.update({f"{segment}_{c}": v for c, v in tissue.items() if c.startswith("wobbling_")})
    if racket is not None:
        columns.update({c: v for c, v in racket.items() if c != "time_s" and not c.startswith(("wobbling_", "bone_"))})
    summary = loading_summary(setup, columns, racket_out)
    summary.update(strength_summary(chain, columns, summary["warnings"], setup.strength, capacity))
    if no_ball_series is not None:
        summary.update(impact_separation(summary, no_ball_series))
    summary.update(arm_summary(setup, columns, no_ball_series, racket_out, summary["warnings"]))
    if no_ball_series is not None:
        columns["no_ball_wrist_flexion_rad"] = np.asarray(no_ball_series["wrist_flexion_rad"])
    if setup.parameters["options.muscles"]:
        started = time.perf_counter()
        muscle_columns, muscle_summary = run_muscles(muscle_run or prepared_muscles(setup, chain, samples), columns)
        columns.update(muscle_columns)
        summary.update(muscle_summary)
        timings["muscles_s"] = time.perf_counter() - started
    if setup.swing:
        summary["player_swing"] = setup.swing
    parameters = {"trial": setup.trial.number, "trial_name": setup.trial.name, "bundled_trial": setup.trial.bundled,
                  "trial_file": str(setup.trial.file) if setup.trial.file else None,
                  "subject_file": setup.subject.origin if setup.subject is not None else None,
                  "reconstructed": setup.trial.reconstructed,
                  "racket": setup.racket.name, "point": list(setup.point),
                  "impact_weights": {f"{r},{c}": w for (r, c), w in setup.impact.weights},
                  "impact_mm": setup.impact.place_mm,
                  "end_ms": setup.end_s * 1e3,
                  "sample_ms": setup.sample_s * 1e3, "rtol": setup.rtol, "atol": setup.atol,
                  "options": setup.options, "grip": setup.grip, "wobbling": setup.wobbling,
                  "parameter_set": setup.parameters.rows(), "backhand_version": __version__}
    if racket_out:
        parameters["initial_grip_forces"] = {k: racket_out["values"][k] for k in INITIAL_FORCES}
    kinematics = racket_kinematics(chain, columns) if racket is not None else None
    return BackhandResult(setup.trial.number, results_frame(columns), summary, parameters, timings, kinematics)


def prepared_muscles(setup: Setup, chain: ChainState, time_s: np.ndarray) -> RunMuscles:
    """The run's forearm muscles (:mod:`backhand.muscles`) and what they need from ``chain``'s motion."""
    values, rates, _ = chain.inputs
    angles = [INDEX[name] for name in MUSCLE_ANGLES]
    return prepare_muscles(setup.parameters, setup.chain.forearm_length_m, setup.strength, time_s, values[:, angles],
                           rates[:, angles], np.asarray(co_contraction(setup.parameters, time_s), dtype=float)
                           * np.ones_like(time_s))


def _no_ball_series(setup: Setup, chain: ChainState, racket: Columns, upper: Columns, fore: Columns,
                    method: str) -> dict[str, np.ndarray]:
    loads = joint_load_columns(chain, external=external_loads(setup, chain, racket, upper, fore), method=method)
    columns = {"time_s": racket["time_s"]} | loads
    columns |= {c: racket[c] for c in ("grip_hypothenar_force_n", "grip_thenar_force_n")}
    return columns | distal_angles(chain)


def simulate_trial(trial: int | Trial, **kwargs) -> BackhandResult:
    """Prepare and run one trial; keyword arguments as :func:`prepare`."""
    return simulate(prepare(trial, **kwargs))
