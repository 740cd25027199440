"""Filling the gaps in marker trajectories before the marker model sees them.

Two methods, chosen per marker:

* ``rigid cluster``: a marker of a rigid cluster (the racket's six) is rebuilt in a frame from
  three other markers of the cluster present in that frame, at its mean position in their frame
  over the frames where all four are seen (the idea of Appendix 2's ``REPLACE4``, which the thorax
  keeps in :func:`~backhand.capture.marker_model.replace4`);
* ``spline``: any other marker the model uses is bridged by a cubic spline through its own
  samples (scipy's ``CubicSpline``, not-a-knot ends), per coordinate, across a gap of at most
  ``max_gap_frames`` frames with samples on both sides.

A longer gap, or one at the start or end of the file, is left open; :func:`refuse_open_gaps`
refuses the capture when such a gap falls inside the window the trial uses.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from backhand.capture.geometry import missing, segment, to_global, to_local
from backhand.errors import InputError

DEFAULT_MAX_GAP_FRAMES = 10  # the C3D.org samples' header "interpolation gap" (10 frames)
SPLINE_SUPPORT_FRAMES = 20  # samples either side that shape a bridge: the motion nearby, not the whole trial


@dataclass
class GapReport:
    """What was filled (frames per marker, by method) and what is still open (marker -> runs)."""

    filled: dict[str, dict[str, int]] = field(default_factory=dict)  # marker -> {"spline": n} or {"rigid cluster": n}
    open: dict[str, list[tuple[int, int]]] = field(default_factory=dict)  # marker -> [(first index, length)]

    def add(self, marker: str, method: str, frames: int) -> None:
        if frames:
            self.filled.setdefault(marker, {})[method] = self.filled.get(marker, {}).get(method, 0) + frames

    def as_dict(self) -> dict:
        return {"filled": self.filled, "open": {k: [list(run) for run in v] for k, v in self.open.items()}}


def runs(gap: np.ndarray) -> list[tuple[int, int]]:
    """(first index, length) of each run of True."""
    padded = np.concatenate([[False], gap, [False]]).astype(int)
    edges = np.flatnonzero(np.diff(padded))
    return [(int(a), int(b - a)) for a, b in zip(edges[::2], edges[1::2], strict=True)]


def spline_fill(track: np.ndarray, max_gap_frames: int) -> tuple[np.ndarray, int, list[tuple[int, int]]]:
    """A trajectory (n, 3) with its interior gaps of at most ``max_gap_frames`` bridged; also the
    number of frames filled and the gaps left open."""
    from scipy.interpolate import CubicSpline

    out = np.array(track, dtype=float)
    gap = missing(out)
    filled, left = 0, []
    for start, length in runs(gap):
        stop = start + length
        if start == 0 or stop == len(out) or length > max_gap_frames:
            left.append((start, length))
            continue
        lo, hi = max(0, start - SPLINE_SUPPORT_FRAMES), min(len(out), stop + SPLINE_SUPPORT_FRAMES)
        frames = np.arange(lo, hi)
        seen = frames[~gap[lo:hi]]
        if len(seen) < 4 or seen[0] >= start or seen[-1] < stop:
            left.append((start, length))
            continue
        out[start:stop] = CubicSpline(seen, out[seen], axis=0)(np.arange(start, stop))
        filled += length
    return out, filled, left


def cluster_fill(tracks: dict[str, np.ndarray]) -> tuple[dict[str, np.ndarray], dict[str, int]]:
    """Each marker of a rigid cluster rebuilt, where it is missing, from three others present."""
    names = list(tracks)
    data = {k: np.array(v, dtype=float) for k, v in tracks.items()}
    out = {k: v.copy() for k, v in data.items()}
    counts = {}
    for name in names:
        gap = missing(data[name])
        if not gap.any():
            continue
        others = [k for k in names if k != name]
        done = np.zeros(len(gap), bool)
        # Every triple of the others, in a fixed order: the first whose frame holds a gap frame fills it.
        for i, a in enumerate(others):
            for j, b in enumerate(others[i + 1:], i + 1):
                for c in others[j + 1:]:
                    origin, rotation = data[b], segment(data[a] - data[b], data[b] - data[c], "xyz")
                    local = to_local(data[name], origin, rotation)
                    seen = ~missing(local)
                    usable = gap & ~done & ~missing(origin) & ~missing(data[a]) & ~missing(data[c])
                    if not seen.any() or not usable.any():
                        continue
                    rebuilt = to_global(local[seen].mean(axis=0), origin, rotation)
                    out[name][usable] = rebuilt[usable]
                    done |= usable
        counts[name] = int(done.sum())
    return out, counts


def fill_gaps(positions: dict[str, np.ndarray], spline_markers, clusters, max_gap_frames: int
              ) -> tuple[dict[str, np.ndarray], GapReport]:
    """Positions with the gaps of ``spline_markers`` bridged by splines and those of each cluster
    (a tuple of names, all present) rebuilt rigidly; the markers of neither are left as they are."""
    if not isinstance(max_gap_frames, int) or isinstance(max_gap_frames, bool) or max_gap_frames < 0:
        raise InputError("--max-gap-frames", f"{max_gap_frames!r} is not a number of frames", "give e.g. 10")
    out = dict(positions)
    report = GapReport()
    for cluster in clusters:
        if all(k in out for k in cluster):
            rebuilt, counts = cluster_fill({k: out[k] for k in cluster})
            out.update(rebuilt)
            for k, n in counts.items():
                report.add(k, "rigid cluster", n)
    for name in spline_markers:
        if name not in out:
            continue
        out[name], n, left = spline_fill(out[name], max_gap_frames)
        report.add(name, "spline", n)
        if left:
            report.open[name] = left
    for cluster in clusters:
        for name in cluster:
            left = runs(missing(out[name])) if name in out else []
            if left:
                report.open[name] = left
    return out, report


def refuse_open_gaps(report: GapReport, window: slice, rate_hz: float, first_frame: int, max_gap_frames: int,
                     needed, n_frames: int) -> None:
    """Refuse a capture whose window still has a gap in a marker the model needs."""
    for name in needed:
        for start, length in report.open.get(name, []):
            if start < window.stop and start + length > window.start:
                edge = start == 0 or start + length == n_frames
                raise InputError(
                    name, f"a gap of {length} frames ({length / rate_hz * 1e3:.0f} ms) from frame "
                    f"{first_frame + start} lies in the trial's window and is "
                    + ("at the file's edge, where no spline can bridge it" if edge
                       else f"longer than --max-gap-frames {max_gap_frames}"),
                    "fill it in the capture software, move the window (--window-ms) or, for a short bridge, raise "
                    "--max-gap-frames")


__all__ = ["DEFAULT_MAX_GAP_FRAMES", "GapReport", "cluster_fill", "fill_gaps", "refuse_open_gaps", "runs",
           "spline_fill"]
