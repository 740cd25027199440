"""Figures. matplotlib with the non-interactive Agg backend, so plots work without a screen."""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402


def trace_plot(trace: pd.DataFrame, columns: str | Sequence[str], y_label: str, path: str, title: str = "",
               time_unit: str = "ms") -> None:
    """One or more columns of a trace against time, written to ``path``."""
    columns = [columns] if isinstance(columns, str) else list(columns)
    scale = 1e3 if time_unit == "ms" else 1.0
    fig, ax = plt.subplots(figsize=(7, 4), constrained_layout=True)
    for column in columns:
        ax.plot(trace["time_s"] * scale, trace[column], label=column.replace("_", " "))
    ax.set_xlabel(f"time ({time_unit})")
    ax.set_ylabel(y_label)
    if title:
        ax.set_title(title)
    if len(columns) > 1:
        ax.legend()
    ax.grid(alpha=0.3)
    fig.savefig(path, dpi=120)
    plt.close(fig)
