"""Files from a full-backhand run: time series (CSV, Parquet, NetCDF), the summary with every
parameter and version (JSON), the figures chapter 6 shows, and ``report.html``, a page that
holds all of it for a person to read.

Everything is written into a temporary folder first and moved into place at the end, so a
failure (a full disk included) leaves the previous outputs whole rather than half replaced, and
one run at a time writes into a folder (:mod:`backhand.report.folder_lock`).
"""

from __future__ import annotations

import errno
import json
import math
import re
import shutil
from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import Any

from backhand.errors import InputError
from backhand.files import publish, temporary_beside
from backhand.report.folder_lock import folder_lock
from backhand.report.html import report_page
from backhand.report.plots import LOADING_PANELS, loading_figure, save_figure, series_figure, tendon_figure
from backhand.version import __citation__, __version__

# key: (file name, caption, columns, what the y axis shows when there are several)
FIGURES = {
    "elbow_loading": ("elbow_loading.png", "Elbow loading: the four chapter 6 measures, with the peaks the summary "
                      "reports", None, None),
    "elbow_force": ("elbow_force.png", "Resultant elbow joint force", ["elbow_force_n"], None),
    "elbow_torques": ("elbow_torques.png", "Net elbow joint torques",
                      ["elbow_torque_flexion_nm", "elbow_torque_supination_nm", "elbow_torque_adduction_nm"],
                      "net elbow joint torque"),
    "wrist_force": ("wrist_force.png", "Resultant wrist joint force", ["wrist_force_n"], None),
    "wrist_angle": ("wrist_angle.png", "Wrist flexion with and without the ball",
                    ["wrist_flexion_rad", "no_ball_wrist_flexion_rad"], "wrist flexion"),
    "grip_forces": ("grip_forces.png", "Net grip forces at the two eminences",
                    ["grip_hypothenar_force_n", "grip_thenar_force_n"], "net grip force"),
    "frame_acceleration": ("frame_acceleration.png", "Racket head acceleration (the thesis's accelerometer point)",
                           ["frame_acceleration_1_m_s2", "frame_acceleration_2_m_s2"], "racket head acceleration"),
    "frame_bending": ("frame_bending.png", "Racket frame bending at the pin",
                      ["frame_bend_out_of_plane_rad", "frame_bend_in_plane_rad"], "frame bend"),
}
REPORT_NAME = "report.html"


def _figures(result, title: str) -> dict[str, tuple[str, str, Callable[[], Any]]]:
    """Figure key -> (file name, caption, a function that draws the matplotlib figure) for the
    columns this run has: each is drawn when it is written, so one figure is open at a time."""
    series, summary = result.series, result.summary
    contact = summary.get("contact_time_ms")
    made = {"elbow_loading": ("elbow_loading.png", FIGURES["elbow_loading"][1],
                              partial(loading_figure, series, summary, title))}
    specs = dict(FIGURES)
    point = summary["point"].replace(",", "_")
    specs["ball_force"] = ("ball_force.png", f"Ball-string force at the struck point {summary['point']}",
                           [f"ball_force_{point}_n"], None)
    if summary.get("arm") != "torque-driven":  # the angle-driven wrist follows the trial with the ball or not
        specs.pop("wrist_angle")
    activations = sorted(c for c in series if c.startswith("activation_"))
    if activations:
        specs["activations"] = ("activations.png", "Activations of the torque generators around impact",
                                activations, "activation")
    for key, (name, caption, columns, quantity) in specs.items():
        if columns is None or not all(c in series for c in columns):
            continue
        made[key] = (name, caption, partial(series_figure, series, columns, f"{caption}: {title}", quantity, contact))
    if "muscle_ecrb_force_n" in series:
        made["tendon"] = ("ecrb_tendon.png", "ECRB's force and length around impact",
                          partial(tendon_figure, series, summary, title))
    return made


GROUP_TITLES = {"racket": "Racket", "ball": "Ball", "grip": "Grip", "chain": "Arm (prescribed chain)",
                "wobbling": "Wobbling masses", "instrument": "Instrument", "options": "Options"}


def _parameter_groups(result, overrides: dict[str, Any]) -> dict[str, list[tuple[str, Any, str]]]:
    """Every parameter the run used, with its source, from the run's own parameter set."""
    p = result.parameters
    groups: dict[str, list[tuple[str, Any, str]]] = {}
    for row in p.get("parameter_set", []):
        head = row["path"].split(".")[0]
        source = "user override (--set)" if row["path"] in overrides else row["source"]
        groups.setdefault(GROUP_TITLES.get(head, head), []).append((row["path"], row["value"], source))
    if p.get("options", {}).get("options.body") == "subject":
        groups["Arm (prescribed chain)"] = [
            ("chain", p.get("subject_file") or "bundled subject",
             "backhand.player: Yeadon inertia, Table 4.2 lengths, Eqs. 4.1-4.5")]
    if "initial_grip_forces" in p:
        groups["Initial grip forces"] = [(k, v, "solved at impact: the handle starts with no acceleration relative "
                                                "to the hand") for k, v in p["initial_grip_forces"].items()]
    return groups


def _comparable(result, overrides: dict[str, Any]) -> str | None:
    """A warning where the run is not the thesis's configuration of that trial."""
    from backhand.components.face import parse_point
    from backhand.trials.trial_file import load_trial

    if not result.parameters.get("bundled_trial", True):
        return None  # a user's trial: the thesis has no values for it to differ from
    trial = load_trial(int(result.parameters["trial"]), with_motion=False)
    differences = []
    if result.summary["racket"] != trial.racket:
        differences.append(f"racket {result.summary['racket']} (the trial's is {trial.racket})")
    if tuple(int(v) for v in result.summary["point"].split(",")) != parse_point(trial.impact_point):
        differences.append(f"point {result.summary['point']} (the trial's is {trial.impact_point})")
    if overrides:
        differences.append("parameter overrides " + ", ".join(sorted(overrides)))
    if differences:
        return "This run differs from the thesis's trial in " + "; ".join(differences) + \
            ": its thesis values are shown for orientation only."
    return None


def trial_label(parameters: dict[str, Any]) -> str:
    """A bundled trial by its number, a user's by its name."""
    if parameters.get("bundled_trial", True):
        return str(parameters["trial"])
    return str(parameters.get("trial_name") or parameters["trial"])


def output_stem(parameters: dict[str, Any]) -> str:
    """The run's file names begin with this: ``trial-36`` or a user trial's name (made file-safe)."""
    if parameters.get("bundled_trial", True):
        return f"trial-{int(parameters['trial']):02d}"
    name = re.sub(r"[^A-Za-z0-9._-]+", "-", str(parameters.get("trial_name") or "trial")).strip(".-")
    return name or "trial"


def summary_pattern(trial: int | str | None) -> str:
    """The summary file of a run: a bundled trial's number, a user trial's name, or any run."""
    if trial is None:
        return "*-summary.json"
    text = str(trial).strip()
    run = {"trial": int(text)} if text.isdigit() else {"bundled_trial": False, "trial_name": text}
    return f"{output_stem(run)}-summary.json"  # the name write_outputs gave it


def read_run(folder: Path, trial: int | str | None = None) -> tuple[dict[str, Any], dict[str, Any], Any]:
    """A run that :func:`write_outputs` wrote into ``folder``, read back: its recorded parameters,
    its summary and its series (Parquet, else CSV). ``trial`` says which run where the folder holds
    several (a bundled trial's number or a user trial's name)."""
    import pandas as pd

    if not folder.is_dir():
        raise InputError("--from", f"{folder} is not a folder", "give the folder that `simulate --out` wrote")
    pattern = summary_pattern(trial)
    summaries = sorted(folder.glob(pattern))
    if not summaries:
        raise InputError("--from", f"no {pattern} in {folder}", "run `backhand simulate --trial N --out DIR` first")
    if len(summaries) > 1:
        raise InputError("--trial", f"{folder} holds {len(summaries)} runs", "say which with --trial N (or NAME)")
    stem = summaries[0].name.removesuffix("-summary.json")
    try:
        saved = json.loads(summaries[0].read_text())
        parameters, summary = saved["parameters"], saved["summary"]
    except (ValueError, KeyError) as exc:
        raise InputError("--from", f"{summaries[0]} is not a run summary ({exc})",
                         "write it again with simulate --out") from None
    parquet, csv = folder / f"{stem}-series.parquet", folder / f"{stem}-series.csv"
    if parquet.exists():
        return parameters, summary, pd.read_parquet(parquet)
    if csv.exists():
        return parameters, summary, pd.read_csv(csv)
    raise InputError("--from", f"no {stem}-series.parquet or .csv in {folder}", "write it with simulate --out")


INCOMPLETE_MARKER = "INCOMPLETE"  # present in a folder while a run is being moved into it


def write_outputs(result, folder: Path, overrides: dict[str, Any] | None = None, *,
                  summary: dict[str, Any] | None = None) -> dict[str, str]:
    """Write everything for one run into ``folder``; returns the files by kind. ``overrides``:
    the ``--set`` assignments the run was made with (recorded, and marked in the report);
    ``summary``: the summary as the command reports it (its sign convention, any ensemble keys),
    by default the run's own.

    All or nothing: the files are written in a hidden staging folder. A new ``folder`` is that
    staging folder renamed (one atomic step); into an existing folder the files are moved under an
    ``INCOMPLETE`` marker that is removed last. An interrupt removes the staging folder; a killed
    run leaves only the hidden staging folder (or the marker), never a finished-looking result. A
    file system that refuses a write (full, read-only, over quota) is an InputError naming
    ``folder``, with nothing of this run left there. A second run into the same folder waits for
    the first to finish writing."""
    overrides = dict(overrides or {})
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise InputError("--out", f"{folder} is a file", "give a folder for the run's outputs")
    folder.absolute().parent.mkdir(parents=True, exist_ok=True)
    try:
        with folder_lock(folder):
            return _write_into(result, folder, overrides, summary)
    except OSError as exc:
        raise _refusal(folder, exc) from None


def _refusal(folder: Path, exc: OSError) -> InputError:
    """The one line a failed write becomes: the destination (not a hidden staging name) and why."""
    reason = exc.strerror or str(exc)
    fix = ("free some space there, or give --out a folder on another disk" if exc.errno in (errno.ENOSPC,
           errno.EDQUOT) else "check the folder's permissions and free space, or give --out another folder")
    return InputError("--out", f"could not write the run's outputs into {folder} ({reason}); nothing of this run "
                      "was left there", fix)


def _write_into(result, folder: Path, overrides: dict[str, Any], summary: dict[str, Any] | None) -> dict[str, str]:
    fresh = not folder.exists()  # looked at under the lock: another run may have made it meanwhile
    parent = folder.absolute().parent if fresh else folder
    stem = output_stem(result.parameters)
    staging = temporary_beside(parent / folder.name, folder=True)
    try:
        names = _write_all(result, staging, stem, overrides, summary)
        if fresh:
            publish(staging, folder)
        else:
            marker = folder / INCOMPLETE_MARKER
            marker.write_text("a backhand run was being written here and did not finish; "
                              "its files are not a complete result\n")
            for name in names.values():
                publish(staging / name, folder / name)
            marker.unlink()
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return {kind: str(folder / name) for kind, name in names.items()}


def _finite(value):
    """A JSON-safe copy: non-finite floats become None (strict JSON has no NaN)."""
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_finite(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if hasattr(value, "tolist"):
        return _finite(value.tolist())
    return value


def peak_times_ms(series, summary: dict[str, Any]) -> dict[str, float]:
    """When each loading measure's whole-window peak came: the sample nearest the summary's value."""
    times = series["time_s"].to_numpy(dtype=float) * 1e3
    found = {}
    for key, column, _, _ in LOADING_PANELS:
        peak = summary.get(key)
        if column in series and isinstance(peak, int | float) and math.isfinite(peak):
            values = series[column].to_numpy(dtype=float)
            signed = values if key != "mpst_nm" or not str(summary.get("sign_convention", "")).startswith(
                "thesis") else -values
            found[key] = float(times[int(abs(signed - peak).argmin())])
    return found


def _ball_peak_ms(series, summary: dict[str, Any]) -> float | None:
    column = f"ball_force_{str(summary.get('point', '')).replace(',', '_')}_n"
    if column not in series:
        return None
    return float(series["time_s"].to_numpy()[int(series[column].to_numpy().argmax())] * 1e3)


SOFTWARE = {"name": "backhand", "version": __version__, "citation": __citation__}


def _write_all(result, folder: Path, stem: str, overrides: dict[str, Any],
               summary: dict[str, Any] | None = None) -> dict[str, str]:
    written = {}
    result.series.to_csv(folder / f"{stem}-series.csv", index=False)
    written["series_csv"] = f"{stem}-series.csv"
    result.series.to_parquet(folder / f"{stem}-series.parquet", index=False)
    written["series_parquet"] = f"{stem}-series.parquet"
    try:  # NetCDF needs the optional extra: pip install "backhand[netcdf]"
        import xarray

        # Built from the columns: Dataset.from_dataframe aligns each of some 300 columns on the index
        # in turn (1.4 s of a first run's 8 s).
        series = result.series
        dataset = xarray.Dataset({c: ("time_s", series[c].to_numpy()) for c in series.columns if c != "time_s"},
                                 coords={"time_s": series["time_s"].to_numpy()})
        dataset.attrs.update({"trial": result.trial, "reconstructed_motion": int(result.summary["reconstructed"]),
                              "racket": result.summary["racket"], "point": result.summary["point"],
                              "backhand_version": result.parameters["backhand_version"]})
        dataset.to_netcdf(folder / f"{stem}-series.nc", engine="scipy")  # netCDF3 through scipy: no extra library
        written["series_netcdf"] = f"{stem}-series.nc"
    except ImportError:
        pass
    if getattr(result, "racket_kinematics", None) is not None:  # a performance file (4.5.2) of this run
        result.racket_kinematics.to_csv(folder / f"{stem}-racket-kinematics.csv", index=False)
        written["racket_kinematics_csv"] = f"{stem}-racket-kinematics.csv"
    parameters = dict(result.parameters)
    parameters["overrides"] = overrides
    # `animate --from` re-reads the racket preset: these make the geometry it draws the one simulated.
    parameters["racket_overrides"] = {k: v for k, v in overrides.items() if k.startswith("racket.")}
    s = dict(result.summary if summary is None else summary)
    s.pop("outputs", None)  # the files are this function's answer, not part of what they hold
    (folder / f"{stem}-summary.json").write_text(json.dumps(_finite(
        {"software": SOFTWARE, "summary": s, "parameters": parameters, "timings_s": result.timings}), indent=2,
        default=str, allow_nan=False))
    written["summary_json"] = f"{stem}-summary.json"

    reconstructed = bool(s["reconstructed"])
    title = f"trial {trial_label(result.parameters)}{' (RECONSTRUCTED)' if reconstructed else ''}, {s['racket']}, " \
        f"point {s['point']}"
    pictures = []
    for key, (name, caption, draw) in _figures(result, title).items():
        save_figure(draw(), folder / f"{stem}-{name}")
        written[key] = f"{stem}-{name}"
        pictures.append((key, caption, (folder / f"{stem}-{name}").read_bytes()))
    options = {"end_ms": result.parameters["end_ms"], "sample_ms": result.parameters["sample_ms"],
               "rtol": result.parameters["rtol"], "atol": result.parameters["atol"], **result.parameters["options"],
               **{f"--set {k}": v for k, v in overrides.items()}}
    page = report_page(
        title=f"backhand: {title}", summary=s, figures=pictures, parameter_groups=_parameter_groups(result, overrides),
        options=options, timings=result.timings, backhand_version=result.parameters["backhand_version"],
        reconstructed=reconstructed, comparable=_comparable(result, overrides), files=dict(written),
        peak_times_ms=peak_times_ms(result.series, s), ball_peak_ms=_ball_peak_ms(result.series, s),
        citation=__citation__)
    (folder / REPORT_NAME).write_text(page, encoding="utf-8")
    written["report_html"] = REPORT_NAME
    return written
