"""Shared test set-up: compiled models go to a cache folder that persists across test runs
(set BACKHAND_CACHE_DIR to choose it), so only the first run pays for derivation."""

import os
import subprocess
import sys
import warnings
from pathlib import Path

import pytest

os.environ.setdefault("BACKHAND_CACHE_DIR", str(Path(__file__).resolve().parent.parent / ".test-cache"))

# What a fresh interpreter leaves unprinted (Python's default filters, `python -m backhand.cli`).
_HIDDEN_BY_DEFAULT = (DeprecationWarning, PendingDeprecationWarning, ImportWarning, ResourceWarning)


@pytest.fixture
def run_cli(capsys):
    """``backhand ARGS`` run in this process through ``backhand.cli.main``, as a
    ``subprocess.CompletedProcess`` (returncode, stdout, stderr): the tests of what a command
    prints and returns, without paying for a new interpreter. A Python warning goes to its
    standard error as a fresh process would print it (pytest would otherwise collect it).
    What compiled libraries print on the file descriptors is for the subprocess tests
    (tests/cli/test_robustness.py)."""
    from backhand.cli import main

    def run(*args: str) -> subprocess.CompletedProcess:
        argv = [str(a) for a in args]
        capsys.readouterr()
        with warnings.catch_warnings(record=True) as caught:
            for category in _HIDDEN_BY_DEFAULT:
                warnings.simplefilter("ignore", category)
            try:
                status = main(argv)
            except SystemExit as exc:  # argparse's refusals and --help/--version, as the process would end
                status = exc.code
        out, err = capsys.readouterr()
        err += "".join(warnings.formatwarning(w.message, w.category, w.filename, w.lineno, w.line) for w in caught)
        if status is None:
            status = 0
        elif not isinstance(status, int):  # sys.exit("text"): printed, status 1
            err, status = err + f"{status}\n", 1
        return subprocess.CompletedProcess([sys.executable, "-m", "backhand.cli", *argv], status, out, err)

    return run
