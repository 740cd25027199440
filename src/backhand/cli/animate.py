"""``backhand animate``: a stick-figure animation of a trial from above, behind and the side."""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

from backhand.cli import checks


def register(subparsers) -> None:
    cmd = subparsers.add_parser("animate", help="stick-figure animation of a trial in three views (GIF or MP4)")
    checks.trial_arguments(cmd, what="; with --from, which run of the folder (its number or name)")
    checks.impact_arguments(cmd)
    cmd.add_argument("--racket", help="racket preset or .toml file (default: the trial's)")
    cmd.add_argument("--set", action="append", default=[], metavar="PATH=VALUE",
                     help="override a parameter by path, as for simulate")
    cmd.add_argument("--end-ms", type=float, default=50.0, help="simulated time after impact (default 50)")
    cmd.add_argument("--arm", help=checks.ARM_HELP)
    cmd.add_argument("--from", dest="source", metavar="DIR",
                     help="draw the run that `simulate --out DIR` wrote instead of simulating")
    cmd.add_argument("--views", default="above,behind,side", help="comma list of above, behind, side (default all)")
    cmd.add_argument("--speed", type=float, default=0.02,
                     help="playback speed as a fraction of real time (default 0.02: 1/50)")
    cmd.add_argument("--dpi", type=int, default=80, help="pixels per inch of the frames (default 80)")
    cmd.add_argument("--out", required=True, metavar="FILE", help="FILE.gif (Pillow) or FILE.mp4 (needs ffmpeg)")
    cmd.add_argument("--json", action="store_true", help="print one JSON object on standard output")
    cmd.set_defaults(handler=_animate)


def _animate(args) -> int:
    from backhand.cli.destinations import check_file
    from backhand.cli.output import emit
    from backhand.errors import InputError

    out = check_file("--out", args.out, ("gif", "mp4"))  # before any computing or drawing import: a real write probe
    from backhand.report import animate

    animate.check_destination(out)  # and MP4 needs ffmpeg
    views = animate.parse_views(args.views)
    if not (math.isfinite(args.speed) and 0 < args.speed <= 1):
        raise InputError("--speed", f"{args.speed:g} is not a playback speed", "give a fraction of real time in (0, 1]")
    if not 20 <= args.dpi <= 300:
        raise InputError("--dpi", f"{args.dpi} is outside 20..300", "give e.g. 80 (README size) or 150")
    started = time.perf_counter()
    if args.source:
        if args.point or args.impact_mm or args.set or args.arm or args.end_ms != 50.0 or args.subject \
                or args.trial_file or args.racket:
            raise InputError("--from", "a finished run cannot take --point, --impact-mm, --racket, --set, --arm, "
                             "--end-ms, --subject or --trial-file", "drop them, or simulate afresh instead of --from")
        run = animate.run_from_folder(Path(args.source), args.trial)
    else:
        if args.trial is None and args.trial_file is None:
            raise InputError("--trial", "no trial given",
                             "give --trial N, --trial-file FILE.toml, or --from DIR to draw a written run")
        from backhand.presets import parse_assignments
        from backhand.simulation.trial import prepare, simulate

        trial = checks.load_trial_arg(args)
        setup = prepare(trial, racket=args.racket, point=args.point, impact_mm=args.impact_mm,
                        overrides=parse_assignments(args.set) | checks.arm(args.arm),
                        end_ms=args.end_ms, subject=checks.subject_arg(args, trial))
        print(f"backhand: simulating trial {trial.label} ...", file=sys.stderr)  # after the inputs are checked
        run = animate.run_from_result(setup, simulate(setup))
    simulate_s = time.perf_counter() - started
    print(f"backhand: drawing {len(run.series)} samples ...", file=sys.stderr)
    facts = animate.write_animation(run, out, views, args.speed, args.dpi)
    facts.update({"title": run.title, "simulate_s": simulate_s if not args.source else 0.0,
                  "from": args.source})
    for note in facts["notes"]:
        print(f"backhand: note: {note}", file=sys.stderr)
    text = (f"{facts['animation']}: {facts['frames']} frames, {facts['width_px']}x{facts['height_px']} px, "
            f"{facts['playback_s']:.2f} s at 1/{1 / facts['playback_speed']:.0f} of real time "
            f"(rendered in {facts['render_s']:.1f} s)")
    emit(facts, args.json, text)
    return 0
