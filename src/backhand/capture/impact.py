"""The impact instant and the window around it."""

from __future__ import annotations

import math

import numpy as np

from backhand.errors import InputError


def detect_from_acceleration(time_s: np.ndarray, points: np.ndarray) -> int:
    """Frame of ball impact from the racket head's motion: the ball stops the head sharply, so the
    frame where the head markers' mean acceleration (central second differences) peaks."""
    p = np.asarray(points, dtype=float)
    if len(p) < 5:
        raise InputError("--impact-time", "too few frames to detect the impact", "give --impact-time or --impact-frame")
    dt = np.diff(time_s)
    acc = np.full(len(p), np.nan)
    acc[1:-1] = np.linalg.norm((p[2:] - 2 * p[1:-1] + p[:-2]), axis=-1) / (dt[1:] * dt[:-1])
    if not np.isfinite(acc).any():
        raise InputError("--impact-time", "the racket markers have no three consecutive frames",
                         "give --impact-time or --impact-frame")
    return int(np.nanargmax(acc))


def frame_of(time_s: np.ndarray, first_frame: int, impact_time_s: float | None, impact_frame: int | None) -> int:
    """Index into the samples of a given impact time (s, the file's clock) or C3D frame number."""
    n = len(time_s)
    if impact_frame is not None:
        index = int(impact_frame) - first_frame
        if not 0 <= index < n:
            raise InputError("--impact-frame", f"frame {impact_frame} is outside the file's frames "
                             f"{first_frame}..{first_frame + n - 1}")
        return index
    t = float(impact_time_s)
    if not math.isfinite(t) or not time_s[0] <= t <= time_s[-1]:
        raise InputError("--impact-time", f"{t:g} s is outside the file ({time_s[0]:g} to {time_s[-1]:g} s)")
    return int(np.argmin(np.abs(time_s - t)))


DEFAULT_WINDOW_MS = (50.0, 60.0)


def parse_window(text: str | None) -> tuple[float, float]:
    """'BEFORE,AFTER' in ms (default 50,60: Appendix 3 shows 50 ms either side of impact; a run simulates
    50 ms after it and reads the motion a little beyond, so the window keeps 10 ms more)."""
    if text is None:
        return DEFAULT_WINDOW_MS
    try:
        before, after = (float(x) for x in str(text).split(","))
    except ValueError:
        raise InputError("--window-ms", f"{text!r} is not BEFORE,AFTER", "e.g. --window-ms 50,60") from None
    if not (before >= 0 and after > 0 and math.isfinite(before + after)):
        raise InputError("--window-ms", f"{text!r}: need BEFORE >= 0 and AFTER > 0 ms")
    return before, after


def crop_indices(time_s: np.ndarray, impact_index: int, window_ms: tuple[float, float]) -> slice:
    t0 = time_s[impact_index]
    keep = np.flatnonzero((time_s >= t0 - window_ms[0] * 1e-3 - 1e-9) & (time_s <= t0 + window_ms[1] * 1e-3 + 1e-9))
    return slice(int(keep[0]), int(keep[-1]) + 1)
