"""Declarative sweeps: the spec, runs equal to single runs, the same Dataset on every backend and
after a kill -9 and resume, failures recorded, bad specs refused by name."""

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

xr = pytest.importorskip("xarray")
pytest.importorskip("netCDF4")

from backhand.errors import InputError  # noqa: E402
from backhand.simulation.trial import prepare, simulate  # noqa: E402
from backhand.studies.sweep import parse_spec, run_sweep  # noqa: E402
from backhand.studies.sweep.run import validate  # noqa: E402

SMALL = {"sweep": {"trial": 36, "end_ms": 8, "baseline": False},
         "grid": {"racket.stringbed.initial_tension_n": [700.0, 900.0], "impact_mm": [[0, 0], [20, -30]]}}


def test_runs_are_the_grid_times_the_samples_in_a_fixed_order():
    spec = parse_spec({**SMALL, "samples": {"n": 3, "seed": 4, "ball.mass_kg": {"normal": [0.0577, 0.0005]}}})
    assert spec.shape == (2, 2, 3) and spec.run_count == 12
    assert spec.dimensions == ["racket.stringbed.initial_tension_n", "impact_mm", "sample"]
    run = spec.run(7)  # (1, 0, 1)
    assert run.grid_index == (1, 0) and run.sample == 1
    assert run.overrides["racket.stringbed.initial_tension_n"] == 900.0
    assert run.overrides["ball.mass_kg"] == pytest.approx(spec.draws["ball.mass_kg"][1])
    again = parse_spec({**SMALL, "samples": {"n": 3, "seed": 4, "ball.mass_kg": {"normal": [0.0577, 0.0005]}}})
    np.testing.assert_array_equal(spec.draws["ball.mass_kg"], again.draws["ball.mass_kg"])
    assert spec.fingerprint() == again.fingerprint()


def test_sweep_results_equal_single_runs():
    result = run_sweep(parse_spec(SMALL), backend="serial")
    ds = result.dataset
    assert result.failed == 0 and int(ds["failed"].sum()) == 0
    for i, tension in enumerate([700.0, 900.0]):
        for j, place in enumerate(["0,0", "20,-30"]):
            single = simulate(prepare(36, impact_mm=place, end_ms=8,
                                      overrides={"racket.stringbed.initial_tension_n": tension}),
                              no_ball_baseline=False).summary
            for key in ("mijf_n", "mpst_nm", "mfet_nm", "ball_speed_out_m_s", "contact_time_ms"):
                assert float(ds[key][i, j]) == pytest.approx(single[key], rel=1e-12, abs=1e-12), key
    assert list(ds["impact_along_mm"].values) == [0.0, 20.0]
    assert json.loads(ds.attrs["spec"])["grid"]["impact_mm"] == [[0, 0], [20, -30]]
    assert "source" in json.loads(ds.attrs["parameters"])["racket.stringbed.initial_tension_n"]


def test_a_failed_run_is_recorded_and_the_sweep_goes_on():
    spec = parse_spec({"sweep": {"trial": 36, "end_ms": 5, "baseline": False},
                       "samples": {"n": 6, "seed": 0, "ball.mass_kg": {"uniform": [-0.05, 0.1]}}})
    result = run_sweep(spec, backend="serial")
    ds = result.dataset
    bad = spec.draws["ball.mass_kg"] <= 0
    assert bad.any() and (~bad).any()
    np.testing.assert_array_equal(ds["failed"].values.astype(bool), bad)
    assert all("ball.mass_kg" in reason for reason in ds["failure"].values[bad])
    assert np.all(np.isnan(ds["mijf_n"].values[bad])) and np.all(np.isfinite(ds["mijf_n"].values[~bad]))
    assert result.failed == int(bad.sum())


@pytest.mark.parametrize("data, field", [
    ({"grid": {"no.such.path": [1.0]}}, "no.such.path"),
    ({"grid": {"racket.stringbed.initial_tension_n": [800.0, -5.0]}}, "racket.stringbed.initial_tension_n"),
    ({"grid": {"racket.stringbed.initial_tension_n": []}}, "grid.racket.stringbed.initial_tension_n"),
    ({"grid": {"impact_mm": [[0, 0], [0, 300]]}}, "--impact-mm"),
    ({"grid": {"racket": ["no-such-racket"]}}, "racket"),
    ({"samples": {"n": 4, "ball.mass_kg": {"normal": [0.0577, 0.001]}}}, "samples.seed"),
    ({"samples": {"n": 4, "seed": 1, "ball.mass_kg": {"gamma": [1, 2]}}}, "samples.ball.mass_kg"),
    ({"grids": {}}, "grids"),
    ({"sweep": {"trial": 36, "colour": "red"}}, "sweep.colour"),
])
def test_bad_specs_are_refused_naming_the_field(data, field):
    with pytest.raises(InputError) as error:
        validate(parse_spec({"sweep": {"trial": 36, "end_ms": 5}, **data}))
    assert error.value.field == field or error.value.field.startswith(field)
    assert error.value.fix


def _spec_file(tmp_path, n=24):
    path = tmp_path / "spec.toml"
    path.write_text(f"""[sweep]
trial = 36
end_ms = 20
baseline = false
[samples]
n = {n}
seed = 3
impact_mm = {{ uniform = [[-60, -60], [60, 60]] }}
""")
    return path


def _cli(*args, **kwargs):
    return subprocess.Popen([sys.executable, "-m", "backhand.cli", "sweep", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, **kwargs)


@pytest.mark.slow  # three sweeps of 24 runs in fresh processes, one killed
def test_resume_after_kill_finishes_with_the_identical_dataset(tmp_path):
    spec = _spec_file(tmp_path)
    whole = tmp_path / "whole.nc"
    first = _cli(str(spec), "--out", str(whole), "--workers", "1", "--json")
    assert first.wait(timeout=600) == 0, first.stderr.read()
    out = tmp_path / "killed.nc"
    journal = tmp_path / ".killed.nc.journal"
    victim = _cli(str(spec), "--out", str(out), "--workers", "2", "--json", start_new_session=True)
    deadline = time.time() + 300
    while time.time() < deadline and (not journal.exists() or journal.read_text().count("\n") < 4):
        time.sleep(0.05)
    os.killpg(victim.pid, signal.SIGKILL)
    victim.wait()
    finished = journal.read_text().count("\n") - 1
    assert 0 < finished < 24 and not out.exists()
    refused = _cli(str(spec), "--out", str(out), "--json")
    assert refused.wait(timeout=120) == 2 and "--resume" in refused.stderr.read()
    resumed = _cli(str(spec), "--out", str(out), "--resume", "--json")
    assert resumed.wait(timeout=600) == 0, resumed.stderr.read()
    facts = json.loads(resumed.stdout.read())
    assert facts["resumed"] >= finished and facts["runs"] == 24
    xr.testing.assert_identical(xr.open_dataset(whole), xr.open_dataset(out))
    assert not journal.exists()


# Slow: a Dask cluster and a local pool started for it (5-12 s); the fast set joins a cluster in
# test_an_existing_dask_cluster_is_joined_by_its_address and runs the local pool through `session`.
@pytest.mark.slow
def test_dask_gives_the_same_dataset_as_the_local_pool(tmp_path):
    pytest.importorskip("distributed")
    spec = parse_spec({"sweep": {"trial": 36, "end_ms": 6, "baseline": False},
                       "grid": {"impact_mm": [[0, 0], [30, 30], [-40, 10]], "arm": ["angle-driven"]}})
    local = run_sweep(spec, tmp_path / "local.nc", backend="local", workers=2)
    dask = run_sweep(spec, tmp_path / "dask.nc", backend="dask", workers=2)
    xr.testing.assert_identical(xr.open_dataset(local.out), xr.open_dataset(dask.out))


def test_an_existing_dask_cluster_is_joined_by_its_address(tmp_path):
    distributed = pytest.importorskip("distributed")
    spec = parse_spec({"sweep": {"trial": 36, "end_ms": 4, "baseline": False},
                       "grid": {"impact_mm": [[0, 0], [-30, 20]]}})
    serial = run_sweep(spec, backend="serial")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as c:
        joined = run_sweep(spec, backend="dask", scheduler=c.scheduler_address)
    xr.testing.assert_identical(serial.dataset, joined.dataset)


@pytest.mark.slow  # Dask gives up on the address after its connect timeout (10 s)
def test_an_unreachable_scheduler_is_refused():
    pytest.importorskip("distributed")
    spec = parse_spec({"sweep": {"trial": 36, "end_ms": 4, "baseline": False}, "grid": {"impact_mm": [[0, 0]]}})
    with pytest.raises(InputError, match="--scheduler"):
        run_sweep(spec, backend="dask", scheduler="tcp://127.0.0.1:1")
