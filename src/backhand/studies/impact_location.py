"""Impact location and grip tightness with the torque-driven arm: the nine stringbed points, each
at every grip tightness, beside King, Kentel & Mitchell (2012) and King, Hau & Blenkinsop (2017).

Each row is one run of a trial struck at one point with one grip. What it reports: the forced
wrist flexion (beyond the same arm without the ball, over 30 ms), the peak wrist extension torque
and its ratio to the centre impact's with the same grip, the racket's rotation in the hand about
its long axis, the ball's speed and chapter 6's elbow measures. Which side of the racket's long
axis is "below" is read from the trial's own geometry at impact (``below_long_axis``).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import Any

import numpy as np

from backhand.components.face import POINTS, node_position
from backhand.errors import InputError
from backhand.presets.racket import stringbed_geometry
from backhand.simulation.preparation import GRIP_TIGHTNESS_N
from backhand.simulation.racket_group import grip_rotation
from backhand.simulation.trial import prepare, simulate
from backhand.trials.trial_file import TRIAL_NUMBERS

KEYS = ("forced_wrist_flexion_deg", "peak_wrist_extension_torque_nm", "racket_rotation_in_hand_deg",
        "ball_speed_out_m_s", "mijf_n", "mfet_nm", "mpst_nm", "mwmf_n")
# King, Hau & Blenkinsop (2017): forced wrist flexion within 30 ms of an impact one ball diameter
# below the long axis, 14 players. King, Kentel & Mitchell (2012): up to about 16 deg more flexion
# and up to six times the wrist extension torque of a centre impact, below the long axis.
LITERATURE = {
    "king_2017_forced_flexion_deg": [11.0, 32.0],
    "king_2012_extra_flexion_deg_up_to": 16.0,
    "king_2012_extension_torque_ratio_up_to": 6.0,
}

Progress = Callable[[str], None]


def check_grips(grips: Iterable[str] | None) -> list[str]:
    grips = list(grips or ("loose", "normal", "tight"))
    for grip in grips:
        if grip not in GRIP_TIGHTNESS_N:
            raise InputError("--grip", f"unknown grip tightness {grip!r}", f"choose from {', '.join(GRIP_TIGHTNESS_N)}")
    return grips


def check_trial(text: str) -> int:
    try:
        number = int(text)
    except ValueError:
        raise InputError("--trial", f"{text!r} is not a trial number", "give 1, 8, 24, 31, 36 or 56") from None
    if number not in TRIAL_NUMBERS:
        raise InputError("--trial", f"no bundled trial {number}",
                         f"choose from {', '.join(map(str, TRIAL_NUMBERS))}")
    return number


def run_count(grips: Iterable[str]) -> int:
    return len(POINTS) * len(list(grips))


def below_long_axis(trial, subject=None) -> dict[str, Any]:
    """Which stringbed column lies below the racket's long axis at impact, and by how much: the
    columns' height in the laboratory (N3 up) relative to the centre column."""
    setup = prepare(trial, subject=subject)
    hand = setup.trial.chain_state(np.zeros(1), setup.chain).bodies["hand"].rotation[0]
    geometry = stringbed_geometry(setup.racket)
    heights = {}
    for column in (-1, 1):
        lateral, _ = node_position(geometry, (0, column))
        heights[column] = float((hand @ grip_rotation(setup.trial) @ np.array([lateral, 0.0, 0.0]))[2])
    below = min(heights, key=heights.get)
    return {"column": below, "height_of_columns_mm": {f"C={c:+d}": round(h * 1e3, 1) for c, h in heights.items()},
            "note": f"column C={below:+d} is below the long axis at impact (N3 up); a point R,{below} is struck "
                    "below it, R,0 on it"}


def study(trial=36, grips: Iterable[str] | None = None, overrides: dict | None = None,
          progress: Progress = lambda label: None, subject=None) -> dict[str, Any]:
    """Every point at every grip tightness; the rows and the side below the long axis. ``trial``: a
    bundled number or a :class:`~backhand.trials.trial_file.Trial` (a user's too); ``subject``: a
    user's player (as ``prepare``)."""
    grips = check_grips(grips)
    overrides = {"options.arm": "torque-driven", **(overrides or {})}
    rows = []
    for grip in grips:
        centre = None
        for r, c in sorted(POINTS, key=lambda p: (p != (0, 0), p)):  # the centre first: the ratios' base
            setup = prepare(trial, point=(r, c), overrides={**overrides, "options.grip_tightness": grip},
                            subject=subject)
            s = simulate(setup).summary
            row = {"grip": grip, "point": f"{r},{c}", **{k: _round(s.get(k)) for k in KEYS}}
            centre = centre or row
            torque, base = row["peak_wrist_extension_torque_nm"], centre["peak_wrist_extension_torque_nm"]
            row["extension_torque_vs_centre"] = _round(torque / base) if torque is not None and base else None
            rows.append(row)
            progress(f"{grip} grip, point {r},{c}")
    return {"trial": trial.ref if hasattr(trial, "ref") else trial, "arm": overrides["options.arm"],
            "grips": grips, "rows": rows, "below_long_axis": below_long_axis(trial, subject), "literature": LITERATURE}


def _round(value):
    return round(float(value), 3) if isinstance(value, int | float) and np.isfinite(value) else None
