"""``backhand design racket``: the racket, within the rules and the envelope of real rackets, that
loads the elbow least at a ball-speed floor (docs/racket-design.md)."""

from __future__ import annotations

import json
import math
import sys

from backhand.cli import checks
from backhand.errors import InputError

OUTPUTS = ("specs.toml", "racket.toml", "pareto.csv", "pareto.png", "sensitivities.csv", "nearest.csv",
           "evaluations.csv", "design.json")


def register(subparsers) -> None:
    from backhand.studies.design.search import DEFAULT_BUDGET

    design = subparsers.add_parser("design", help="search racket specs for the least elbow load "
                                   "(docs/racket-design.md)")
    kinds = design.add_subparsers(dest="design_command", required=True, parser_class=type(design))
    cmd = kinds.add_parser("racket", help="the spec sheet that loads the elbow least at a ball-speed floor, within "
                           "the ITF's rules and the envelope of real rackets")
    checks.trial_arguments(cmd, default="36", what=": the swing every design is struck in")
    cmd.add_argument("--objective", default="mijf_n", metavar="KEY", help="any numeric key of a run's summary, its "
                     "size minimised (default mijf_n); with --players its sum over the session's strokes")
    cmd.add_argument("--min-ball-speed", type=float, required=True, metavar="M_S",
                     help="the ball-speed floor (m/s): a design must send the ball off at least this fast")
    cmd.add_argument("--out", required=True, metavar="DIR", help="write specs.toml, racket.toml, the Pareto front "
                     "(pareto.csv, pareto.png), sensitivities.csv, nearest.csv, evaluations.csv, design.json and "
                     "the journal here")
    cmd.add_argument("--within", default="itf,twu", help="limits: itf (ITF Rules of Tennis, Appendix II), twu (the "
                     "envelope of Tennis Warehouse University's measured rackets); default itf,twu")
    cmd.add_argument("--arm", default="torque-driven", help=checks.ARM_HELP.replace("(the thesis's, default)",
                                                                                     "(the thesis's)")
                     + "; default torque-driven")
    checks.impact_arguments(cmd)
    cmd.add_argument("--players", help="a session instead of one impact: player levels or CSVs of places (as "
                     "`backhand session`); the objective is summed over their strokes")
    cmd.add_argument("--strokes", type=int, default=16, help="with --players: strokes per player, the same places "
                     "for every design (default 16)")
    cmd.add_argument("--patterns", help="string patterns to choose from (default 16x18,16x19,16x20,18x20)")
    cmd.add_argument("--set", action="append", default=[], metavar="PATH=VALUE",
                     help="a fixed override of every run (not racket.*: the design sets the racket)")
    cmd.add_argument("--budget", type=int, default=DEFAULT_BUDGET, help=f"evaluations for the search, in whole "
                     f"generations of 18 (default {DEFAULT_BUDGET}, a minute or so on two cores; --resume with a "
                     "larger one carries on)")
    cmd.add_argument("--seed", type=int, default=1, help="the optimiser's (and the session's places') seed "
                     "(default 1)")
    cmd.add_argument("--resume", action="store_true", help="continue the run whose journal is in --out, "
                     "repeating no finished evaluation")
    cmd.add_argument("--json", action="store_true", help="print one JSON object on standard output")
    cmd.set_defaults(handler=_design)


def _numbers(args) -> None:
    """The options a user types as numbers, refused before anything is read."""
    from backhand.studies.design.search import MAX_BUDGET

    if not (math.isfinite(args.min_ball_speed) and 0 < args.min_ball_speed < 80):
        raise InputError("--min-ball-speed", f"{args.min_ball_speed:g} m/s is not a ball speed", "give 0 to 80 m/s")
    checks.seed(args.seed)
    checks.bounded("--budget", args.budget, 18, MAX_BUDGET, "an evaluation budget")
    checks.bounded("--strokes", args.strokes, 1, 1000, "a number of strokes")


def _task(args, trial):
    from backhand.presets import parse_assignments
    from backhand.studies.design import evaluate, space

    arm = checks.arm(args.arm)["options.arm"]
    overrides = parse_assignments(args.set)
    racket_paths = [k for k in overrides if k.startswith("racket.")]
    if racket_paths:
        raise InputError("--set", f"{racket_paths[0]} is the design's to choose", "leave racket.* paths out")
    if args.point is not None and args.impact_mm is not None:
        raise InputError("--point", "both --point and --impact-mm were given", "give one of them")
    players = tuple(p.strip() for p in (args.players or "").split(",") if p.strip())
    if players:
        from backhand.studies.session import resolve_players

        resolve_players(list(players))
        if args.point is not None or args.impact_mm is not None:
            raise InputError("--players", "a session strikes where its players hit", "leave out --point/--impact-mm")
    return evaluate.Task(
        objective=args.objective.strip(), min_ball_speed=args.min_ball_speed,
        trial=None if args.trial_file else str(trial.number), trial_file=args.trial_file, subject=args.subject,
        arm=arm, point=args.point, impact_mm=args.impact_mm, players=players, strokes=args.strokes,
        seed=args.seed, overrides=tuple(sorted(overrides.items())), within=space.parse_within(args.within),
        patterns=space.parse_patterns(args.patterns), rules=evaluate.rules_stamp())


def _design(args) -> int:
    from tqdm import tqdm

    from backhand.cli.destinations import check_folder
    from backhand.studies.design import run_design

    _numbers(args)
    folder = check_folder("--out", args.out)
    trial = checks.load_trial_arg(args)
    checks.subject_arg(args, trial)
    task = _task(args, trial)
    bar = tqdm(total=None, desc="design", unit="run", file=sys.stderr, disable=None)
    best = [math.inf]

    def progress(entry: dict) -> None:
        if entry.get("kind") == "design" and entry["status"] == "ok" \
                and entry["ball_speed_out_m_s"] >= task.min_ball_speed:
            best[0] = min(best[0], entry["objective"])
        bar.set_postfix_str(f"best {best[0]:.4g}", refresh=False)
        bar.update()

    try:
        report = run_design(task, folder, budget=args.budget, seed=args.seed, resume=args.resume, progress=progress)
    finally:
        bar.close()
    _write(report, folder)
    report["out"] = str(folder)
    report["outputs"] = {name: str(folder / name) for name in OUTPUTS}
    from backhand.cli.output import emit

    emit(report, args.json, _text(report))
    return 0


def _write(report: dict, folder) -> None:
    """Every output of the run, staged and moved in together (the journal stays as it was appended)."""
    import pandas as pd

    from backhand.cli.destinations import Staged
    from backhand.rackets.files import convert, preset_text
    from backhand.report.design_plots import pareto_figure
    from backhand.studies.design.search import Journal

    best = report["best"]
    entries = Journal(folder, report["task"]["fingerprint"], resume=True).done.values()
    with Staged() as staged:
        staged.path(folder / "specs.toml").write_text(spec_sheet(report), encoding="utf-8")
        converted = convert({"name": "design", "strung": True, **best["specs"]},
                            allow_non_itf="itf" not in report["task"]["within"])
        staged.path(folder / "racket.toml").write_text(preset_text(converted), encoding="utf-8")
        pd.DataFrame([_flat(p) for p in report["pareto"]]).to_csv(staged.path(folder / "pareto.csv"), index=False)
        pd.DataFrame(report["sensitivities"]).to_csv(staged.path(folder / "sensitivities.csv"), index=False)
        pd.DataFrame(report["nearest"]).to_csv(staged.path(folder / "nearest.csv"), index=False)
        pd.DataFrame([_flat(e) for e in entries]).to_csv(staged.path(folder / "evaluations.csv"), index=False)
        designs = [e for e in entries if e.get("kind") == "design" and e["status"] == "ok"]
        pareto_figure(report, designs, staged.path(folder / "pareto.png"))
        staged.path(folder / "design.json").write_text(json.dumps(report, indent=1, allow_nan=False))


def spec_sheet(report: dict) -> str:
    """The best design as a spec sheet for ``backhand racket from-specs --from``."""
    from backhand.trials.trial_file import toml_value

    best, task = report["best"], report["task"]
    where = f"trial {task['trial'] or task['trial_file']}, {task['arm']} arm" + (
        f", players {','.join(task['players'])}" if task["players"] else "")
    lines = [f"# The best design of `backhand design racket` ({where}): |{task['objective']}| "
             f"{best['objective']:.6g} at a ball speed of {best['ball_speed_out_m_s']:.4g} m/s (floor "
             f"{task['min_ball_speed_m_s']:g} m/s), within {', '.join(task['within'])}.",
             "# Build it: backhand racket from-specs --from specs.toml --out my-design.toml (racket.toml beside "
             "this file is that preset).", "[specs]", 'name = "design"', "strung = true"]
    lines += [f"{k} = {toml_value(v) if isinstance(v, str) else repr(float(v))}" for k, v in best["specs"].items()]
    return "\n".join(lines) + "\n"


def _flat(entry: dict) -> dict:
    out = {k: v for k, v in entry.items() if k not in ("specs", "values")}
    out |= {f"spec_{k}": v for k, v in entry.get("specs", {}).items()}
    out |= {f"value_{k}": v for k, v in entry.get("values", {}).items()}
    return out


def _text(report: dict) -> str:
    from backhand.report.tables import markdown

    best, task = report["best"], report["task"]
    specs = ", ".join(f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}" for k, v in best["specs"].items())
    refs = [{"racket": r["racket"], "objective": r["objective"], "ball_speed_out_m_s": r["ball_speed_out_m_s"],
             "design_objective": r["design_objective"], "lower_percent": r["objective_lower_percent"]}
            for r in report["against_references"]]
    near = [{k: r[k] for k in ("code", "racket", "distance_sd")} for r in report["nearest"][:3]]
    return (f"best |{task['objective']}| {best['objective']:.4g} at {best['ball_speed_out_m_s']:.3f} m/s (floor "
            f"{task['min_ball_speed_m_s']:g}): {specs}\n"
            f"{report['evaluations']} evaluations ({report['new_evaluations']} new, {report['resumed_evaluations']} "
            f"from the journal), {report['wall_s']:.0f} s -> {report['out']}\n\n"
            f"the thesis's rackets on the same run, and the front's lowest at their ball speed or faster:\n\n"
            f"{markdown(refs)}\n\nnearest real rackets:\n\n{markdown(near)}")
