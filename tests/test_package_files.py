"""What a scientific package carries: a licence that matches pyproject, a citation file whose
version is the package's, a changelog, ``backhand --version`` and ``python -m backhand``."""

import subprocess
import sys
import tomllib
from pathlib import Path

import backhand

ROOT = Path(__file__).resolve().parents[1]


def _cff_field(text: str, name: str) -> str:
    line = next(line for line in text.splitlines() if line.startswith(f"{name}:"))
    return line.split(":", 1)[1].strip().strip('"')


def test_the_licence_is_the_one_pyproject_names():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert project["license"] == "MIT"  # an SPDX expression (a table is deprecated by setuptools)
    assert project["license-files"] == ["LICENSE"]
    assert (ROOT / "LICENSE").read_text().startswith("MIT License")


def test_the_citation_file_has_this_version_and_the_thesis():
    text = (ROOT / "CITATION.cff").read_text(encoding="utf-8")
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert _cff_field(text, "cff-version") == "1.2.0"
    assert _cff_field(text, "version") == backhand.__version__ == project["version"]
    assert _cff_field(text, "license") == "MIT"
    assert "family-names: Glynn" in text and "year: 2007" in text and "Loughborough University" in text
    assert "Glynn" in backhand.__citation__ and backhand.__version__ in backhand.__citation__


def test_the_changelog_starts_at_this_version():
    text = (ROOT / "CHANGELOG.md").read_text(encoding="utf-8")
    assert f"## {backhand.__version__}" in text and "## Unreleased" in text


def test_version_from_the_command_and_from_python_m():
    for command in ([sys.executable, "-m", "backhand", "--version"], [sys.executable, "-m", "backhand.cli",
                                                                    "--version"]):
        done = subprocess.run(command, capture_output=True, text=True, timeout=60,
                              env={"PYTHONPATH": str(ROOT / "src"), "PATH": ""})
        assert done.returncode == 0 and done.stdout.strip() == f"backhand {backhand.__version__}"
