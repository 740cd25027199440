"""Checks of integer options that argparse cannot bound (seeds, counts): one clear refusal each."""

from __future__ import annotations

from backhand.errors import InputError
from backhand.presets.run_defaults import SPECS

SEED_MAX = 2**32 - 1  # numpy's seed range


def bounded(option: str, value: int | None, low: int, high: int, what: str) -> None:
    if value is not None and not low <= value <= high:
        raise InputError(option, f"{value} is not {what}", f"give {low} to {high}")


def seed(value: int | None) -> None:
    bounded("--seed", value, 0, SEED_MAX, "a random seed")


ARMS = SPECS["options.arm"].choices
POINT_HELP = "stringbed particle R,C (R row -1 throat..+1 tip, C column -1..1) or 'centre'"
IMPACT_MM_HELP = ("any place on the strings instead of --point: ALONG,ACROSS in mm from the centre particle "
                  "(along towards the tip, across towards column +1), spread over the nearest particles")


def impact_arguments(parser, default_help: str = " (default: the trial's)") -> None:
    """``--point`` and ``--impact-mm``, for every command that strikes the strings somewhere."""
    parser.add_argument("--point", help=POINT_HELP + default_help)
    parser.add_argument("--impact-mm", metavar="ALONG,ACROSS", help=IMPACT_MM_HELP)


ARM_HELP = ("the arm after impact: angle-driven (the thesis's, default) or torque-driven (wrist and forearm answer "
            "the ball, driven by the subject's torque generators; docs/arm.md)")


def arm(value: str | None) -> dict[str, str]:
    """The override an ``--arm`` option makes (none when it is not given)."""
    if value is None:
        return {}
    if value not in ARMS:
        raise InputError("--arm", f"unknown arm {value!r}", f"choose {' or '.join(ARMS)}")
    return {"options.arm": value}


TRIAL_FILE_HELP = ("your own trial: a trial file (e.g. from `motion from-c3d --trial-file`) whose [motion] file "
                   "names its CSV")
SUBJECT_HELP = ("your own player: a subject file naming the measurement, skinfold and strength files, or a bare "
                "measurement file (docs/own-trial.md); default: the trial file's [subject], else the thesis's")


def trial_arguments(parser, default: str | None = None, required: bool = False, what: str = "") -> None:
    """``--trial`` (a bundled trial) or ``--trial-file`` (a user's), never both, and ``--subject``."""
    which = parser.add_mutually_exclusive_group(required=required)
    default_text = f" (default {default})" if default else ""
    which.add_argument("--trial", default=None,
                       help=f"bundled trial: 1, 8, 24, 31, 36 or 56 (reconstructed){default_text}{what}")
    which.add_argument("--trial-file", metavar="FILE.toml", help=TRIAL_FILE_HELP)
    parser.add_argument("--subject", metavar="FILE.toml", help=SUBJECT_HELP)
    parser.set_defaults(trial_default=default)


def load_trial_arg(args, with_motion: bool = True):
    """The trial ``--trial``/``--trial-file`` name (the command's default trial when neither is given)."""
    from backhand.trials.trial_file import load_trial, load_trial_file

    if getattr(args, "trial_file", None):
        return load_trial_file(args.trial_file, with_motion=with_motion)
    number = args.trial if args.trial is not None else getattr(args, "trial_default", None)
    if number is None:
        raise InputError("--trial", "no trial given", "give --trial N or --trial-file FILE.toml")
    return load_trial(number, with_motion=with_motion)


def subject_arg(args, trial=None):
    """The player of ``--subject`` (else the trial file's, else None: the thesis's), loaded and checked."""
    from backhand.simulation.setup import resolve_subject

    return resolve_subject(getattr(args, "subject", None), trial)
