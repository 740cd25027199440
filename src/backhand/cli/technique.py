"""`backhand study technique` and `backhand optimise technique` (docs/technique.md)."""

from __future__ import annotations

import sys

from backhand.cli import checks
from backhand.cli.output import emit
from backhand.errors import InputError

OPTIMISE_ARM = "torque-driven"  # the wrist must be free to answer the ball for technique to matter
MAX_BUDGET = 100_000  # evaluations: a day of runs on two cores


def register_study(kinds) -> None:
    """`study technique`, added to the `study` command's kinds."""
    cmd = kinds.add_parser("technique", help="each technique variable changed alone (wrist, elbow, forearm, grip, "
                                             "timing): loads, ball, strength margin (docs/technique.md)")
    checks.trial_arguments(cmd, default="36")
    cmd.add_argument("--arm", help=checks.ARM_HELP + "; default torque-driven")
    cmd.add_argument("--variables", metavar="A,B,...", help="technique variables (default: all)")
    cmd.add_argument("--steps", type=int, default=5, help="values per variable over its range (default 5)")
    cmd.add_argument("--point", help="impact point R,C (default: the trial's)")
    cmd.add_argument("--set", action="append", default=[], metavar="PATH=VALUE", help="as simulate --set")
    cmd.add_argument("--csv", metavar="FILE.csv", help="also write the rows as CSV")
    cmd.add_argument("--plot", metavar="FILE.png", help="also draw a tornado figure of the elbow force (MIJF)")
    cmd.add_argument("--json", action="store_true", help="print one JSON object on standard output")
    cmd.set_defaults(handler=_study)


def register(subparsers) -> None:
    top = subparsers.add_parser("optimise", help="search for what spares the elbow: technique (docs/technique.md)")
    kinds = top.add_subparsers(dest="kind", required=True)
    cmd = kinds.add_parser("technique", help="the technique within the player's strength that minimises a load at "
                                             "the same ball speed; written as a trial file")
    checks.trial_arguments(cmd, default="36")
    cmd.add_argument("--objective", default="mijf_n", help="the summary key to minimise (default mijf_n)")
    cmd.add_argument("--keep", default="ball_speed", help="kept within tolerance: ball_speed, ball_direction "
                                                          "(comma list; default ball_speed)")
    cmd.add_argument("--variables", metavar="A,B,...", help="technique variables searched (default: the wrist's "
                                                           "angle and rate, the elbow's angle, the forearm's rate, "
                                                           "the grip force)")
    cmd.add_argument("--arm", help=checks.ARM_HELP + f"; default {OPTIMISE_ARM}")
    cmd.add_argument("--point", help="impact point R,C (default: the trial's)")
    cmd.add_argument("--set", action="append", default=[], metavar="PATH=VALUE", help="as simulate --set")
    cmd.add_argument("--budget", type=int, default=60, help="evaluations (runs) at most, about (default 60)")
    cmd.add_argument("--seed", type=int, default=0, help="the search's seed (default 0)")
    cmd.add_argument("--out", required=True, metavar="FILE.toml",
                     help="the best technique as a trial file (its motion CSV beside it); a journal of every "
                          "evaluation beside it lets an interrupted run resume")
    cmd.add_argument("--resume", action="store_true", help="go on from the journal beside --out")
    cmd.add_argument("--json", action="store_true", help="print one JSON object on standard output")
    cmd.set_defaults(handler=_optimise)


def _base(args):
    from backhand.presets import parse_assignments
    from backhand.simulation.setup import prepare

    trial = checks.load_trial_arg(args)
    subject = checks.subject_arg(args, trial)
    overrides = parse_assignments(args.set) | checks.arm(args.arm or OPTIMISE_ARM)
    return prepare(trial, point=args.point, overrides=overrides, subject=subject)


def _bar(total: int, label: str):
    from tqdm import tqdm

    return tqdm(total=total, desc=label, unit="run", file=sys.stderr, disable=None, leave=False)


def _study(args) -> int:
    from backhand.cli.destinations import Staged, check_file
    from backhand.technique.study import TORNADO_KEYS, run_study, tornado_figure
    from backhand.technique.variables import VARIABLES, parse_names

    names = parse_names(args.variables, VARIABLES)
    table = check_file("--csv", args.csv, ("csv",))
    figure = check_file("--plot", args.plot, ("png", "pdf", "svg"))
    if not 2 <= args.steps <= 21:
        raise InputError("--steps", f"{args.steps} values per variable", "give 2 to 21")
    base = _base(args)
    bar = _bar(len(names) * args.steps, "study technique")
    try:
        result = run_study(base, names, steps=args.steps, progress=bar.update)
    finally:
        bar.close()
    result |= {"trial": base.trial.ref, "arm": base.parameters["options.arm"], "point": f"{base.point[0]},"
               f"{base.point[1]}"}
    with Staged() as staged:
        if table is not None:
            import pandas as pd

            pd.DataFrame(result["rows"]).to_csv(staged.path(table), index=False)
        if figure is not None:
            tornado_figure(result, TORNADO_KEYS[0], staged.path(figure))
    emit(result, args.json, _study_text(result))
    return 0


def _study_text(result: dict) -> str:
    from backhand.technique.variables import VARIABLES

    lines = [f"trial {result['trial']}, {result['arm']} arm, point {result['point']}: the trial's own swing "
             f"MIJF {result['reference']['mijf_n']:.4g} N, ball {result['reference']['ball_speed_out_m_s']:.4g} m/s"]
    for row in result["rows"]:
        sign = "" if VARIABLES[row["variable"]].kind == "parameter" else "+"
        head = f"  {row['variable']} {row['value']:{sign}g} {row['unit']}:"
        if "refused" in row:
            lines.append(f"{head} refused ({row['refused']})")
            continue
        tendon = (f", ECRB eccentric work {row['ecrb_eccentric_work_j']:.3g} J"
                  if row.get("ecrb_eccentric_work_j") is not None else "")
        lines.append(f"{head} MIJF {row['mijf_n']:.4g} N{tendon}, ball {row['ball_speed_out_m_s']:.4g} m/s, "
                     f"strength margin {row['strength_margin']:.2f}")
    return "\n".join(lines)


def _optimise(args) -> int:
    from pathlib import Path

    from backhand.cli.destinations import Staged, check_file
    from backhand.simulation.trial import simulate
    from backhand.technique import starting_values, technique_setup
    from backhand.technique.optimise import Journal, optimise, parse_keep
    from backhand.technique.study import evaluate, numeric
    from backhand.technique.variables import DEFAULT_OPTIMISED, parse_names
    from backhand.technique.write import technique_trial_files

    out = check_file("--out", args.out, ("toml",))
    names = parse_names(args.variables, DEFAULT_OPTIMISED)
    keep = parse_keep(args.keep)
    if not 2 * len(names) + 2 <= args.budget <= MAX_BUDGET:
        raise InputError("--budget", f"{args.budget} evaluations for {len(names)} variables",
                         f"give {2 * len(names) + 2} to {MAX_BUDGET}")
    if not 0 <= args.seed < 2 ** 32:
        raise InputError("--seed", f"{args.seed} is not a seed", "give 0 to 4294967295")
    journal_path = Path(out).with_name(Path(out).stem + "-journal.jsonl")
    if journal_path.exists() and not args.resume:
        raise InputError("--out", f"{journal_path} holds an earlier optimisation",
                         "give --resume to go on with it, or remove it to start again")
    base = _base(args)
    reference = numeric(simulate(base).summary)
    journal_path.parent.mkdir(parents=True, exist_ok=True)
    journal = Journal(journal_path)
    bar = _bar(args.budget, "optimise technique")
    try:
        found = optimise(lambda changes: evaluate(base, changes, reference, simulate), names, args.objective,
                         reference, keep, start=starting_values(base, names), budget=args.budget, seed=args.seed,
                         journal=journal, progress=bar.update)
    finally:
        bar.close()
    best = technique_setup(base, found["changes"])
    summary = simulate(best.setup).summary
    with Staged() as staged:
        for destination, text in technique_trial_files(
                best, out, f"optimise technique --objective {args.objective} --keep {args.keep}").items():
            staged.path(destination).write_text(text, encoding="utf-8")
    changes = {n: round(v, 6) for n, v in found["changes"].items()}
    result = {"best": summary, "changes": changes, "evaluations": found["evaluations"],
              "new_evaluations": found["new_evaluations"], "objective": args.objective,
              "objective_before": reference[args.objective], "objective_after": summary[args.objective],
              "ball_speed_before_m_s": reference["ball_speed_out_m_s"],
              "ball_speed_after_m_s": summary["ball_speed_out_m_s"], "out": str(out), "journal": str(journal_path)}
    text = (f"{args.objective}: {reference[args.objective]:.4g} -> {summary[args.objective]:.4g}, ball "
            f"{reference['ball_speed_out_m_s']:.4g} -> {summary['ball_speed_out_m_s']:.4g} m/s, after "
            f"{found['evaluations']} evaluations; changes: "
            + ", ".join(f"{n} {v:+.3g}" for n, v in changes.items()) + f"\nwritten: {out}")
    emit(result, args.json, text)
    return 0
