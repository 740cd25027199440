"""``backhand parameters``: every parameter path of a simulation, with value, unit, source and range."""

from __future__ import annotations

from backhand.cli import checks
from backhand.cli.output import emit


def register(subparsers) -> None:
    parser = subparsers.add_parser("parameters", help="every parameter path with its value, unit, source and range")
    checks.trial_arguments(parser, default="36", what=": whose grip and racket to list")
    parser.add_argument("--racket", help="racket preset or .toml file (default: the trial's)")
    parser.add_argument("--json", action="store_true", help="print one JSON object on standard output")
    parser.set_defaults(handler=_parameters)


def _parameters(args) -> int:
    from backhand.presets.ball import load_ball
    from backhand.presets.racket import load_racket
    from backhand.simulation.setup import player_rows
    from backhand.simulation.trial import trial_parameters

    trial = checks.load_trial_arg(args, with_motion=False)
    if args.racket is not None and not args.racket.strip():
        from backhand.errors import InputError

        raise InputError("--racket", "is empty", "give a racket preset name or a .toml file")
    subject = checks.subject_arg(args, trial)
    parameters = trial_parameters(trial, load_racket(args.racket or trial.racket), load_ball())
    rows = player_rows(parameters, subject)
    text = "\n".join(f"{r['path']} = {r['value']} {r['unit']}    range {r['range']}    [{r['source']}]" for r in rows)
    result = {"trial": trial.ref, "subject": subject.name if subject is not None else None, "parameters": rows}
    if trial.borrowed:
        result["borrowed"] = trial.borrowed
    emit(result, args.json, text)
    return 0
