"""Shared helpers for the player tests: editable copies of the bundled subject files."""

import tomllib
from importlib import resources

import pytest

SUBJECTS = resources.files("backhand.presets") / "data" / "subjects"


def _is_leaf(value) -> bool:
    return not isinstance(value, dict) or "value" in value


def _dump(table: dict, prefix: str = "") -> list[str]:
    """Tiny TOML writer for the nested tables of the subject files (numbers, strings, lists);
    ``{value, source}`` leaves are written as their value."""
    leaves = [f"{key} = {_value(value['value'] if isinstance(value, dict) else value)}"
              for key, value in table.items() if _is_leaf(value)]
    lines = ([f"[{prefix}]"] if prefix and leaves else []) + leaves
    for key, value in table.items():
        if not _is_leaf(value):
            lines += _dump(value, f"{prefix}.{key}" if prefix else key)
    return lines


def _value(value) -> str:
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, list):
        return "[" + ", ".join(_value(v) for v in value) + "]"
    return repr(value)


@pytest.fixture
def subject_table() -> dict:
    """The bundled Appendix 5 subject as a nested dict, to edit and write back."""
    return tomllib.loads((SUBJECTS / "glynn-2007.toml").read_text())


@pytest.fixture
def skinfold_table() -> dict:
    return tomllib.loads((SUBJECTS / "glynn-2007-skinfolds.toml").read_text())


@pytest.fixture
def write_toml(tmp_path):
    """Write a nested dict as a TOML file and return its path."""

    def write(table: dict, name: str = "edited.toml"):
        path = tmp_path / name
        path.write_text("\n".join(_dump(table)) + "\n")
        return path

    return write
