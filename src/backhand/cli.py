"""The ``backhand`` command.

Each area of the package registers its own sub-commands through a ``register(subparsers)``
function, so this module stays a thin dispatcher. With ``--json`` a command prints exactly one
JSON object on standard output; logs and progress bars go to standard error.
"""

from __future__ import annotations

import argparse
import importlib
import json
import sys

from backhand import __version__
from backhand.errors import InputError

# Modules that contribute sub-commands; each exposes register(subparsers).
COMMAND_MODULES = (
    "backhand.presets.cli",
    "backhand.experiments.cli",
    "backhand.player.cli",
    "backhand.studies.cli",
    "backhand.studies.chapter5",
    "backhand.bench",
)


class _Parser(argparse.ArgumentParser):
    """argparse that reports usage errors as one line and exit status 2."""

    def error(self, message):
        self.exit(2, f"backhand: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="backhand", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"backhand {__version__}")
    subparsers = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for name in COMMAND_MODULES:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:  # an area not built yet must not break the others
            if exc.name and exc.name.startswith("backhand"):
                continue
            raise
        module.register(subparsers)
    return parser


def emit(result: dict, as_json: bool, text: str | None = None) -> None:
    """Print a command's result: one JSON object with --json, readable text otherwise."""
    if as_json:
        json.dump(result, sys.stdout, default=_jsonable)
        sys.stdout.write("\n")
    else:
        print(text if text is not None else _as_text(result))


def _jsonable(value):
    try:
        return value.tolist()
    except AttributeError:
        return str(value)


def _as_text(result: dict, indent: str = "") -> str:
    lines = []
    for key, value in result.items():
        if isinstance(value, dict):
            lines.append(f"{indent}{key}:")
            lines.append(_as_text(value, indent + "  "))
        elif isinstance(value, float):
            lines.append(f"{indent}{key}: {value:.6g}")
        else:
            lines.append(f"{indent}{key}: {value}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.handler(args) or 0)
    except InputError as exc:
        print(f"backhand: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("backhand: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
