"""The package root: the names a newcomer needs, imported only when used, the same objects as the
modules' own, and ``backhand.parameters`` the parameter table whatever was imported first."""

import json
import subprocess
import sys

import pytest

import backhand

HEAVY = ("numpy", "pandas", "scipy", "sympy", "numba", "matplotlib")


def _python(code: str) -> str:
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True)
    return done.stdout


def test_import_backhand_loads_no_numerical_library():
    code = ("import backhand; import sys, json; "
            f"print(json.dumps({{'loaded': [m for m in {HEAVY!r} if m in sys.modules]}}))")
    found = json.loads(_python(code))
    assert found["loaded"] == []  # how fast is for `backhand bench`, not a test


def test_every_public_name_is_the_modules_own_object():
    from backhand.mechanics import problem
    from backhand.presets import racket
    from backhand.report import run_folder as outputs
    from backhand.simulation import experiments

    assert backhand.experiments is experiments
    assert backhand.Problem is problem.Problem and backhand.solve is problem.solve
    assert backhand.solve_batch is problem.solve_batch
    assert backhand.load_racket is racket.load_racket
    assert backhand.write_outputs is outputs.write_outputs
    for name in backhand.__all__:
        assert getattr(backhand, name) is not None
    assert set(backhand.__all__) <= set(dir(backhand))
    with pytest.raises(AttributeError, match="no attribute 'simulat'"):
        backhand.simulat  # noqa: B018


@pytest.mark.parametrize("first", ["import backhand", "import backhand.presets.racket",
                                   "from backhand.presets import load"])
def test_parameters_is_the_table_whatever_was_imported_first(first):
    code = (f"{first}\nimport backhand\nimport backhand.presets\nt = backhand.parameters(36)\n"
            "print(t.loc['racket.stringbed.initial_tension_n', 'value'], callable(backhand.presets.load), "
            "backhand.parameters.__module__)")
    value, has_load, module = _python(code).split()
    assert float(value) == pytest.approx(967.7) and has_load == "True" and module == "backhand.api"


def test_parameters_table_applies_and_checks_overrides():
    table = backhand.parameters(36, overrides={"racket.stringbed.initial_tension_n": 800.0})
    assert table.loc["racket.stringbed.initial_tension_n", "value"] == pytest.approx(800.0)
    assert {"value", "unit", "source", "range"} <= set(table.columns)
    with pytest.raises(backhand.InputError, match="initial_tension_n"):
        backhand.parameters(36, overrides={"racket.stringbed.initial_tension_n": -5.0})


def test_load_trial_takes_a_number_a_name_or_a_file(tmp_path):
    assert backhand.load_trial(36).number == 36
    assert backhand.load_trial("trial-08").number == 8
    trial = backhand.load_trial(36)
    assert backhand.load_trial(trial) is trial
    with pytest.raises(backhand.InputError, match="trial-file|toml|motion"):
        backhand.load_trial(tmp_path / "missing.toml")


def test_simulate_is_the_command_with_its_options(tmp_path):
    chain = backhand.simulate(36, end_ms=5, no_ball_baseline=False)
    thesis = backhand.simulate(36, end_ms=5, no_ball_baseline=False, signs="thesis")
    assert chain.summary["mpst_nm"] == pytest.approx(-thesis.summary["mpst_nm"], rel=1e-9)
    assert chain.summary["mfet_nm"] == pytest.approx(thesis.summary["mfet_nm"], rel=1e-9)  # flexion: one sign
    assert thesis.summary["sign_convention"].startswith("thesis")
    assert "no_ball_mijf_n" not in chain.summary  # the baseline was skipped, as asked
    assert chain.series["time_s"].iloc[-1] == pytest.approx(0.005)
    with pytest.raises(backhand.InputError, match="options.arm"):
        backhand.simulate(36, end_ms=5, arm="floppy")


def test_simulate_with_out_writes_the_report(tmp_path):
    result = backhand.simulate(36, end_ms=3, no_ball_baseline=False, out=tmp_path / "run")
    files = result.summary["outputs"]
    assert (tmp_path / "run" / "report.html").is_file() and files["report_html"].endswith("report.html")
    saved = json.loads((tmp_path / "run" / "trial-36-summary.json").read_text())
    assert saved["software"]["version"] == backhand.__version__
    assert saved["summary"]["mijf_n"] == pytest.approx(result.summary["mijf_n"], rel=1e-12)


def test_sweep_and_an_impact_place_from_the_root():
    ds = backhand.sweep({"sweep": {"trial": 36, "end_ms": 4, "baseline": False},
                         "grid": {"impact_mm": [[0, 0], [0, 65]]}}, backend="serial")
    node = backhand.simulate(36, point="0,1", end_ms=4, no_ball_baseline=False).summary
    place = backhand.simulate(36, impact_mm="0,65", end_ms=4, no_ball_baseline=False).summary
    assert place["mijf_n"] == pytest.approx(node["mijf_n"], rel=1e-12)
    assert float(ds["mijf_n"].sel(impact_mm="0,65")) == pytest.approx(node["mijf_n"], rel=1e-12)
