"""``backhand study chapter5|chapter6``: the thesis's component and whole-model results, computed."""

from __future__ import annotations

import sys

from backhand.cli import checks, technique
from backhand.cli.output import emit
from backhand.errors import InputError
from backhand.report.tables import BEGIN, END, compact_ranges, markdown, with_generated


def register(subparsers) -> None:
    study = subparsers.add_parser("study", help="collections of runs: chapter 5 tables, sensitivity studies")
    kinds = study.add_subparsers(dest="study", required=True, parser_class=type(study))
    ch5 = kinds.add_parser("chapter5", help="the chapter 5 component results in the thesis's table shapes")
    ch5.add_argument("--json", action="store_true", help="print one JSON object on standard output")
    ch5.set_defaults(handler=_chapter5)
    ch6 = kinds.add_parser("chapter6", help="the six trials and the sensitivity runs beside chapter 6's tables")
    ch6.add_argument("--tables", metavar="LIST",
                     help="only these tables, comma-separated: trials, points, frame, tension, grip (default all)")
    ch6.add_argument("--trials", metavar="LIST",
                     help="only these rows of the trials table, comma-separated (default 1,8,24,31,36,56)")
    ch6.add_argument("--ensemble", type=int, metavar="N",
                     help="also run N plausible reconstructions of each trial (and impact point) and add each "
                          "loading measure's 5, 50, 95 %% values and whether the thesis's value lies between")
    ch6.add_argument("--seed", type=int, default=0, help="random seed of --ensemble (default 0)")
    ch6.add_argument("--markdown", metavar="FILE.md",
                     help=f"also write the tables into FILE between the lines {BEGIN} and {END} (the text "
                          "outside them is kept), or a new FILE holding only the markers and the tables")
    ch6.add_argument("--arm", help=checks.ARM_HELP)
    ch6.add_argument("--json", action="store_true", help="print one JSON object on standard output")
    ch6.set_defaults(handler=_chapter6)
    where = kinds.add_parser("impact-location", help="the nine stringbed points with the torque-driven arm: forced "
                                                     "wrist flexion, racket rotation in the hand (King 2012, 2017)")
    checks.trial_arguments(where, default="36")
    where.add_argument("--grip", default="loose,normal,tight",
                       help="grip tightnesses, comma-separated (default loose,normal,tight)")
    where.add_argument("--arm", default="torque-driven", help=checks.ARM_HELP.replace("(the thesis's, default)",
                                                                                    "(the thesis's)")
                       + "; default torque-driven")
    where.add_argument("--set", action="append", default=[], metavar="PATH=VALUE", help="as simulate --set")
    where.add_argument("--csv", metavar="FILE.csv", help="also write the table as CSV")
    where.add_argument("--plot", metavar="FILE.png", help="also draw the nine points: forced flexion, racket rotation")
    where.add_argument("--json", action="store_true", help="print one JSON object on standard output")
    where.set_defaults(handler=_impact_location)
    rackets = kinds.add_parser("rackets", help="which racket loads the elbow least: several rackets on one trial and "
                                              "the same impact points, ranked (docs/rackets.md)")
    rackets.add_argument("--rackets", required=True, metavar="A,B,...",
                         help="racket presets or .toml files (e.g. from `backhand racket from-specs`), comma-separated")
    checks.trial_arguments(rackets, default="36")
    rackets.add_argument("--points", metavar="all|R,C;R,C",
                         help="impact points: all nine, or R,C separated by semicolons (default: the trial's)")
    rackets.add_argument("--arm", help=checks.ARM_HELP)
    rackets.add_argument("--set", action="append", default=[], metavar="PATH=VALUE", help="as simulate --set")
    rackets.add_argument("--csv", metavar="FILE.csv", help="also write the rows as CSV")
    rackets.add_argument("--plot", metavar="FILE.png", help="also draw the elbow measures by racket and point")
    rackets.add_argument("--markdown", metavar="FILE.md",
                         help=f"also write the tables into FILE between the lines {BEGIN} and {END} (the text "
                              "outside them is kept), or a new FILE holding only the markers and the tables")
    rackets.add_argument("--json", action="store_true", help="print one JSON object on standard output")
    rackets.set_defaults(handler=_rackets)
    technique.register_study(kinds)
    rebuild = kinds.add_parser("table-5-1", help="the thesis's four rackets rebuilt from their spec sheet (Table "
                                                 "5.1) against the laboratory presets, with clamped impacts")
    rebuild.add_argument("--speed", type=float, default=25.0, help="clamped-impact speed, m/s (default 25)")
    rebuild.add_argument("--json", action="store_true", help="print one JSON object on standard output")
    rebuild.set_defaults(handler=_table_5_1)


def _chapter5(args) -> int:
    from backhand.studies import chapter5

    tables = chapter5.all_tables()
    parts = []
    for key, value in tables.items():
        if isinstance(value, dict):
            for name, rows in value.items():
                parts.append(f"### {key}: {name}\n\n{markdown(rows)}\n")
        else:
            parts.append(f"### {key}\n\n{markdown(value)}\n")
    emit(tables, args.json, "\n".join(parts))
    return 0


def _list(option: str, text: str | None) -> list[str] | None:
    if text is None:
        return None
    items = [item.strip() for item in text.split(",")]
    if not all(items):
        raise InputError(option, f"{text!r} has an empty item", "give names separated by single commas")
    return items


def _trial_numbers(text: str | None) -> list[int] | None:
    items = _list("--trials", text)
    if items is None:
        return None
    try:
        return [int(item) for item in items]
    except ValueError:
        raise InputError("--trials", f"{text!r} is not a list of trial numbers", "e.g. --trials 8,36") from None


def _command_line(args) -> str:
    parts = ["backhand study chapter6"]
    for option in ("tables", "trials", "ensemble", "arm"):
        if getattr(args, option) is not None:
            parts.append(f"--{option} {getattr(args, option)}")
    if args.ensemble is not None:
        parts.append(f"--seed {args.seed}")
    if args.markdown is not None:
        parts.append("--markdown FILE")
    return " ".join(parts)


def chapter6_markdown(tables: dict, command: str, ensemble: dict | None = None) -> str:
    """The generated part of docs/chapter6-comparison.md: how it was made, what the added columns
    mean, and the tables (ensemble triples folded into "p5 / p50 / p95" cells)."""
    from backhand.studies.chapter6 import ENSEMBLE_NOTE

    lines = [f"Generated by `{command}`; a new run replaces everything between the two marker comments "
             "and keeps the text outside them.", "", "`thesis_*`: the thesis's values."]
    if any("worst_strength_ratio" in row for rows in tables.values() for row in rows):
        lines[-1] += (" `worst_strength_movement`, `worst_strength_ratio`, "
             "`worst_strength_time_ms`: the joint movement whose net torque came nearest to (or furthest past) "
             "the subject's maximum voluntary torque (6.2.5; shoulder ratios are lower bounds, n/a: torque "
             "where the subject has no strength); `movements_over_limit`: how many of the 14 checked movements "
             "went past it.")
    if ensemble is not None:
        lines += ["", f"Ensemble ({ensemble['members']} members, seed {ensemble['seed']}): {ENSEMBLE_NOTE}."]
    for name, rows in tables.items():
        lines += ["", f"### {name}", "", markdown(compact_ranges(rows))]
    return "\n".join(lines) + "\n"


def _chapter6(args) -> int:
    from backhand.cli.destinations import Staged, check_file
    from backhand.studies import chapter6

    # Everything is checked before the first run.
    checks.seed(args.seed)
    checks.bounded("--ensemble", args.ensemble, 1, 1000, "an ensemble size")
    tables, trials = _list("--tables", args.tables), _trial_numbers(args.trials)
    chapter6.check_selection(tables, trials)
    arm = checks.arm(args.arm).get("options.arm", "angle-driven")
    target = check_file("--markdown", args.markdown, ("md",))
    document = None
    if target is not None and target.exists():
        document = target.read_text(encoding="utf-8")
        with_generated(document, "", "--markdown")  # the markers are there

    from tqdm import tqdm

    bar = tqdm(total=chapter6.run_count(tables, trials), desc="study chapter6", unit="row", file=sys.stderr,
               disable=None, leave=False)
    try:
        result = chapter6.all_tables(tables, trials, args.ensemble, args.seed,
                                     progress=lambda label: (bar.set_postfix_str(label), bar.update()), arm=arm)
    finally:
        bar.close()
    ensemble = None if args.ensemble is None else {"members": args.ensemble, "seed": args.seed,
                                                   "note": chapter6.ENSEMBLE_NOTE}
    text = chapter6_markdown(result, _command_line(args), ensemble)
    if target is not None:
        # Read again: a long run must not undo edits made to the text around the markers meanwhile.
        document = target.read_text(encoding="utf-8") if target.exists() else None
        with Staged() as staged:
            staged.path(target).write_text(with_generated(document, text), encoding="utf-8")
    emit({**result, **({"ensemble": ensemble} if ensemble else {})}, args.json, text.rstrip("\n"))
    return 0


def _study_trial(args):
    """The study's trial: a bundled one by number (checked as before) or a user's trial file."""
    from backhand.studies import impact_location

    if args.trial_file:
        return checks.load_trial_arg(args)
    from backhand.trials.trial_file import load_trial

    return load_trial(impact_location.check_trial(args.trial if args.trial is not None else args.trial_default))


def _impact_location(args) -> int:
    from backhand.cli.destinations import Staged, check_file
    from backhand.presets import parse_assignments
    from backhand.studies import impact_location

    arm = checks.arm(args.arm)
    grips = impact_location.check_grips(_list("--grip", args.grip))
    overrides = parse_assignments(args.set) | arm
    trial = _study_trial(args)
    subject = checks.subject_arg(args, trial)
    target = check_file("--csv", args.csv, ("csv",))
    figure = check_file("--plot", args.plot, ("png", "pdf", "svg"))
    from tqdm import tqdm

    bar = tqdm(total=impact_location.run_count(grips), desc="study impact-location", unit="run", file=sys.stderr,
               disable=None, leave=False)
    try:
        result = impact_location.study(trial, grips, overrides, subject=subject,
                                       progress=lambda label: (bar.set_postfix_str(label), bar.update()))
    finally:
        bar.close()
    with Staged() as staged:
        if target is not None:
            import pandas as pd

            pd.DataFrame(result["rows"]).to_csv(staged.path(target), index=False)
        if figure is not None:
            from backhand.report.plots import impact_location_figure

            impact_location_figure(result, staged.path(figure))
    header = (f"trial {result['trial']}, {result['arm']} arm; {result['below_long_axis']['note']}\n"
              "forced flexion: beyond the same arm without the ball, over 30 ms; King 2017: 11-32 deg one ball "
              "diameter below the long axis")
    emit(result, args.json, header + "\n\n" + markdown(result["rows"]))
    return 0


def _rackets(args) -> int:
    from backhand.cli.destinations import Staged, check_file
    from backhand.presets import parse_assignments
    from backhand.studies import rackets

    names = rackets.check_rackets(_list("--rackets", args.rackets))
    points = rackets.parse_points(args.points)
    trial = _study_trial(args)
    subject = checks.subject_arg(args, trial)
    overrides = parse_assignments(args.set) | checks.arm(args.arm)
    if any(path.startswith("racket.") for path in overrides):
        raise InputError("--set", "racket.* paths would change every racket alike",
                         "write the change into a racket file instead")
    table = check_file("--csv", args.csv, ("csv",))
    figure = check_file("--plot", args.plot, ("png", "pdf", "svg"))
    target = check_file("--markdown", args.markdown, ("md",))
    if target is not None and target.exists():
        with_generated(target.read_text(encoding="utf-8"), "", "--markdown")  # the markers are there
    from tqdm import tqdm

    runs = len(names) * (len(points) if points else 1)
    bar = tqdm(total=runs, desc="study rackets", unit="run", file=sys.stderr, disable=None, leave=False)
    try:
        result = rackets.study(names, trial, points, overrides, subject=subject,
                               progress=lambda label: (bar.set_postfix_str(label), bar.update()))
    finally:
        bar.close()
    which = f"--trial-file {args.trial_file}" if args.trial_file else f"--trial {trial.number}"
    command = " ".join(["backhand study rackets", f"--rackets {args.rackets}", which]
                       + ([f"--subject {args.subject}"] if args.subject else [])
                       + ([f"--points {args.points}"] if args.points else [])
                       + ([f"--arm {args.arm}"] if args.arm else []) + [f"--set {s}" for s in args.set])
    text = rackets_markdown(result, command)
    with Staged() as staged:
        if table is not None:
            import pandas as pd

            pd.DataFrame(result["rows"]).to_csv(staged.path(table), index=False)
        if figure is not None:
            from backhand.report.racket_plots import rackets_figure

            rackets_figure(result, staged.path(figure))
        if target is not None:
            document = target.read_text(encoding="utf-8") if target.exists() else None
            staged.path(target).write_text(with_generated(document, text), encoding="utf-8")
    emit(result, args.json, text.rstrip("\n"))
    return 0


def _table_5_1(args) -> int:
    from backhand.studies import table_5_1

    result = {"parameters": table_5_1.parameter_rows(), "impacts": table_5_1.impact_rows(args.speed),
              "speed_m_s": args.speed}
    text = (f"### parameters\n\n{markdown(result['parameters'])}\n\n### clamped impacts at {args.speed:g} m/s\n\n"
            f"{markdown(result['impacts'])}")
    emit(result, args.json, text)
    return 0


def rackets_markdown(result: dict, command: str) -> str:
    """The generated part of a document: how it was made, the rackets, the ranking and the rows."""
    lines = [f"Generated by `{command}`; a new run replaces everything between the two marker comments and keeps "
             "the text outside them.", "",
             f"Trial {result['trial']} ({result['arm']} arm), points {', '.join(result['points'])}. Rank 1: the "
             "least peak internal elbow force (MIJF) at that point; `rank_mpst`, `rank_mfet`: by the size of the "
             "pronation-supination and flexion-extension torque peaks.", "", "### rackets", "",
             markdown(result["rackets"]), "", "### overall", "", markdown(result["overall"]), "", "### rows", "",
             markdown(result["rows"])]
    return "\n".join(lines) + "\n"
