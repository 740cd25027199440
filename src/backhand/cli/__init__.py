"""The ``backhand`` command.

One module per command group, each exposing ``register(subparsers)``; this module stays a thin
dispatcher. With ``--json`` a command prints exactly one JSON object on standard output; logs and
progress bars go to standard error.
"""

from __future__ import annotations

import argparse
import re
import sys

from backhand import __version__
from backhand.cli import (
    animate,
    bench,
    experiment,
    identify,
    motion,
    parameters,
    presets,
    regenerate,
    simulate,
    study,
    subject,
)
from backhand.errors import InputError

COMMAND_MODULES = (presets, parameters, experiment, subject, simulate, animate, motion, study, bench, regenerate,
                   identify)


class _Parser(argparse.ArgumentParser):
    """argparse that reports usage errors as one line and exit status 2."""

    def error(self, message):
        self.exit(2, f"backhand: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="backhand", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"backhand {__version__}")
    subparsers = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for module in COMMAND_MODULES:
        module.register(subparsers)
    return parser


def _joined_negative_values(argv: list[str]) -> list[str]:
    """``--point -1,0`` and ``--angle -20`` as ``--point=-1,0``: argparse would read a value that
    starts with a dash as an option."""
    out: list[str] = []
    for arg in argv:
        if out and out[-1].startswith("--") and "=" not in out[-1] and re.match(r"^-(\d|\.\d)", arg):
            out[-1] = f"{out[-1]}={arg}"
        else:
            out.append(arg)
    return out


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(_joined_negative_values(sys.argv[1:] if argv is None else list(argv)))
    try:
        return int(args.handler(args) or 0)
    except InputError as exc:
        print(f"backhand: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("backhand: interrupted", file=sys.stderr)
        return 130


