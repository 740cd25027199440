"""Motion files: the joint-angle CSV (read by ``motion plot`` through ``read_csv``) and C3D files
(``motion from-c3d``), damaged in every way a user's export can be. Each is refused with exit 2,
the line or column named, nothing written."""

from __future__ import annotations

import os

import numpy as np
import pytest
from contract import assert_refused

from backhand.presets import PRESET_ROOT

BUNDLED = (PRESET_ROOT / "trials" / "trial-36-motion.csv").read_text(encoding="utf-8")
LINES = BUNDLED.splitlines()
HEADER_AT = next(i for i, line in enumerate(LINES) if not line.startswith("#"))
COLUMNS = LINES[HEADER_AT].split(",")


def with_cell(row: int, column: str, text: str) -> str:
    """The bundled file with one cell of data row ``row`` (0 = first sample) replaced."""
    lines = list(LINES)
    cells = lines[HEADER_AT + 1 + row].split(",")
    cells[COLUMNS.index(column)] = text
    lines[HEADER_AT + 1 + row] = ",".join(cells)
    return "\n".join(lines) + "\n"


def without_column(column: str) -> str:
    j = COLUMNS.index(column)
    return "\n".join(line if line.startswith("#") else ",".join(c for k, c in enumerate(line.split(",")) if k != j)
                     for line in LINES) + "\n"


def csv_cases():
    cases = []
    signal_columns = [c for c in COLUMNS if c != "time_s"]
    for column in signal_columns:
        kind = "angle" if column.endswith(("_deg", "_rad")) else "length"
        absurd = "1e300" if kind == "angle" else "-1e300"
        for label, text in (("absurd", absurd), ("text", "abc"), ("empty", ""), ("nan", "nan"), ("inf", "inf")):
            cases.append((f"{column} {label}", with_cell(3, column, text), column))
    for column in COLUMNS:
        cases.append((f"no {column}", without_column(column), column.rsplit("_", 1)[0]))
    lines = list(LINES)
    ragged = list(lines)
    ragged[HEADER_AT + 5] += ",1,2,3"  # 18 fields against a header of 15
    cases += [
        ("a row with 18 fields", "\n".join(ragged) + "\n", f"line {HEADER_AT + 6}"),
        ("a short row", "\n".join(lines[:HEADER_AT + 4] + [lines[HEADER_AT + 4].rsplit(",", 3)[0]]
                                  + lines[HEADER_AT + 5:]) + "\n", f"line {HEADER_AT + 5}"),
        ("time not increasing", with_cell(4, "time_s", "-1"), "time_s"),
        ("time duplicated", with_cell(4, "time_s", LINES[HEADER_AT + 4].split(",")[0]), "time_s"),
        ("time absurd", with_cell(4, "time_s", "1e300"), "time_s"),
        ("bad unit suffix", BUNDLED.replace("elbow_flexion_deg", "elbow_flexion_grad"), "elbow_flexion_grad"),
        ("too few samples", "\n".join(lines[:HEADER_AT + 4]) + "\n", "samples"),
        ("header only", "\n".join(lines[:HEADER_AT + 1]) + "\n", "samples"),
        ("comments only", "\n".join(lines[:HEADER_AT]) + "\n", "no table"),
        ("empty file", "", "no table"),
    ]
    return cases


CSV_CASES = csv_cases()


@pytest.mark.parametrize("label, text, names", CSV_CASES, ids=[c[0] for c in CSV_CASES])
def test_a_damaged_motion_csv_is_refused(label, text, names, tmp_path, capsys, workdir):
    path = tmp_path / "motion.csv"
    path.write_text(text, encoding="utf-8")
    line = assert_refused(["motion", "plot", str(path), "--out", "plot.png", "--json"], capsys, names=names)
    assert str(path) in line  # the file is named too


@pytest.mark.parametrize("label, content, names", [
    ("not UTF-8", BUNDLED.encode("utf-16"), "UTF-8"),
    ("latin-1 header", ("# note: r\xe9glage\n" + BUNDLED).encode("latin-1"), "line 1"),
])
def test_an_undecodable_motion_csv_is_refused(label, content, names, tmp_path, capsys, workdir):
    path = tmp_path / "motion.csv"
    path.write_bytes(content)
    assert_refused(["motion", "plot", str(path), "--out", "plot.png", "--json"], capsys, names=names)


def test_the_bundled_csv_plots(tmp_path, capsys, workdir):
    """The base of every mutation above is itself accepted."""
    from contract import run

    path = tmp_path / "motion.csv"
    path.write_text(BUNDLED, encoding="utf-8")
    status, out, err = run(["motion", "plot", str(path), "--out", "plot.png", "--json"], capsys)
    assert status == 0, err
    assert (workdir / "plot.png").stat().st_size > 1000


@pytest.mark.parametrize("command", ["plot", "from-c3d"])
@pytest.mark.parametrize("make, says", [
    (lambda p: p.mkdir(), "not a regular file"),
    (lambda p: os.mkfifo(p), "not a regular file"),
    (lambda p: None, "does not exist"),
])
def test_a_motion_path_that_is_no_file(command, make, says, tmp_path, capsys, workdir):
    path = tmp_path / ("x.csv" if command == "plot" else "x.c3d")
    make(path)
    assert_refused(["motion", command, str(path), "--json"], capsys, names=says)


def _synthetic_c3d(path):
    from backhand.capture import c3d

    t = np.arange(0, 0.2, 0.004)
    markers = {name: np.column_stack([np.sin(t + k), np.cos(t + k), t]) for k, name in enumerate(("A", "B", "C"))}
    c3d.write_c3d(path, markers, 250.0)


@pytest.mark.parametrize("label, make", [
    ("text", lambda p: p.write_bytes(b"not a c3d file " * 100)),
    ("zeros", lambda p: p.write_bytes(bytes(4096))),
    ("empty", lambda p: p.write_bytes(b"")),
    ("a few bytes", lambda p: p.write_bytes(b"\x02P")),
    ("cut off after 2000 bytes", lambda p: (_synthetic_c3d(p), p.write_bytes(p.read_bytes()[:2000]))),
])
def test_a_damaged_c3d_is_refused(label, make, tmp_path, capsys, workdir):
    pytest.importorskip("ezc3d")
    path = tmp_path / "trial.c3d"
    make(path)
    assert_refused(["motion", "from-c3d", str(path), "--json"], capsys, names="FILE")
