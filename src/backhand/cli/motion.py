"""``backhand motion``: motion capture in (C3D -> joint angles) and out (OpenSim, plots)."""

from __future__ import annotations

import sys
from pathlib import Path

from backhand.cli.output import emit
from backhand.errors import InputError


def register(subparsers) -> None:
    motion = subparsers.add_parser("motion", help="motion capture: C3D to joint angles, OpenSim export, plots",
                                   description="Motion capture in and out (docs/motion-capture.md).")
    commands = motion.add_subparsers(dest="motion_command", required=True)

    c = commands.add_parser("from-c3d", help="C3D markers -> the chain's joint angles (Appendix 2 model)")
    c.add_argument("file", metavar="FILE.c3d")
    c.add_argument("--static", metavar="STATIC.c3d", default=None, help="static trial: segment lengths")
    c.add_argument("--subject", metavar="FILE", default=None, help="TOML with a [marker_model] table in mm")
    g = c.add_mutually_exclusive_group()
    g.add_argument("--impact-time", type=float, default=None, metavar="S", help="impact time on the file's clock")
    g.add_argument("--impact-frame", type=int, default=None, metavar="N", help="impact C3D frame number")
    c.add_argument("--window-ms", default=None, metavar="BEFORE,AFTER", help="crop around impact (default 50,50)")
    c.add_argument("--elbow-reference", choices=("appendix2", "wrist"), default="appendix2",
                   help="plane of the elbow CHORD (default: the thesis's appendix2)")
    c.add_argument("--racket", default="lm8-75", help="racket preset for the impact point (default lm8-75)")
    c.add_argument("--out", default="motion.csv", metavar="FILE", help="motion CSV (default motion.csv)")
    c.add_argument("--trial-file", default=None, metavar="FILE.toml", help="also write a trial file (CSV beside it)")
    c.add_argument("--mot", default=None, metavar="FILE.mot", help="also write the angles as OpenSim .mot")
    c.add_argument("--trc", default=None, metavar="FILE.trc", help="also write the cropped markers as .trc")
    c.add_argument("--json", action="store_true", help="print one JSON object")
    c.set_defaults(handler=_from_c3d)

    p = commands.add_parser("plot", help="draw a motion CSV's angle histories with the impact marked")
    p.add_argument("file", metavar="MOTION.csv")
    p.add_argument("--out", default=None, metavar="FILE.png", help="image file (default: beside the CSV)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(handler=_plot)


def _c3d_destinations(args) -> dict[str, Path]:
    """Every file from-c3d will write, checked before the markers are processed."""
    from backhand.cli.destinations import check_file

    wanted = {"--trial-file": (args.trial_file, ("toml",))} if args.trial_file else {"--out": (args.out, ("csv",))}
    wanted |= {"--mot": (args.mot, ("mot",)), "--trc": (args.trc, ("trc",))}
    paths = {option: check_file(option, text, formats) for option, (text, formats) in wanted.items()
             if text is not None}
    if args.trial_file:
        trial = paths["--trial-file"]
        paths["motion_csv"] = trial.with_name(trial.stem + "-motion.csv")
    seen: dict[Path, str] = {}
    for option, path in paths.items():
        if path.resolve() in seen:
            raise InputError(option, f"{path} is also written by {seen[path.resolve()]}", "give different files")
        seen[path.resolve()] = option
    return paths


def _from_c3d(args) -> int:
    from backhand.cli.destinations import Staged
    from backhand.motion.capture import impact, opensim, pipeline

    paths = _c3d_destinations(args)
    cap = pipeline.from_c3d(args.file, static=args.static, subject=args.subject, impact_time_s=args.impact_time,
                            impact_frame=args.impact_frame, window_ms=impact.parse_window(args.window_ms),
                            elbow_reference=args.elbow_reference, racket_name=args.racket)
    print(f"backhand: impact at frame {cap.impact_frame} ({'detected' if cap.impact_detected else 'given'})",
          file=sys.stderr)
    written = {}
    with Staged() as staged:  # every file or none
        if args.trial_file:
            trial = paths["--trial-file"]
            scratch = staged.folder(trial)
            csv_name = pipeline.write_trial_file(cap, scratch / trial.name).name
            staged.adopt(scratch / csv_name, paths["motion_csv"])
            staged.adopt(scratch / trial.name, trial)
            written["motion_csv"] = str(paths["motion_csv"])
            written["trial_file"] = args.trial_file
        else:
            pipeline.write_motion_csv(cap, staged.path(paths["--out"]))
            written["motion_csv"] = args.out
        if args.mot:
            opensim.write_mot(staged.path(paths["--mot"]), cap.time_s, cap.smoothed, Path(args.file).stem)
            written["mot"] = args.mot
        if args.trc:
            start = cap.impact_frame - cap.markers.first_frame + int(round(cap.time_s[0] * cap.markers.rate_hz))
            part = cap.markers.subset(start, start + len(cap.time_s))
            trc = paths["--trc"]  # the TRC header names its own file: write it under its real name
            opensim.write_trc(staged.folder(trc) / trc.name, part.positions, part.rate_hz, part.first_frame)
            staged.adopt(staged.last_folder() / trc.name, trc)
            written["trc"] = args.trc
    result = {**cap.summary(), "written": written}
    emit(result, args.json)
    return 0


def _plot(args) -> int:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from backhand.cli.destinations import check_file, plot_formats
    from backhand.motion.columns import SIGNALS
    from backhand.motion.csvfile import read_csv

    out = check_file("--out", args.out or str(Path(args.file).with_suffix(".png")), plot_formats())
    table = read_csv(args.file)
    impact = float(table.metadata.get("impact_time_s", 0.0))
    groups = {"thorax": range(3, 6), "shoulder": range(6, 9), "elbow": range(9, 12), "wrist": range(12, 14)}
    fig, axes = plt.subplots(len(groups), 1, figsize=(7, 8), sharex=True)
    for ax, (title, cols) in zip(axes, groups.items(), strict=True):
        for j in cols:
            ax.plot(table.time_s * 1e3, np.degrees(table.values[:, j]), label=SIGNALS[j].name)
        ax.axvline(impact * 1e3, color="k", ls="--", lw=0.8)
        ax.set_ylabel(f"{title} (deg)")
        ax.legend(fontsize=7, loc="best")
    axes[0].set_title(f"{Path(args.file).name}: joint angles, impact dashed")
    axes[-1].set_xlabel("time (ms)")
    fig.tight_layout()
    from backhand.report.plots import save_figure

    try:
        save_figure(fig, out, dpi=100)  # written beside, then moved into place
    except OSError as exc:
        raise InputError("--out", f"cannot write {out} ({exc})") from None
    emit({"image": str(out), "impact_time_s": impact, "samples": len(table.time_s)}, args.json)
    return 0
