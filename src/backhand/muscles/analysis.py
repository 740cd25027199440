"""The forearm muscles in a run: each unit's length and velocity from the joint angles, the net
wrist and forearm torques shared among the units at every sample (:mod:`backhand.muscles.sharing`;
the tendons rigid there, elastic in the strain and fibre kinematics reported), and what the tendon
of ECRB and the extensors as a group go through (docs/muscles.md)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from backhand.muscles import hill
from backhand.muscles.model import MuscleSet
from backhand.muscles.paths import COORDINATES
from backhand.muscles.sharing import share

SHARED = ("forearm_supination", "wrist_flexion", "wrist_ulnar_deviation")  # the joints they balance
NET_TORQUE_COLUMNS = {"forearm_supination": "elbow_torque_supination_nm", "wrist_flexion": "wrist_torque_flexion_nm",
                      "wrist_ulnar_deviation": "wrist_torque_ulnar_deviation_nm"}
FLOOR_GROUPS = ("extensors", "flexors")  # the wrist's antagonists, held at the preparation's co-contraction
RESIDUAL_TOLERANCE = (0.01, 0.05)  # a sample is infeasible beyond 1 % of the torque plus 0.05 N m
SHARE_MIN_NET_NM = 1.0  # below this net torque the extensors' share of it is not a useful number
DYNAMICS_MARGIN = 0.01  # an implied excitation this far outside [0, 1] counts (below it: the gradient's noise)
REPORTED = ("force_n", "activation", "length_m", "velocity_m_s", "fibre_length_m", "fibre_velocity_m_s",
            "tendon_strain")


def shared_torques(series: dict, free: tuple[str, ...]) -> np.ndarray:
    """(n, 3): the torque the muscles make about each shared joint: the generator's for a
    torque-driven joint, the inverse dynamics' for a prescribed one."""
    return np.column_stack([np.asarray(series[f"arm_{j}_torque_nm"] if j in free else series[NET_TORQUE_COLUMNS[j]],
                                       dtype=float) for j in SHARED])


def unit_states(muscles: MuscleSet, geometry: tuple[np.ndarray, np.ndarray], rates: np.ndarray,
                time_s: np.ndarray, force: np.ndarray | None) -> dict[str, np.ndarray]:
    """Fibre and tendon kinematics for a given tendon force (None: the tendon at slack length);
    ``geometry`` the units' lengths and moment arms (:meth:`MuscleSet.geometry`)."""
    f0 = np.array([u.max_force_n for u in muscles.units])
    slack = np.array([u.tendon_slack_m for u in muscles.units])
    lopt = np.array([u.optimal_fibre_m for u in muscles.units])
    height = np.array([u.fibre_height_m for u in muscles.units])
    strain_at_one = muscles.settings["tendon_strain_at_max_force"]
    vmax = muscles.settings["max_contraction_velocity_lopt_s"] * lopt
    length, arms = geometry
    velocity = -np.einsum("njm,nj->nm", arms, rates)
    tendon = slack * (hill.tendon_length(force / f0, strain_at_one) if force is not None else 1.0)
    tendon = np.broadcast_to(tendon, length.shape)
    along = np.maximum(length - tendon, 1e-4)
    fibre = np.hypot(along, height)
    cos_pennation = along / fibre
    along_velocity = velocity - (np.gradient(tendon, time_s, axis=0) if force is not None and len(time_s) > 1 else 0.0)
    fibre_velocity = along_velocity * cos_pennation
    active = f0 * hill.active_force_length(fibre / lopt) * hill.force_velocity(fibre_velocity / vmax) * cos_pennation
    passive = f0 * hill.passive_force_length(fibre / lopt) * cos_pennation
    return {"length_m": length, "velocity_m_s": velocity, "arms": arms, "fibre_length_m": fibre,
            "fibre_velocity_m_s": fibre_velocity, "tendon_strain": tendon / slack - 1.0, "active": active,
            "passive": passive}


@dataclass(frozen=True)
class MotionState:
    """What the sharing needs from the motion alone: the units' geometry, their states with the
    tendons at slack length, and the activations' bounds. A run with a prescribed arm has it
    before its racket is integrated, so it is computed while that runs."""

    geometry: tuple[np.ndarray, np.ndarray]
    state: dict[str, np.ndarray]
    lo: np.ndarray
    hi: np.ndarray


def motion_state(muscles: MuscleSet, q: np.ndarray, rates: np.ndarray, time_s: np.ndarray,
                 floor: np.ndarray) -> MotionState:
    """``floor`` (n,): the co-contraction of the wrist's antagonist groups (the lower bound)."""
    lo = np.zeros((len(time_s), len(muscles.units)))
    lo[:, [u.group in FLOOR_GROUPS for u in muscles.units]] = floor[:, None]
    geometry = muscles.geometry(q)
    return MotionState(geometry, unit_states(muscles, geometry, rates, time_s, None), lo, np.ones_like(lo))


def solve(muscles: MuscleSet, q: np.ndarray, rates: np.ndarray, time_s: np.ndarray, torque: np.ndarray,
          floor: np.ndarray, motion: MotionState | None = None) -> dict[str, np.ndarray]:
    """Activations and forces at every sample; ``floor`` (n,) the co-contraction of the wrist's
    antagonist groups; ``motion``: :func:`motion_state` of the same arguments, where it was made
    beforehand. The sharing takes the tendons as rigid, as static optimisation commonly
    does (the fibres then follow the unit's length); each tendon's strain and the fibre's length
    and velocity are then those of its elastic tendon under the force found. Iterating the two
    (tendon stretch from the force, force from the stretch) did not settle: the fibre velocity
    that the tendon's recoil adds moves the force-velocity factor by more than the iteration
    corrects (ECRB's peak 160, 590, 670, 980, 960 N after 1-6 passes, trial 36)."""
    shared = [COORDINATES.index(j) for j in SHARED]
    motion = motion or motion_state(muscles, q, rates, time_s, floor)
    state = dict(motion.state)
    arms = state["arms"][:, shared, :]
    A = arms * state["active"][:, None, :]
    b = torque - np.einsum("njm,nm->nj", arms, state["passive"])
    activation, residual, _ = share(A, b, motion.lo, motion.hi)
    force = activation * state["active"] + state["passive"]
    elastic = unit_states(muscles, motion.geometry, rates, time_s, force)  # the tendons under that force
    state |= {k: elastic[k] for k in ("fibre_length_m", "fibre_velocity_m_s", "tendon_strain")}
    state.update(activation=activation, force_n=force, residual_nm=residual)
    return state


def implied_excitation(muscles: MuscleSet, activation: np.ndarray, time_s: np.ndarray) -> np.ndarray:
    """The excitation first-order activation dynamics would need for these activations (De Groote
    et al. 2016's time constants, scaled by activation as Winters 1995): outside [0, 1] where static
    optimisation asks activation to change faster than muscle can."""
    if len(time_s) < 2:
        return activation.copy()
    rate = np.gradient(activation, time_s, axis=0)
    rise = muscles.settings["activation_time_constant_ms"] * 1e-3 * (0.5 + 1.5 * activation)
    fall = muscles.settings["deactivation_time_constant_ms"] * 1e-3 / (0.5 + 1.5 * activation)
    return activation + rate * np.where(rate > 0, rise, fall)


def _peak(values: np.ndarray) -> tuple[float, int]:
    k = int(np.argmax(values))
    return float(values[k]), k


def _lengthening_work(force: np.ndarray, velocity: np.ndarray, time_s: np.ndarray) -> np.ndarray:
    """The work done on a unit while it lengthens (J): the integral of F max(v, 0)."""
    power = force * np.maximum(velocity, 0.0)
    if len(time_s) < 2:
        return np.zeros(power.shape[1:])
    return np.sum(0.5 * (power[1:] + power[:-1]) * np.diff(time_s)[:, None], axis=0)


def measures(prefix: str, state: dict, columns: list[int], time_s: np.ndarray) -> dict[str, float]:
    """The four tendon measures of one unit (``ecrb_``) or a group summed (``extensors_``)."""
    force = state["force_n"][:, columns].sum(axis=1)
    strain = state["tendon_strain"][:, columns].max(axis=1)
    velocity = state["velocity_m_s"][:, columns].max(axis=1)
    work = _lengthening_work(state["force_n"][:, columns], state["velocity_m_s"][:, columns], time_s).sum()
    peak_force, k = _peak(force)
    return {f"{prefix}_peak_force_n": peak_force, f"{prefix}_peak_force_time_ms": float(time_s[k] * 1e3),
            f"{prefix}_peak_tendon_strain_percent": float(max(strain.max(), 0.0) * 100),
            f"{prefix}_peak_lengthening_velocity_m_s": float(max(velocity.max(), 0.0)),
            f"{prefix}_eccentric_work_j": float(work)}


def muscle_analysis(muscles: MuscleSet, q: np.ndarray, rates: np.ndarray, time_s: np.ndarray,
                    torque: np.ndarray, floor: np.ndarray, motion: MotionState | None = None
                    ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """The run's per-unit series (``muscle_<unit>_<quantity>``) and its summary keys."""
    state = solve(muscles, q, rates, time_s, torque, floor, motion)
    names = muscles.names
    series = {f"muscle_{name}_{quantity}": state[quantity][:, k]
              for k, name in enumerate(names) for quantity in REPORTED}
    elbow = np.einsum("nm,nm->n", state["arms"][:, 0, :], state["force_n"])
    series["muscles_elbow_flexion_moment_nm"] = elbow
    shared = [COORDINATES.index(j) for j in SHARED]
    made = np.einsum("njm,nm->nj", state["arms"][:, shared, :], state["force_n"])
    for j, joint in enumerate(SHARED):
        series[f"muscles_{joint}_moment_nm"] = made[:, j]
    residual = np.abs(state["residual_nm"])
    infeasible = (residual > RESIDUAL_TOLERANCE[0] * np.abs(torque) + RESIDUAL_TOLERANCE[1]).any(axis=1)
    excitation = implied_excitation(muscles, state["activation"], time_s)
    beyond = (excitation > 1.0 + DYNAMICS_MARGIN) | (excitation < -DYNAMICS_MARGIN)
    extensors = [k for k, u in enumerate(muscles.units) if u.group == "extensors"]
    ecrb = [names.index("ecrb")] if "ecrb" in names else []
    summary: dict[str, Any] = {}
    if ecrb:
        summary |= measures("ecrb", state, ecrb, time_s)
        summary["ecrb_activation_beyond_dynamics_samples"] = int(beyond[:, ecrb[0]].sum())
    summary |= measures("extensors", state, extensors, time_s)
    flexion = shared.index(COORDINATES.index("wrist_flexion"))
    k = int(np.argmax(state["force_n"][:, ecrb[0] if ecrb else extensors[0]]))
    extension_moment = -np.einsum("m,m->", state["arms"][k, COORDINATES.index("wrist_flexion"), extensors],
                                  state["force_n"][k, extensors])
    net_extension = -float(torque[k, flexion])
    summary |= {
        "extensors_wrist_extension_moment_at_ecrb_peak_nm": float(extension_moment),
        "wrist_net_extension_torque_at_ecrb_peak_nm": net_extension,
        "extensors_share_of_wrist_torque": (float(extension_moment / net_extension)
                                            if abs(net_extension) >= SHARE_MIN_NET_NM else None),
        "muscle_sharing_infeasible_samples": int(infeasible.sum()),
        "muscle_sharing_max_residual_nm": float(residual.max()),
        "muscle_activation_beyond_dynamics_samples": int(beyond.any(axis=1).sum()),
        "muscle_units": len(names),
    }
    return series, summary
