"""Faults other than bad input, while a run writes its outputs: a disk that fills, two runs into
one ``--out`` folder, an unusable model cache. Each leaves nothing that looks finished and says
so in one line (exit 2, naming the destination and the fix)."""

import errno
import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pandas as pd
import pytest

import backhand.report.run_folder as report
from backhand.cli import main
from backhand.errors import InputError
from backhand.report import folder_lock

ROOT = Path(__file__).resolve().parents[2]


def _everything(folder: Path) -> set[str]:
    return {str(p.relative_to(folder)) for p in folder.rglob("*")}


@pytest.fixture
def no_run(short_run, monkeypatch):
    """``simulate`` answers with the shared short run at once: these tests are about writing."""
    _, result = short_run
    monkeypatch.setattr("backhand.simulation.trial.simulate_trial", lambda *a, **k: result)
    return result


def _full_disk(*args, **kwargs):
    raise OSError(errno.ENOSPC, "No space left on device", "the-file-being-written")


@pytest.mark.parametrize("writer", ["figure", "parquet"])
def test_a_full_disk_leaves_no_new_folder_and_names_it(writer, no_run, tmp_path, monkeypatch, capsys):
    if writer == "figure":
        monkeypatch.setattr(report, "save_figure", _full_disk)
    else:
        monkeypatch.setattr(pd.DataFrame, "to_parquet", _full_disk)
    out = tmp_path / "results"
    assert main(["simulate", "--trial", "36", "--out", str(out), "--json"]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""  # no result printed for a run whose files were not written
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("backhand: error: --out:")
    assert str(out) in lines[0] and "No space left on device" in lines[0] and "free some space" in lines[0]
    assert _everything(tmp_path) == set()  # no folder, no hidden staging folder, no lock file


def test_a_full_disk_leaves_an_earlier_run_whole(no_run, tmp_path, monkeypatch, capsys):
    out = tmp_path / "results"
    out.mkdir()
    (out / "report.html").write_text("the earlier run")
    (out / "trial-36-series.csv").write_text("time_s\n0\n")
    monkeypatch.setattr(report, "save_figure", _full_disk)
    assert main(["simulate", "--trial", "36", "--out", str(out)]) == 2
    assert "--out" in capsys.readouterr().err
    assert _everything(tmp_path) == {"results", "results/report.html", "results/trial-36-series.csv"}
    assert (out / "report.html").read_text() == "the earlier run"


def test_a_folder_another_run_holds_is_refused_with_the_reason(no_run, tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(folder_lock, "LOCK_WAIT_S", 0.3)
    out = tmp_path / "results"
    with folder_lock.folder_lock(out):  # this process is the other run
        started = time.monotonic()
        assert main(["simulate", "--trial", "36", "--out", str(out)]) == 2
        waited = time.monotonic() - started
    err = capsys.readouterr().err.strip().splitlines()
    assert err[0].startswith("backhand: waiting for process")
    assert err[-1].startswith("backhand: error: --out:") and f"process {os.getpid()}" in err[-1]
    assert "another --out folder" in err[-1]
    assert 0.3 <= waited < 5.0
    assert _everything(tmp_path) == set()  # nothing written, and the released lock is gone


_SLOW_WRITER = textwrap.dedent("""
    import sys, time
    from pathlib import Path
    from types import SimpleNamespace
    import backhand.report.run_folder as report

    folder, tag = Path(sys.argv[1]), sys.argv[2]

    def slow(result, staging, stem, overrides, *_):
        print("writing", flush=True)  # under the folder's lock
        names = {}
        for i in range(4):
            (staging / f"part-{i}.txt").write_text(tag)
            names[f"part_{i}"] = f"part-{i}.txt"
            time.sleep(0.15)
        return names

    report._write_all = slow
    print("ready", flush=True)
    sys.stdin.readline()  # the test says when to start
    report.write_outputs(SimpleNamespace(trial=36, parameters={"trial": 36}), folder)
""")


def _python(*args: str) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    return subprocess.Popen([sys.executable, *args], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env)


def test_two_runs_into_one_folder_take_turns_and_leave_one_whole(tmp_path):
    out = tmp_path / "results"
    first, second = (_python("-c", _SLOW_WRITER, str(out), tag) for tag in ("first", "second"))
    assert first.stdout.readline().strip() == "ready" and second.stdout.readline().strip() == "ready"
    first.stdin.write("go\n")
    first.stdin.flush()
    assert first.stdout.readline().strip() == "writing"  # the first holds the folder now
    second.stdin.write("go\n")
    second.stdin.flush()
    first_err, second_err = first.communicate(timeout=60)[1], second.communicate(timeout=60)[1]
    assert first.returncode == 0 and second.returncode == 0, first_err + second_err
    assert "waiting for process" in second_err and str(first.pid) in second_err
    assert {p.name: p.read_text() for p in out.iterdir()} == {f"part-{i}.txt": "second" for i in range(4)}
    assert _everything(tmp_path) == {"results", *(f"results/part-{i}.txt" for i in range(4))}


def test_a_killed_writer_leaves_no_stale_lock(tmp_path):
    out = tmp_path / "results"
    holder = _python("-c", "import sys, time\nfrom backhand.report.folder_lock import folder_lock\n"
                           "with folder_lock(sys.argv[1]):\n    print('held', flush=True)\n    time.sleep(60)\n",
                     str(out))
    assert holder.stdout.readline().strip() == "held"
    os.kill(holder.pid, signal.SIGKILL)
    holder.wait(timeout=10)
    started = time.monotonic()
    with folder_lock.folder_lock(out, wait_s=0.0):  # the kernel released the dead process's lock
        pass
    assert time.monotonic() - started < 1.0
    assert not folder_lock.lock_path(out).exists()


def test_a_second_locker_is_refused_at_once_with_no_wait(tmp_path):
    out = tmp_path / "results"
    with folder_lock.folder_lock(out), pytest.raises(InputError, match="is writing into"):
        with folder_lock.folder_lock(out, wait_s=0.0):
            pass


@pytest.mark.slow
def test_two_real_runs_into_one_folder_both_finish_and_the_folder_is_one_run(tmp_path):
    out = tmp_path / "results"
    runs = [_python("-m", "backhand", "simulate", "--trial", "36", "--end-ms", "6", "--point", point, "--out",
                    str(out), "--json") for point in ("0,0", "1,0")]
    for run in runs:
        stdout, stderr = run.communicate(timeout=300)
        assert run.returncode == 0, stderr
        assert json.loads(stdout)["outputs"]["report_html"].endswith("report.html")
    saved = json.loads((out / "trial-36-summary.json").read_text())
    page = (out / "report.html").read_text(encoding="utf-8")
    series = pd.read_csv(out / "trial-36-series.csv")
    point = saved["summary"]["point"]
    assert f"point {point}" in page  # the report and the summary are the same run's
    column = f"ball_force_{point.replace(',', '_')}_n"
    assert series[column].max() == pytest.approx(saved["summary"]["peak_ball_force_n"], rel=1e-9)
    assert not [p for p in _everything(tmp_path) if "partial" in p or "lock" in p or "INCOMPLETE" in p]


def _cli(env_cache: str, *args: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src"), "BACKHAND_CACHE_DIR": env_cache}
    return subprocess.run([sys.executable, "-m", "backhand", *args], capture_output=True, text=True, env=env,
                          timeout=300)


def _assert_cache_refused(done: subprocess.CompletedProcess) -> None:
    assert done.returncode == 2 and done.stdout == ""
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("backhand: error: BACKHAND_CACHE_DIR:")
    assert "point BACKHAND_CACHE_DIR at a writable folder" in lines[0]


def test_an_unwritable_cache_is_refused_with_the_fix_and_no_outputs(tmp_path):
    # /proc takes no new folder, even for root (for whom permission bits mean nothing)
    done = _cli("/proc/backhand-cache", "simulate", "--trial", "36", "--end-ms", "2", "--out", str(tmp_path / "r"))
    _assert_cache_refused(done)
    assert _everything(tmp_path) == set()


@pytest.mark.skipif(os.name != "posix" or os.geteuid() == 0, reason="root writes into read-only folders")
def test_a_read_only_cache_folder_is_refused_with_the_fix(tmp_path):
    cache = tmp_path / "shared-cache"
    cache.mkdir()
    cache.chmod(0o555)
    try:
        _assert_cache_refused(_cli(str(cache), "experiment", "plate", "--speed", "25", "--json"))
    finally:
        cache.chmod(0o755)


def test_a_folder_whose_parent_takes_no_file_is_locked_inside(tmp_path, monkeypatch):
    """``--out .`` in a home folder: the parent is not ours to write, the folder is."""
    out = tmp_path / "results"
    out.mkdir()
    real_open = os.open

    def parent_refuses(path, *args, **kwargs):
        if str(path) == str(folder_lock.lock_path(out)):
            raise PermissionError(errno.EACCES, "Permission denied", str(path))
        return real_open(path, *args, **kwargs)

    monkeypatch.setattr(folder_lock.os, "open", parent_refuses)
    with folder_lock.folder_lock(out):
        assert (out / folder_lock.INSIDE_NAME).exists()
        with pytest.raises(InputError, match="is writing into"):  # and it excludes a second writer
            with folder_lock.folder_lock(out, wait_s=0.0):
                pass
    assert _everything(tmp_path) == {"results"}
