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
    c.add_argument("file", metavar="FILE.c3d", help="the motion capture: markers of the Appendix 2 model, ball "
                   "markers optional (docs/own-trial.md)")
    c.add_argument("--static", metavar="STATIC.c3d", default=None, help="static trial: segment lengths")
    c.add_argument("--subject", metavar="FILE", default=None, help="TOML with a [marker_model] table in mm")
    g = c.add_mutually_exclusive_group()
    g.add_argument("--impact-time", type=float, default=None, metavar="S", help="impact time on the file's clock")
    g.add_argument("--impact-frame", type=int, default=None, metavar="N", help="impact C3D frame number")
    c.add_argument("--window-ms", default=None, metavar="BEFORE,AFTER",
                   help="crop around impact (default 50,60: the 50 ms simulated after impact and a margin)")
    c.add_argument("--elbow-reference", choices=("appendix2", "wrist"), default="appendix2",
                   help="plane of the elbow CHORD (default: the thesis's appendix2)")
    c.add_argument("--racket", default=None,
                   help="the racket played: preset or .toml file, for the impact point and the trial file (default: "
                        "the template's, lm8-75)")
    c.add_argument("--side", choices=("right", "left"), default="right",
                   help="the hand holding the racket; left: the L markers, mirrored into the model's right arm")
    c.add_argument("--up", choices=("x", "y", "z", "-x", "-y", "-z"), default="z",
                   help="the capture's vertical axis (default z; many systems use y)")
    c.add_argument("--max-gap-frames", type=int, default=10,
                   help="longest gap bridged by a spline, frames (default 10, as the C3D.org samples' header)")
    m = c.add_argument_group("what you measured (else the template trial's values, listed as borrowed)")
    m.add_argument("--ball-speed-in-m-s", type=float, metavar="S", help="inbound ball speed (radar), along the "
                                                                        "template's direction")
    m.add_argument("--ball-velocity-in-m-s", metavar="X,Y,Z", help="inbound ball velocity in the lab (z up)")
    m.add_argument("--ball-speed-out-m-s", type=float, metavar="S", help="outbound ball speed")
    m.add_argument("--ball-velocity-out-m-s", metavar="X,Y,Z", help="outbound ball velocity in the lab (z up)")
    m.add_argument("--contact-time-ms", type=float, metavar="MS", help="ball-string contact time (high-speed video)")
    m.add_argument("--impact-point", metavar="R,C", help="string node struck (else the ball marker's, or template's)")
    m.add_argument("--string-tension-lbs", type=float, metavar="LBS", help="the racket's string tension")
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
    from backhand.capture import impact, opensim, pipeline
    from backhand.cli.destinations import Staged

    paths = _c3d_destinations(args)
    measured = _measured(args)
    cap = pipeline.from_c3d(args.file, static=args.static, subject=args.subject, impact_time_s=args.impact_time,
                            impact_frame=args.impact_frame, window_ms=impact.parse_window(args.window_ms),
                            elbow_reference=args.elbow_reference, racket_name=args.racket or "lm8-75",
                            side=args.side, up=args.up, max_gap_frames=args.max_gap_frames)
    print(f"backhand: impact at frame {cap.impact_frame} ({'detected' if cap.impact_detected else 'given'})",
          file=sys.stderr)
    for marker, methods in cap.gaps.filled.items():
        print(f"backhand: filled {marker}: " + ", ".join(f"{n} frames by {how}" for how, n in methods.items()),
              file=sys.stderr)
    for warning in cap.warnings:
        print(f"backhand: warning: {warning}", file=sys.stderr)
    written = {}
    with Staged() as staged:  # every file or none
        if args.trial_file:
            trial = paths["--trial-file"]
            scratch = staged.folder(trial)
            csv_name = pipeline.write_trial_file(cap, scratch / trial.name, measured=measured,
                                                 subject_file=_player_file(args.subject), folder=trial.parent).name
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
    if args.trial_file:
        from backhand.trials.trial_file import load_trial_file

        own = load_trial_file(paths["--trial-file"], with_motion=False)
        if own.borrowed:
            print(f"backhand: warning: {_borrowed_text(own)}", file=sys.stderr)
        result["borrowed"] = own.borrowed
        result["warnings"] = list(own.capture_warnings) + ([_borrowed_text(own)] if own.borrowed else [])
    # The warnings went to standard error above; the text on standard output is the report alone.
    emit(result, args.json, None if args.json else _capture_text(result))
    return 0


def _capture_text(result: dict) -> str:
    """from-c3d's report as readable lines: what was read, found and written."""
    def number(v) -> str:
        return f"{v:.4g}" if isinstance(v, float) else str(v)

    lines = []
    for key, value in result.items():
        if key == "warnings":
            continue
        if isinstance(value, dict):
            inner = ", ".join(f"{k} {number(v)}" for k, v in value.items()) or "none"
            lines.append(f"{key.replace('_', ' ')}: {inner}")
        elif isinstance(value, list):
            lines.append(f"{key.replace('_', ' ')}: " + (", ".join(number(v) for v in value) or "none"))
        elif isinstance(value, bool):
            lines.append(f"{key.replace('_', ' ')}: {'yes' if value else 'no'}")
        else:
            lines.append(f"{key.replace('_', ' ')}: {number(value)}")
    if result.get("warnings"):
        lines.append(f"{len(result['warnings'])} warnings (on standard error above)")
    return "\n".join(lines)


def _vector(option: str, text: str | None) -> list[float] | None:
    import math

    if text is None:
        return None
    try:
        values = [float(x) for x in text.split(",")]
    except ValueError:
        values = []
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise InputError(option, f"{text!r} is not three numbers X,Y,Z", "e.g. 0,-20,-3 (m/s, lab axes, z up)")
    if math.hypot(*values) > 100:
        raise InputError(option, f"{math.hypot(*values):.4g} m/s is no tennis ball's speed", "give m/s")
    return values


def _measured(args) -> dict:
    """The values the user measured, checked before the capture is read."""
    import math

    from backhand.trials.trial_file import IMPACT_POINTS

    for a, b in (("ball_speed_in_m_s", "ball_velocity_in_m_s"), ("ball_speed_out_m_s", "ball_velocity_out_m_s")):
        if getattr(args, a) is not None and getattr(args, b) is not None:
            raise InputError(f"--{b.replace('_', '-')}", f"given with --{a.replace('_', '-')}", "give one of them")
    bounds = {"ball_speed_in_m_s": (0, 100, "m/s"), "ball_speed_out_m_s": (0, 100, "m/s"),
              "contact_time_ms": (0, 50, "ms"), "string_tension_lbs": (20, 100, "lbs")}
    for key, (low, high, unit) in bounds.items():
        value = getattr(args, key)
        if value is not None and not (math.isfinite(value) and low < value <= high):
            raise InputError(f"--{key.replace('_', '-')}", f"{value:g} {unit} is not a measured value",
                             f"give more than {low:g} and at most {high:g} {unit}")
    if args.impact_point is not None and args.impact_point.replace(" ", "") not in IMPACT_POINTS:
        raise InputError("--impact-point", f"unknown string node {args.impact_point!r}",
                         f"choose one of {'; '.join(IMPACT_POINTS)}")
    measured = {key: getattr(args, key) for key in bounds}
    measured["ball_velocity_in_m_s"] = _vector("--ball-velocity-in-m-s", args.ball_velocity_in_m_s)
    measured["ball_velocity_out_m_s"] = _vector("--ball-velocity-out-m-s", args.ball_velocity_out_m_s)
    measured["impact_point"] = args.impact_point.replace(" ", "") if args.impact_point else None
    if args.racket is not None:
        from backhand.presets.racket import load_racket

        measured["racket"] = load_racket(args.racket).name if args.racket.endswith(".toml") else args.racket
        load_racket(args.racket)  # a preset that exists
    return measured


def _player_file(subject: str | None) -> str | None:
    """The --subject file when it describes a player (a [subject] measurements entry), for the trial file."""
    if subject is None:
        return None
    import tomllib

    try:
        table = tomllib.loads(Path(subject).read_text(encoding="utf-8"))
    except (OSError, tomllib.TOMLDecodeError, UnicodeDecodeError):
        return None  # the marker model's reading already said what is wrong
    return subject if isinstance(table.get("subject"), dict) and "measurements" in table["subject"] else None


def _borrowed_text(trial) -> str:
    """What a written trial file borrowed from its template, and only the options that would
    replace what is still borrowed (a measured speed along the template's direction says so)."""
    from backhand.capture.pipeline import MEASURED_OPTIONS
    from backhand.trials.trial_file import BORROWED_DIRECTION

    direction_only = [p for p in trial.borrowed if BORROWED_DIRECTION in trial.sources.get(p, "")]
    groups: dict[str, list[str]] = {}
    for path in trial.borrowed:
        if path not in direction_only:
            head, _, rest = path.partition(".")
            groups.setdefault(head, []).append(rest)
    parts = []
    if groups:
        parts.append("not measured, borrowed from the template trial: "
                     + "; ".join(f"{head} ({', '.join(rest)})" for head, rest in groups.items()))
    if direction_only:
        parts.append("your measured speed, in the template's direction: " + ", ".join(direction_only))
    # one option per value still borrowed: a speed where nothing was given, a velocity for a direction
    options: dict[str, str] = {}
    for option, path in MEASURED_OPTIONS.items():
        wanted = "velocity" if path in direction_only else "speed"
        if path in trial.borrowed and (path not in options or wanted in option):
            options[path] = f"--{option.replace('_', '-')}"
    fix = f"give what you measured with {', '.join(options.values())}" if options else ""
    return "; ".join(parts + [fix] if fix else parts) + " (docs/own-trial.md)"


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
