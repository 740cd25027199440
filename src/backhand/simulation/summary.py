"""The loading summary of a run: chapter 6's elbow measures, grip and ball, the strength check,
and what the impact adds to the swing's own loads."""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from backhand.loads.strength_check import AXES, Capacity, strength_capacity, strength_check
from backhand.mechanics.model import Columns, columns
from backhand.motion import rotations
from backhand.motion.chain import ChainState
from backhand.motion.columns import INDEX
from backhand.player.strength import load_strength
from backhand.presets.players import canonical
from backhand.simulation.preparation import co_contraction, grip_force_at_impact
from backhand.simulation.racket_group import grip_rotation
from backhand.simulation.setup import Setup

IMPACT_WINDOW_S = 0.015  # s: "the greatest difference ... occurred in the first 15 ms" (6.4.3)


def _angles_and_rates(chain: ChainState) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    values, rates, _ = chain.inputs
    return {name: values[:, i] for name, i in INDEX.items()}, {name: rates[:, i] for name, i in INDEX.items()}


def chain_strength(chain: ChainState, preset: str | None = None, free: tuple[str, ...] = ()) -> Capacity:
    """The maximum voluntary torques of the strength check along ``chain``'s motion, but for the
    axes of the ``free`` (torque-driven) angles, whose motion is the run's own."""
    return strength_capacity(*_angles_and_rates(chain), load_strength(preset),
                             tuple(axis for axis in AXES if axis.angle not in free))


def strength_summary(chain: ChainState, series: Columns, warnings: list[str],
                     preset: str | None = None, capacity: Capacity | None = None) -> dict[str, Any]:
    """``torque_limit_violations``: every checked joint movement's peak torque ratio (6.2.5)
    against the strength ``preset`` (the player's; default the thesis subject's); ``capacity``:
    :func:`chain_strength` of the same, where the run computed it beforehand."""
    angles, speeds = _angles_and_rates(chain)
    entries, notes = strength_check(np.asarray(series["time_s"]), angles, speeds, series, preset, capacity)
    warnings.extend(notes)
    exceeded = [f"{e['joint']} {e['movement']}" for e in entries if e["exceeds"]]
    return {"torque_limit_violations": entries, "torque_limits_exceeded": exceeded}


IMPACT_MEASURES = {  # summary key -> (no-ball series column, how its peak is taken)
    "mijf_n": ("elbow_force_n", "max"),
    "mfet_nm": ("elbow_torque_flexion_nm", "signed"),
    "mpst_nm": ("elbow_torque_supination_nm", "signed"),
    "peak_grip_hypothenar_n": ("grip_hypothenar_force_n", "max"),
    "peak_grip_thenar_n": ("grip_thenar_force_n", "max"),
    "mean_grip_hypothenar_n": ("grip_hypothenar_force_n", "mean"),
    "mean_grip_thenar_n": ("grip_thenar_force_n", "mean"),
}


def impact_separation(summary: dict[str, Any], no_ball: Columns) -> dict[str, float]:
    """The swing's own peaks (``no_ball_*``: the same run without the ball) and what the impact adds
    (``impact_increment_*``: the with-ball value minus the no-ball one). For the signed peaks (MFET,
    MPST) ``impact_increment_magnitude_*`` also compares magnitudes, since the two peaks can have
    opposite signs."""
    out = {}
    for key, (column, kind) in IMPACT_MEASURES.items():
        values = np.asarray(no_ball[column])
        peak = {"max": lambda v: float(v.max()), "signed": _signed_peak,
                "mean": lambda v: time_average(np.asarray(no_ball["time_s"]), v)}[kind](values)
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


def _peak_twist(setup: Setup, series: Columns) -> float:
    """Largest moment of the racket on the hand about the handle's axis (the grip cylinder's)."""
    axis = grip_rotation(setup.trial)[:, 2]
    moment = columns(series, [f"hand_reaction_moment_{a}_nm" for a in "xyz"])
    return float(np.abs(moment @ axis).max())


def loading_summary(setup: Setup, series: Columns, racket_out: dict) -> dict[str, Any]:
    summary = {
        "trial": setup.trial.number, "trial_name": setup.trial.name, "bundled_trial": setup.trial.bundled,
        "reconstructed": setup.trial.reconstructed, "racket": setup.racket.name,
        "point": f"{setup.point[0]},{setup.point[1]}",
        "impact_mm": setup.impact.place_mm,
        "mfet_nm": _signed_peak(np.asarray(series["elbow_torque_flexion_nm"])),
        "mpst_nm": _signed_peak(np.asarray(series["elbow_torque_supination_nm"])),
        "mijf_n": float(series["elbow_force_n"].max()),
        "mfet_humeral_nm": _signed_peak(np.asarray(series["elbow_torque_humeral_flexion_nm"])),
        "mwmf_n": _signed_peak(np.asarray(series["forearm_wobbling_proximal_spring_n"])),
        "peak_wrist_force_n": float(series["wrist_force_n"].max()),
    }
    # The impact phase alone (the thesis's peaks come some 7 ms after impact, 6.2.5): later
    # peaks belong to the follow-through of the (reconstructed) arm motion.
    early = np.asarray(series["time_s"]) <= IMPACT_WINDOW_S + 1e-12
    summary.update({
        "mfet_first_15ms_nm": _signed_peak(np.asarray(series["elbow_torque_flexion_nm"])[early]),
        "mpst_first_15ms_nm": _signed_peak(np.asarray(series["elbow_torque_supination_nm"])[early]),
        "mijf_first_15ms_n": float(np.asarray(series["elbow_force_n"])[early].max()),
    })
    warnings = trial_warnings(setup.trial)
    summary["borrowed"] = setup.trial.borrowed
    summary["subject"] = setup.subject.name if setup.subject is not None else (
        "bundled subject" if setup.parameters["options.body"] == "subject" else "listing")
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
            "peak_ball_force_n": float(series["ball_force_n"].max()),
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


def trial_warnings(trial) -> list[str]:
    """What a user's trial file could not measure and what its capture made doubtful."""
    out = list(trial.capture_warnings)
    if trial.borrowed:
        out.append(f"{len(trial.borrowed)} values of this trial are borrowed from the template trial, not measured: "
                   + ", ".join(trial.borrowed) + " (set them with `motion from-c3d` options, docs/own-trial.md)")
    return out


DISTAL_ANGLES = ("forearm_supination", "wrist_flexion", "wrist_ulnar_deviation")
FORCED_FLEXION_WINDOW_S = 0.030  # s: King, Hau & Blenkinsop (2017) measure the forced flexion over 30 ms


def distal_angles(chain: ChainState) -> dict[str, np.ndarray]:
    """The forearm's and wrist's angles and rates (the run's own when they are torque-driven)."""
    values, rates, _ = chain.inputs
    out = {f"{name}_rad": values[:, INDEX[name]] for name in DISTAL_ANGLES}
    return out | {f"{name}_rate_rad_s": rates[:, INDEX[name]] for name in DISTAL_ANGLES}


def racket_rotation_in_hand(series: Columns, window_s: float) -> np.ndarray:
    """The handle's rotation about its own long axis (E3 at impact) since impact, in the hand (rad),
    over the window: the twist part of the handle's rotation relative to the hand."""
    early = np.asarray(series["time_s"]) <= window_s + 1e-12
    angles = columns(series, [f"racket_handle_angle_{i}_rad" for i in (3, 2, 1)])[early]
    orientation = rotations.matrix(angles[:, 0], angles[:, 1], angles[:, 2])
    turned = Rotation.from_matrix(orientation @ orientation[0].T).as_quat()  # x, y, z, w; in hand axes
    axis = orientation[0][:, 2]
    return 2 * np.arctan2(turned[:, :3] @ axis, turned[:, 3])


def wrist_summary(setup: Setup, series: Columns) -> dict[str, Any]:
    """The wrist at and after impact (flexion positive) and the grip force the player meets it with."""
    time = np.asarray(series["time_s"])
    flexion, rate = np.asarray(series["wrist_flexion_rad"]), np.asarray(series["wrist_flexion_rate_rad_s"])
    window = time <= FORCED_FLEXION_WINDOW_S + 1e-12
    return {"player_level": canonical(setup.parameters["options.player_level"]),
            "wrist_flexion_at_impact_deg": float(np.degrees(flexion[0])),
            "wrist_flexion_at_30ms_deg": float(np.degrees(np.interp(FORCED_FLEXION_WINDOW_S, time, flexion))),
            "wrist_flexion_rate_after_impact_rad_s": float(time_average(time[window], rate[window])),
            "grip_force_at_impact_n": grip_force_at_impact(setup.parameters),
            "co_contraction_at_impact": float(co_contraction(setup.parameters, 0.0))}


def arm_summary(setup: Setup, series: Columns, no_ball: Columns | None, racket_out: dict,
                warnings: list[str]) -> dict[str, Any]:
    """What the distal arm does after impact (docs/arm.md): forced wrist flexion, the racket's
    rotation in the hand and the peak wrist extension torque, for either arm; with the torque-driven
    arm also its peak activations and passive torques."""
    arm = setup.parameters["options.arm"]
    out: dict[str, Any] = {"arm": arm, "forced_wrist_flexion_deg": None, "racket_rotation_in_hand_deg": None}
    out |= wrist_summary(setup, series)
    extension = -np.asarray(series["wrist_torque_flexion_nm"])
    out["peak_wrist_extension_torque_nm"] = float(max(extension.max(), 0.0))
    if racket_out:
        twist = racket_rotation_in_hand(series, FORCED_FLEXION_WINDOW_S)
        out["racket_rotation_in_hand_deg"] = float(np.degrees(twist[np.argmax(np.abs(twist))]))
    free = tuple(setup.parameters["options.torque_driven_joints"]) if arm == "torque-driven" else ()
    if "wrist_flexion" not in free:
        warnings.append("forced_wrist_flexion_deg is null: the wrist's flexion follows the trial's motion "
                        "(run with --arm torque-driven for a wrist that answers the ball)")
    elif no_ball is None:
        warnings.append("forced_wrist_flexion_deg is null: it is measured against the run without the ball, which "
                        "this run did not make")
    else:
        early = np.asarray(series["time_s"]) <= FORCED_FLEXION_WINDOW_S + 1e-12
        beyond = np.asarray(series["wrist_flexion_rad"]) - np.asarray(no_ball["wrist_flexion_rad"])
        out["forced_wrist_flexion_deg"] = float(np.degrees(beyond[early].max()))
    if free:
        out["torque_driven_joints"] = list(free)
        activations = [c for c in series if c.startswith("activation_")]
        out["peak_activation"] = {c.removeprefix("activation_"): float(series[c].max()) for c in activations}
        out["peak_passive_torque_nm"] = {j: float(np.abs(series[f"arm_{j}_passive_torque_nm"]).max()) for j in free}
        out["peak_active_torque_nm"] = {j: _signed_peak(np.asarray(series[f"arm_{j}_active_torque_nm"]))
                                        for j in free}
        warnings.extend(racket_out.get("warnings", []))
    return out
