"""Figures. matplotlib with the non-interactive Agg backend, so plots work without a screen.

Axis labels and legends come from the label table (:mod:`backhand.report.labels`), in the units
people read (ms, degrees, mm); the elbow loading figure marks the peaks the run's summary reports.
"""

from __future__ import annotations

import textwrap
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from backhand.files import write_atomic  # noqa: E402
from backhand.report.labels import SUMMARY_LABELS, find_label, label  # noqa: E402

IMPACT_PHASE_S = 0.015  # the first 15 ms after impact, where the summary's *_first_15ms_* peaks are taken (6.4.3)

# The chapter 6 elbow loading measures (6.2.5): summary key, column, the key of its impact-phase peak.
LOADING_PANELS = (
    ("mfet_nm", "elbow_torque_flexion_nm", "mfet_first_15ms_nm", "torque"),
    ("mpst_nm", "elbow_torque_supination_nm", "mpst_first_15ms_nm", "torque"),
    ("mijf_n", "elbow_force_n", "mijf_first_15ms_n", "force"),
    ("mwmf_n", "forearm_wobbling_proximal_spring_n", None, "force (negative in tension)"),
)


def save_figure(fig, path: str | Path, dpi: int = 120) -> None:
    """Write a figure to a temporary file beside ``path`` and move it into place when whole."""
    try:
        write_atomic(path, lambda temporary: fig.savefig(temporary, dpi=dpi))
    finally:
        plt.close(fig)


def _time_ms(trace: pd.DataFrame) -> np.ndarray:
    return trace["time_s"].to_numpy(dtype=float) * 1e3


def trace_plot(trace: pd.DataFrame, columns: str | Sequence[str], y_label: str, path: str, title: str = "",
               time_unit: str = "ms") -> None:
    """One or more columns of a trace against time, written to ``path`` (columns the label
    table knows are named in words in the legend)."""
    columns = [columns] if isinstance(columns, str) else list(columns)
    scale = 1e3 if time_unit == "ms" else 1.0
    fig, ax = plt.subplots(figsize=(7, 4), constrained_layout=True)
    for column in columns:
        known = find_label(column)
        ax.plot(trace["time_s"] * scale, trace[column], label=known.name if known else column)
    ax.set_xlabel(f"time ({time_unit})")
    ax.set_ylabel(y_label)
    if title:
        ax.set_title(title)
    if len(columns) > 1:
        ax.legend()
    ax.grid(alpha=0.3)
    save_figure(fig, path)


def _shade_impact(ax, contact_time_ms: float | None) -> None:
    ax.axvspan(0.0, IMPACT_PHASE_S * 1e3, color="#f4d03f", alpha=0.18, lw=0, label="impact phase (first 15 ms)")
    if contact_time_ms is not None and np.isfinite(contact_time_ms):
        ax.axvline(contact_time_ms, color="#7f8c8d", ls="--", lw=1, label=f"ball leaves ({contact_time_ms:.1f} ms)")


def series_figure(series: pd.DataFrame, columns: Sequence[str], title: str, quantity: str | None = None,
                  contact_time_ms: float | None = None):
    """Columns against time since impact, labelled from the label table; all columns must share
    a unit. ``quantity`` names the y axis when there are several columns."""
    labels = [label(c) for c in columns]
    units = {lb.shown_unit for lb in labels}
    if len(units) != 1:
        raise ValueError(f"columns {list(columns)} do not share a unit: {sorted(units)}")
    fig, ax = plt.subplots(figsize=(7, 3.8), constrained_layout=True)
    t = _time_ms(series)
    for column, lb in zip(columns, labels, strict=True):
        ax.plot(t, series[column].to_numpy(dtype=float) * lb.scale, lw=1.4, label=lb.name)
    _shade_impact(ax, contact_time_ms)
    ax.set_xlabel(label("time_s").axis())
    unit = units.pop()
    ax.set_ylabel(labels[0].axis() if len(columns) == 1 or quantity is None
                  else f"{quantity} ({unit})" if unit else quantity)
    ax.set_title(textwrap.fill(title, 90), fontsize=10)  # a long title on two lines, not cut off
    ax.set_xlim(t[0], t[-1])
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def loading_figure(series: pd.DataFrame, summary: dict, title: str):
    """The four elbow loading measures against time, each with the peak the summary reports
    (over the whole run, and over the impact phase where it has one) marked and written in."""
    fig, axes = plt.subplots(2, 2, figsize=(10, 6.4), sharex=True, constrained_layout=True)
    t = _time_ms(series)
    contact = summary.get("contact_time_ms")
    marks = {}
    for ax, (key, column, early_key, quantity) in zip(axes.flat, LOADING_PANELS, strict=True):
        if column not in series:
            ax.set_visible(False)
            continue
        values = series[column].to_numpy(dtype=float)
        unit = label(column).shown_unit
        ax.plot(t, values, color="#1f618d", lw=1.4)
        _shade_impact(ax, contact)
        drawn = {}
        for peak_key, colour, window in ((key, "#c0392b", None), (early_key, "#e67e22", IMPACT_PHASE_S * 1e3)):
            if peak_key is None or peak_key not in summary:
                continue
            peak = float(summary[peak_key])
            inside = np.ones(t.shape, bool) if window is None else t <= window + 1e-9
            # The sample the summary took its peak from: the one in its window nearest that value.
            k = int(np.flatnonzero(inside)[np.argmin(np.abs(values[inside] - peak))])
            if k in drawn:  # the run's peak falls in the impact phase: one mark says both
                drawn[k].set_label(drawn[k].get_label() + ", also the impact-phase peak")
                marks[peak_key] = drawn[k]
                continue
            words = SUMMARY_LABELS[key][0].rpartition("(")[2].rstrip(")") if window is None else "impact-phase peak"
            drawn[k] = marks[peak_key] = ax.plot([t[k]], [peak], "o", color=colour, ms=7, zorder=5,
                                                 label=f"{words} {peak:.1f} {unit} at {t[k]:.1f} ms")[0]
        ax.set_title(SUMMARY_LABELS[key][0], fontsize=10)
        ax.set_ylabel(f"{quantity} ({unit})", fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="best")
    for ax in axes[-1]:
        ax.set_xlabel(label("time_s").axis())
    fig.suptitle(title, fontsize=11)
    fig.loading_marks = marks  # for checks: the marker drawn for each summary key
    return fig


def impact_location_figure(result: dict, path: Path) -> None:
    """The nine stringbed points as seen by the ball, one panel per grip tightness: each point's
    forced wrist flexion (deg) and racket rotation in the hand (deg), the racket's long axis and
    the side below it (``backhand study impact-location --plot``)."""
    grips = result["grips"]
    below = result["below_long_axis"]["column"]
    fig, axes = plt.subplots(1, len(grips), figsize=(3.6 * len(grips), 4.4), squeeze=False)
    rows = {(row["grip"], row["point"]): row for row in result["rows"]}
    flexions = [r["forced_wrist_flexion_deg"] for r in result["rows"] if r["forced_wrist_flexion_deg"] is not None]
    norm = matplotlib.colors.Normalize(min(flexions, default=0.0), max(flexions, default=1.0))
    for ax, grip in zip(axes[0], grips, strict=True):
        # Columns across (C, the side below the long axis drawn downwards), rows along the racket (R, tip up).
        ax.axhline(0.0, color="0.6", lw=1, zorder=0)
        ax.annotate("long\naxis", (-2.15, 0.08), color="0.4", ha="left", fontsize=8)
        for r in (-1, 0, 1):
            for c in (-1, 0, 1):
                row = rows.get((grip, f"{r},{c}"))
                if row is None:
                    continue
                x, y = r, -1.0 if c == below else (1.0 if c == -below else 0.0)
                flexion = row["forced_wrist_flexion_deg"]
                colour = plt.cm.viridis(norm(flexion)) if flexion is not None else "0.8"
                ax.scatter([x], [y], s=520, color=colour, edgecolor="k", zorder=2)
                ax.annotate(f"{r},{c}", (x, y + 0.33), ha="center", fontsize=7)
                text = "n/a" if flexion is None else f"{flexion:.1f}"
                ax.annotate(text, (x, y), ha="center", va="center", fontsize=8, color="w", weight="bold")
                twist = row["racket_rotation_in_hand_deg"]
                if twist is not None:
                    ax.annotate(f"{twist:+.1f}", (x, y - 0.45), ha="center", fontsize=7, color="0.3")
        ax.annotate("below the long axis (towards the ground at impact)", (0.0, -1.75), ha="center", fontsize=8)
        ax.set(xlim=(-2.2, 1.6), ylim=(-2.0, 1.7), title=f"{grip} grip", xticks=[-1, 0, 1],
               xticklabels=["throat", "centre", "tip"], yticks=[])
        ax.set_aspect("equal")
    fig.suptitle(f"trial {result['trial']}, {result['arm']} arm: forced wrist flexion (deg, in the circles) and "
                 "racket rotation in the hand (deg, below)", fontsize=9)
    save_figure(fig, path)


def tendon_figure(series: pd.DataFrame, summary: dict, title: str, unit: str = "ecrb"):
    """A unit's force and its length change around impact (the tendon issue's figure): the force
    above, the musculotendon and fibre lengths' change since impact below, lengthening upwards."""
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7, 5.2), sharex=True, constrained_layout=True)
    t = _time_ms(series)
    name = label(f"muscle_{unit}_force_n").name.split(":")[0]
    top.plot(t, series[f"muscle_{unit}_force_n"].to_numpy(dtype=float), lw=1.4, color="#c0392b")
    top.set_ylabel("force (N)")
    for column, style in ((f"muscle_{unit}_length_m", "-"), (f"muscle_{unit}_fibre_length_m", "--")):
        values = series[column].to_numpy(dtype=float)
        bottom.plot(t, (values - values[0]) * 1e3, style, lw=1.4, label=label(column).name.split(": ")[1])
    bottom.set_ylabel("change since impact (mm)")
    bottom.set_xlabel(label("time_s").axis())
    for ax in (top, bottom):
        _shade_impact(ax, summary.get("contact_time_ms"))
        ax.grid(alpha=0.3)
    bottom.legend(fontsize=8)
    top.set_title(textwrap.fill(f"{name}: force and length around impact: {title}", 90), fontsize=10)
    top.set_xlim(t[0], t[-1])
    return fig
