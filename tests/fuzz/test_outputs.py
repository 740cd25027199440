"""Outputs are all or nothing: every destination is checked before the computation starts, files
are staged and moved into place together, and a failure, Ctrl-C or SIGTERM leaves nothing behind
that looks like a finished result."""

from __future__ import annotations

import json
import os
import signal
from pathlib import Path
from types import SimpleNamespace

import pytest
from contract import assert_refused, run, snapshot

from backhand.cli.destinations import Staged
from backhand.simulation import experiments


@pytest.fixture
def no_computing(monkeypatch):
    """Any experiment, trial or capture processing reached fails the test: the refusal must come first."""
    def reached(*args, **kwargs):
        pytest.fail("the computation started before the destination was checked")

    for name in ("plate", "stringbed_impact", "static_load", "frame_linear_modes"):
        monkeypatch.setattr(experiments, name, reached)
    monkeypatch.setattr("backhand.simulation.trial.simulate_trial", reached)
    monkeypatch.setattr("backhand.capture.pipeline.from_c3d", reached)


def _blocker(workdir: Path) -> str:
    (workdir / "a-file").write_text("x")
    return str(workdir / "a-file")


@pytest.mark.parametrize("extra, names", [
    (["--plot", "trace.xyz"], "--plot"),
    (["--plot", "trace"], "--plot"),
    (["--plot", "/proc/trace.png"], "--plot"),
    (["--csv", "/proc/trace.csv"], "--csv"),
    (["--csv", "{blocker}/trace.csv"], "--csv"),
    (["--plot", "{blocker}/trace.png"], "--plot"),
    (["--csv", "."], "--csv"),
    (["--csv", "same.png", "--plot", "same.png"], "--plot"),
])
@pytest.mark.parametrize("command", [["experiment", "plate", "--speed", "25"],
                                     ["experiment", "stringbed", "--speed", "25"],
                                     ["experiment", "oblique", "--speed", "25", "--angle", "10"],
                                     ["experiment", "frame-modes"]])
def test_a_bad_experiment_destination_is_refused_before_the_run(command, extra, names, capsys, workdir,
                                                                no_computing):
    blocker = _blocker(workdir)
    assert_refused([*command, *[e.format(blocker=blocker) for e in extra], "--json"], capsys, names=names)


@pytest.mark.parametrize("out", ["/proc/run.gif", "{blocker}/run.gif", "run.avi", "."])
def test_a_bad_animation_destination_is_refused_before_the_run(out, capsys, workdir, no_computing, monkeypatch):
    monkeypatch.setattr("backhand.simulation.trial.prepare", lambda *a, **k: pytest.fail("simulated first"))
    assert_refused(["animate", "--trial", "36", "--out", out.format(blocker=_blocker(workdir)), "--json"], capsys,
                   names="--out")


@pytest.mark.parametrize("out", ["{blocker}", "{blocker}/run", "/proc/run"])
def test_a_bad_simulate_folder_is_refused_before_the_run(out, capsys, workdir, no_computing):
    assert_refused(["simulate", "--trial", "36", "--out", out.format(blocker=_blocker(workdir)), "--json"], capsys,
                   names="--out")


@pytest.mark.parametrize("extra, names", [
    (["--out", "angles.txt"], "--out"), (["--out", "{blocker}/m.csv"], "--out"),
    (["--mot", "angles.csv"], "--mot"), (["--trc", "markers.mot"], "--trc"),
    (["--trial-file", "trial.csv"], "--trial-file"), (["--out", "same.csv", "--trc", "same.csv"], "--trc"),
])
def test_a_bad_capture_destination_is_refused_before_processing(extra, names, tmp_path, capsys, workdir,
                                                                no_computing):
    c3d = tmp_path / "trial.c3d"
    c3d.write_bytes(b"x" * 1024)
    blocker = _blocker(workdir)
    assert_refused(["motion", "from-c3d", str(c3d), *[e.format(blocker=blocker) for e in extra], "--json"], capsys,
                   names=names)


def test_a_failing_plot_leaves_no_csv(monkeypatch, capsys, workdir):
    def broken_plot(*args, **kwargs):
        raise OSError(28, "No space left on device", "trace.png")

    monkeypatch.setattr("backhand.report.plots.trace_plot", broken_plot)
    status, out, err = run(["experiment", "plate", "--speed", "25", "--csv", "trace.csv", "--plot", "trace.png",
                            "--json"], capsys)
    assert status == 2 and out == "" and "No space left" in err
    assert snapshot(workdir) == set()  # neither the CSV nor a temporary file


@pytest.mark.parametrize("signum, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_an_interrupt_while_writing_leaves_nothing(signum, status, monkeypatch, capsys, workdir):
    def interrupted_plot(trace, columns, label, path, title=""):
        Path(path).write_text("half a figure")
        os.kill(os.getpid(), signum)  # delivered to the main thread: the handler raises here

    monkeypatch.setattr("backhand.report.plots.trace_plot", interrupted_plot)
    # A shell starts background jobs with SIGINT ignored, and Python keeps that: give the test
    # process Python's own Ctrl-C handler, as an interactive run has.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        got, out, err = run(["experiment", "plate", "--speed", "25", "--csv", "trace.csv", "--plot", "trace.png",
                             "--json"], capsys)
    finally:
        signal.signal(signal.SIGINT, previous)
    assert got == status and out == ""
    assert len(err.strip().splitlines()) == 1 and "no output was left behind" in err
    assert snapshot(workdir) == set()


def test_both_files_are_written_when_all_goes_well(capsys, workdir):
    status, out, err = run(["experiment", "plate", "--speed", "25", "--csv", "trace.csv", "--plot", "trace.svg",
                            "--json"], capsys)
    assert status == 0, err
    assert json.loads(out)["written"] == {"csv": "trace.csv", "plot": "trace.svg"}
    assert snapshot(workdir) == {"trace.csv", "trace.svg"}
    assert (workdir / "trace.csv").read_text().startswith("time_s")


def test_staged_files_move_together_or_not_at_all(tmp_path):
    with Staged() as staged:
        staged.path(tmp_path / "a.txt").write_text("a")
        staged.path(tmp_path / "b.txt").write_text("b")
        assert snapshot(tmp_path) - {"a.txt", "b.txt"} and not (tmp_path / "a.txt").exists()
    assert snapshot(tmp_path) == {"a.txt", "b.txt"}
    with pytest.raises(RuntimeError), Staged() as staged:
        staged.path(tmp_path / "a.txt").write_text("new a")
        raise RuntimeError("failed before the end")
    assert (tmp_path / "a.txt").read_text() == "a" and snapshot(tmp_path) == {"a.txt", "b.txt"}


class _Interrupted(KeyboardInterrupt):
    pass


def _fake_run():
    return SimpleNamespace(trial=36, parameters={"trial": 36})


def test_an_interrupted_run_folder_is_not_left_behind(monkeypatch, tmp_path):
    from backhand.report import run_folder as report

    def half_written(result, folder, stem, overrides, *_):
        (folder / f"{stem}-series.csv").write_text("time_s\n0\n")
        raise _Interrupted()

    monkeypatch.setattr(report, "_write_all", half_written)
    with pytest.raises(_Interrupted):
        report.write_outputs(_fake_run(), tmp_path / "run")
    assert snapshot(tmp_path) == set()  # no folder, no staging folder

    existing = tmp_path / "old"
    existing.mkdir()
    (existing / "trial-36-series.csv").write_text("the previous run")
    with pytest.raises(_Interrupted):
        report.write_outputs(_fake_run(), existing)
    assert snapshot(tmp_path) == {"old", "old/trial-36-series.csv"}
    assert (existing / "trial-36-series.csv").read_text() == "the previous run"


def test_a_finished_run_folder_has_no_marker_or_staging(monkeypatch, tmp_path):
    from backhand.report import run_folder as report

    def written(result, folder, stem, overrides, *_):
        (folder / f"{stem}-series.csv").write_text("time_s\n0\n")
        (folder / "report.html").write_text("<html></html>")
        return {"series_csv": f"{stem}-series.csv", "report_html": "report.html"}

    monkeypatch.setattr(report, "_write_all", written)
    fresh = report.write_outputs(_fake_run(), tmp_path / "run")
    assert set(fresh) == {"series_csv", "report_html"}
    assert snapshot(tmp_path) == {"run", "run/trial-36-series.csv", "run/report.html"}
    report.write_outputs(_fake_run(), tmp_path / "run")  # into the existing folder
    assert snapshot(tmp_path) == {"run", "run/trial-36-series.csv", "run/report.html"}


def test_written_files_and_folders_have_ordinary_permissions(monkeypatch, tmp_path):
    """Staging uses private temporary names; what is moved into place must not stay private."""
    from backhand.report import run_folder as report

    mask = os.umask(0o022)
    try:
        with Staged() as staged:
            staged.path(tmp_path / "a.csv").write_text("a")
        assert (tmp_path / "a.csv").stat().st_mode & 0o777 == 0o644

        def written(result, folder, stem, overrides, *_):
            (folder / "report.html").write_text("<html></html>")
            return {"report_html": "report.html"}

        monkeypatch.setattr(report, "_write_all", written)
        report.write_outputs(_fake_run(), tmp_path / "run")
        assert (tmp_path / "run").stat().st_mode & 0o777 == 0o755
    finally:
        os.umask(mask)
