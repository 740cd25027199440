"""The contract every refused input must keep, checked in-process through ``backhand.cli.main``:
the documented exit status, nothing on standard output, exactly one error line on standard error
naming what to fix, no traceback, and no file left behind in the working folder."""

from __future__ import annotations

import os
from pathlib import Path

from backhand.cli import main

INPUT_ERROR, NUMERICAL_FAILURE = 2, 3


def snapshot(folder: Path) -> set[str]:
    """Every path under ``folder`` (hidden ones too), relative to it."""
    return {str(p.relative_to(folder)) for p in folder.rglob("*")}


def run(argv: list[str], capsys) -> tuple[int, str, str]:
    capsys.readouterr()
    try:
        status = main(argv)
    except SystemExit as exc:  # argparse's own refusals (a non-number for a float option)
        status = exc.code
    out, err = capsys.readouterr()
    return status, out, err


def assert_refused(argv: list[str], capsys, names: str | None = None, statuses=(INPUT_ERROR,),
                   folder: Path | None = None) -> str:
    """Run ``argv`` and check the refusal contract; ``names``: text the error line must contain
    (the field, option or file). Returns the error line."""
    folder = Path(folder or os.getcwd())
    before = snapshot(folder)
    status, out, err = run(argv, capsys)
    errors = [line for line in err.splitlines() if line.startswith(("backhand: error:", "backhand: run failed:"))]
    assert status in statuses, f"{argv}: exit {status}, stderr {err!r}"
    assert out == "", f"{argv}: something on stdout: {out[:200]!r}"
    assert "Traceback" not in err, f"{argv}: traceback: {err[-500:]}"
    assert len(errors) == 1, f"{argv}: expected one error line, got {err!r}"
    if status == INPUT_ERROR:
        assert len(err.strip().splitlines()) == 1, f"{argv}: more than one line on stderr: {err!r}"
    if names is not None:
        assert names in errors[0], f"{argv}: {names!r} not named in {errors[0]!r}"
    assert snapshot(folder) == before, f"{argv}: left files behind: {snapshot(folder) - before}"
    return errors[0]
