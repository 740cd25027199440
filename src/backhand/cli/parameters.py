"""``backhand parameters``: every parameter path of a simulation, with value, unit, source and range."""

from __future__ import annotations

from backhand.cli.output import emit


def register(subparsers) -> None:
    parser = subparsers.add_parser("parameters", help="every parameter path with its value, unit, source and range")
    parser.add_argument("--trial", default="36", help="bundled trial whose grip and racket to list (default 36)")
    parser.add_argument("--racket", help="racket preset or .toml file (default: the trial's)")
    parser.add_argument("--json", action="store_true", help="print one JSON object on standard output")
    parser.set_defaults(handler=_parameters)


def _parameters(args) -> int:
    from backhand.motion.trials import load_trial
    from backhand.parameters.ball import load_ball
    from backhand.parameters.racket import load_racket
    from backhand.simulation.trial import trial_parameters

    trial = load_trial(args.trial, with_motion=False)
    if args.racket is not None and not args.racket.strip():
        from backhand.errors import InputError

        raise InputError("--racket", "is empty", "give a racket preset name or a .toml file")
    rows = trial_parameters(trial, load_racket(args.racket or trial.racket), load_ball()).rows()
    text = "\n".join(f"{r['path']} = {r['value']} {r['unit']}    range {r['range']}    [{r['source']}]" for r in rows)
    emit({"trial": trial.number, "parameters": rows}, args.json, text)
    return 0
