"""Files from a full-backhand run: time series (CSV and Parquet), the summary with every
parameter and version (JSON), and the figures chapter 6 shows."""

from __future__ import annotations

import json
from pathlib import Path

from backhand.report.plots import trace_plot

FIGURES = {
    "elbow_force.png": (["elbow_force_n"], "resultant elbow joint force (N)"),
    "elbow_torques.png": (["elbow_torque_flexion_nm", "elbow_torque_supination_nm", "elbow_torque_adduction_nm"],
                          "net elbow joint torque (N m)"),
    "wrist_force.png": (["wrist_force_n"], "resultant wrist joint force (N)"),
    "grip_forces.png": (["grip_hypothenar_force_n", "grip_thenar_force_n"], "net grip force (N)"),
    "frame_acceleration.png": (["frame_acceleration_1_m_s2", "frame_acceleration_2_m_s2"],
                               "racket head acceleration (m/s²)"),
}


def write_outputs(result, folder: Path) -> dict[str, str]:
    """Write everything for one run into ``folder``; returns the files by kind."""
    folder.mkdir(parents=True, exist_ok=True)
    stem = f"trial-{result.trial:02d}"
    written = {}
    csv_path = folder / f"{stem}-series.csv"
    result.series.to_csv(csv_path, index=False)
    written["series_csv"] = str(csv_path)
    parquet_path = folder / f"{stem}-series.parquet"
    result.series.to_parquet(parquet_path, index=False)
    written["series_parquet"] = str(parquet_path)
    try:  # NetCDF needs the optional extra: pip install "backhand[netcdf]"
        import xarray

        netcdf_path = folder / f"{stem}-series.nc"
        dataset = xarray.Dataset.from_dataframe(result.series.set_index("time_s"))
        dataset.attrs.update({"trial": result.trial, "reconstructed_motion": int(result.summary["reconstructed"]),
                              "racket": result.summary["racket"], "point": result.summary["point"],
                              "backhand_version": result.parameters["backhand_version"]})
        dataset.to_netcdf(netcdf_path, engine="scipy")  # netCDF3 through scipy: no extra library
        written["series_netcdf"] = str(netcdf_path)
    except ImportError:
        pass
    summary_path = folder / f"{stem}-summary.json"
    summary_path.write_text(json.dumps({"summary": result.summary, "parameters": result.parameters,
                                        "timings_s": result.timings}, indent=2, default=str))
    written["summary_json"] = str(summary_path)
    point = result.summary["point"].replace(",", "_")
    figures = dict(FIGURES)
    if f"ball_force_{point}_n" in result.series:
        figures["ball_force.png"] = ([f"ball_force_{point}_n"], "ball-string force (N)")
    for name, (columns, label) in figures.items():
        present = [c for c in columns if c in result.series]
        if present:
            path = folder / f"{stem}-{name}"
            trace_plot(result.series, present, label, str(path),
                       title=f"trial {result.trial} (reconstructed), {result.summary['racket']}")
            written[name.removesuffix(".png")] = str(path)
    return written
