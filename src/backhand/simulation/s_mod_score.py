"""A run scored against a performance (thesis 4.5.2, 6.2.2).

The thesis compares the racket's motion relative to the hand, every 1 ms for 50 ms from impact:
the three global displacements of a point on the frame relative to the wrist joint centre and the
three angles between hand and handle. Here the point is the handle point where the grip acts (the
listing's PRDO) and the angles are the handle's body-3-2-1 angles in the hand (angle 1 the first
rotation, as the listing's Q20..Q22). :func:`racket_kinematics` gives a run's own histories in the
performance file format, so a performance can be measured or simulated.

S_MOD (6.2.2, Figure 6.1): the RMS differences of the three point displacements (in cm) and the
three angles (in deg) count as percentages (the thesis's equivalence of 1 cm, 1 deg and 1 %),
weighted 1/9 each, and the percentage differences of contact time and outbound ball speed 1/6 each.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from backhand.errors import InputError
from backhand.mechanics.model import Columns, columns, results_frame

POINT = ("racket_point_x_m", "racket_point_y_m", "racket_point_z_m")
ANGLES = ("hand_racket_angle_1_rad", "hand_racket_angle_2_rad", "hand_racket_angle_3_rad")
COLUMNS = ("time_s", *POINT, *ANGLES)
STEP_S, WINDOW_S = 1e-3, 0.05  # 4.5.2: every ms for 50 ms


def racket_kinematics(chain, series: Columns | pd.DataFrame) -> pd.DataFrame:
    """The run's racket relative to the hand at its samples on the 1 ms grid (``chain``: the
    chain state at the series' samples)."""
    times = np.asarray(series["time_s"])
    rows = np.flatnonzero(np.isclose(np.round(times / STEP_S) * STEP_S, times, atol=1e-9) & (times <= WINDOW_S + 1e-9))
    hand = chain.bodies["hand"]
    local = columns(series, [f"handle_point_{i}_m" for i in (1, 2, 3)])[rows]
    point = (chain.points["hand_com"].position[rows] + np.einsum("kij,kj->ki", hand.rotation[rows], local)
             - chain.points["wrist"].position[rows])
    out = {"time_s": np.round(times[rows], 9)}
    out.update({name: point[:, i] for i, name in enumerate(POINT)})
    # angle 1 is the first rotation of the 3-2-1 sequence (about the hand's axis 3), as the listing's Q20
    for name, source in zip(ANGLES, ("racket_handle_angle_3_rad", "racket_handle_angle_2_rad",
                                     "racket_handle_angle_1_rad"), strict=True):
        out[name] = np.asarray(series[source])[rows]
    return results_frame(out)


def s_mod(simulated: pd.DataFrame, performance: pd.DataFrame, contact_time_ms: tuple[float, float] | None,
          ball_speed_out_m_s: tuple[float, float] | None) -> dict:
    """S_MOD and its components; each pair is (simulated, measured). A missing pair leaves its
    component out and the remaining weights are scaled to sum to one."""
    times = performance["time_s"].to_numpy()
    if times[0] < simulated["time_s"].iloc[0] - 1e-9 or times[-1] > simulated["time_s"].iloc[-1] + 1e-9:
        raise InputError("--performance", f"its times {times[0]:g}..{times[-1]:g} s lie outside the simulated window",
                         "give times from 0 to at most the simulated end")
    components, weights = {}, {}
    for name in POINT:
        model = np.interp(times, simulated["time_s"], simulated[name])
        components[name.removesuffix("_m") + "_rms_cm"] = float(np.sqrt(np.mean((model - performance[name]) ** 2))
                                                               * 100)
        weights[name.removesuffix("_m") + "_rms_cm"] = 1 / 9
    for name in ANGLES:
        model = np.interp(times, simulated["time_s"], simulated[name])
        components[name.removesuffix("_rad") + "_rms_deg"] = float(np.degrees(np.sqrt(np.mean(
            (model - performance[name]) ** 2))))
        weights[name.removesuffix("_rad") + "_rms_deg"] = 1 / 9
    for key, pair in (("contact_time_percent", contact_time_ms), ("ball_speed_out_percent", ball_speed_out_m_s)):
        if pair is not None and pair[0] is not None:
            components[key] = float(abs(pair[0] - pair[1]) / abs(pair[1]) * 100)
            weights[key] = 1 / 6
    total = sum(weights.values())
    score = sum(components[k] * w for k, w in weights.items()) / total
    return {"s_mod_percent": float(score), "components": components,
            "weights": {k: w / total for k, w in weights.items()}}
