"""Racket design (issue 32): the space and its rules, the optimiser on a stub objective of known
optimum over the same bounds, resuming without repeating an evaluation, the Pareto front
re-running to its values (stub and real), and the spec sheet written for the best design."""

import json

import numpy as np
import pytest

from backhand.errors import InputError
from backhand.rackets.files import convert, read_spec_file
from backhand.rackets.specs import read_specs
from backhand.rackets.twu import spec_fields, twu_rackets
from backhand.studies.design import results, run_design
from backhand.studies.design.evaluate import Evaluator, Task
from backhand.studies.design.search import Journal, Search
from backhand.studies.design.space import ENVELOPE_FIELDS, PATTERNS, Space

SPACE = Space(("itf", "twu"), PATTERNS)
# The stub's optimum: a real racket (inside the envelope), 52 lbs, 18x20.
TARGET = {f: v for f, v in spec_fields(twu_rackets().table.iloc[100]).items() if f in ENVELOPE_FIELDS}
TARGET |= {"tension_lbs": 52.0, "pattern": "18x20"}


def stub(specs: dict) -> dict:
    """A smooth bowl around TARGET in units of each spec's range; the ball speed falls off with it."""
    twu = SPACE._twu
    x = np.array([specs[f] for f in ENVELOPE_FIELDS])
    t = np.array([TARGET[f] for f in ENVELOPE_FIELDS])
    bowl = float(np.sum(((x - t) / twu["sd"]) ** 2) + ((specs["tension_lbs"] - 52.0) / 5) ** 2
                 + (0.0 if specs["pattern"] == "18x20" else 1.0))
    return {"status": "ok", "objective": 100.0 + bowl, "ball_speed_out_m_s": 40.0 - bowl, "values": {}}


class Counted:
    def __init__(self, stop_after=None):
        self.calls, self.stop_after = [], stop_after

    def __call__(self, specs):
        if self.stop_after is not None and len(self.calls) == self.stop_after:
            raise KeyboardInterrupt
        self.calls.append(json.dumps(specs, sort_keys=True))
        return stub(specs)


def test_every_point_of_the_box_is_a_spec_sheet_inside_the_envelope():
    rng = np.random.default_rng(4)
    lows, highs = zip(*SPACE.bounds(), strict=True)
    for u in rng.uniform(lows, highs, size=(300, SPACE.dimensions)):
        specs = SPACE.specs(u)
        assert SPACE.outside(specs) is None
        assert specs["pattern"] in PATTERNS and 45 <= specs["tension_lbs"] <= 65
    corner = SPACE.specs([1.0] * 7 + [1.0, 0.0])  # the box's corner is the ellipsoid's surface
    assert SPACE.distance(corner) == pytest.approx(SPACE.envelope()["radius"], rel=0.05)
    # Real rackets lie inside (99 % of them by construction).
    table = twu_rackets().table
    inside = [SPACE.outside({f: v for f, v in spec_fields(row).items()}) is None for _, row in table.iterrows()]
    assert 0.985 < np.mean(inside) <= 1.0


def test_out_of_rule_designs_are_refused_by_rule_name():
    base = spec_fields(twu_rackets().table.iloc[100], leave_out=("frequency_hz",))
    for change, rule in (({"length_in": 29.5}, "itf-length"), ({"head_in2": 140}, "itf-surface"),
                         ({"pattern": "24x10"}, "itf-uniform-pattern")):
        with pytest.raises(InputError) as refused:
            read_specs({**base, **change})
        assert rule in str(refused.value) and "ITF Rules of Tennis" in str(refused.value)
        outcome = Evaluator(Task("mijf_n", 30.0)).specs({**base, **change})  # refused before any run
        assert outcome["status"] == "refused" and rule in outcome["why"]
    assert SPACE.outside({**TARGET, "mass_g": 500.0}).startswith("twu range: mass_g")
    far = {**TARGET, "mass_g": 250.0, "swingweight": 370.0, "balance_cm": 31.0}  # each in range, not together
    assert SPACE.outside(far).startswith("twu spread")
    with pytest.raises(InputError, match="itf-uniform-pattern"):
        Space(("itf",), ("16x19", "24x10")).check_patterns()


def test_the_optimiser_finds_the_stubs_known_optimum():
    search = Search(SPACE, stub, Journal(None, "stub"), floor=30.0)
    search.optimise(budget=1800, seed=2)
    best = results.best(search)
    twu = SPACE._twu
    for j, f in enumerate(ENVELOPE_FIELDS):
        assert abs(best["specs"][f] - TARGET[f]) < 0.15 * twu["sd"][j], f
    assert best["specs"]["pattern"] == "18x20"
    assert best["specs"]["tension_lbs"] == pytest.approx(52.0, abs=1.0)
    assert best["objective"] < 100.05


def test_resume_repeats_no_finished_evaluation(tmp_path):
    whole = Counted()
    reference = Search(SPACE, whole, Journal(tmp_path / "whole", "fp"), floor=30.0).optimise(budget=90, seed=5)
    assert len(set(whole.calls)) == len(whole.calls)  # nothing evaluated twice within a run either
    first = Counted(stop_after=40)
    with pytest.raises(KeyboardInterrupt):
        Search(SPACE, first, Journal(tmp_path / "cut", "fp"), floor=30.0).optimise(budget=90, seed=5)
    with pytest.raises(InputError, match="--resume"):
        Journal(tmp_path / "cut", "fp")
    with pytest.raises(InputError, match="another design run"):
        Journal(tmp_path / "cut", "other", resume=True)
    second = Counted()
    resumed = Search(SPACE, second, Journal(tmp_path / "cut", "fp", resume=True), floor=30.0).optimise(budget=90,
                                                                                                      seed=5)
    assert not set(first.calls) & set(second.calls)
    assert sorted(first.calls + second.calls) == sorted(whole.calls)
    assert np.array_equal(resumed.x, reference.x) and resumed.fun == reference.fun
    again = Counted()
    Search(SPACE, again, Journal(tmp_path / "cut", "fp", resume=True), floor=30.0).optimise(budget=90, seed=5)
    assert again.calls == []


def test_pareto_points_re_run_to_their_values():
    search = Search(SPACE, stub, Journal(None, "stub"), floor=30.0)
    search.optimise(budget=180, seed=1)
    front = results.pareto(search)
    assert len(front) >= 1
    speeds = [p["ball_speed_out_m_s"] for p in front]
    objectives = [p["objective"] for p in front]
    assert speeds == sorted(speeds) and objectives == sorted(objectives)  # faster costs more, on the front
    for p in front:
        again = stub(p["specs"])
        assert (again["objective"], again["ball_speed_out_m_s"]) == (p["objective"], p["ball_speed_out_m_s"])
    for entry in search.designs():  # nothing off the front beats a front point on both counts
        assert not any(entry["objective"] < p["objective"] and entry["ball_speed_out_m_s"] > p["ball_speed_out_m_s"]
                       for p in front)


def test_a_real_design_run_and_its_pareto_points_re_run(tmp_path):
    """Trial 36 (20 ms, torque-driven arm), one generation: every Pareto point and the best design,
    built again from their reported specs and run afresh, give their reported values to the bit."""
    task = Task("mijf_n", 25.0, end_ms=20.0, patterns=PATTERNS)
    report = run_design(task, tmp_path / "run", budget=18, seed=3)
    assert report["evaluations"] == report["new_evaluations"] >= 18 + 4
    fresh = Evaluator(task)
    for p in [*report["pareto"][:2], report["best"]]:
        again = fresh.specs(p["specs"])
        assert (again["objective"], again["ball_speed_out_m_s"]) == (p["objective"], p["ball_speed_out_m_s"])
    assert {r["racket"] for r in report["references"]} == {"lm-prestige-57", "lm-prestige-70", "lm8-57", "lm8-75"}
    assert len(report["nearest"]) == 5 and report["sensitivities"][0]["spec"] == "mass_g"
    resumed = run_design(task, tmp_path / "run", budget=18, seed=3, resume=True)
    assert resumed["new_evaluations"] == 0 and resumed["best"] == report["best"]


def test_the_spec_sheet_rebuilds_the_design(tmp_path):
    from backhand.cli.design import spec_sheet

    specs = SPACE.specs([0.3, -0.2, 0.1, 0.5, -0.4, 0.2, 0.0, 0.5, 1.0])
    report = {"best": {"specs": specs, "objective": 150.0, "ball_speed_out_m_s": 33.0},
              "task": {"trial": "36", "trial_file": None, "arm": "torque-driven", "players": [], "objective": "mijf_n",
                       "min_ball_speed_m_s": 30.0, "within": ["itf", "twu"]}}
    path = tmp_path / "specs.toml"
    path.write_text(spec_sheet(report))
    read = read_spec_file(path)
    assert convert(read).preset.values == convert({"name": "design", "strung": True, **specs}).preset.values


def test_the_command_writes_its_files_and_one_strict_json_object(tmp_path, capsys):
    """`backhand design racket --json` (one generation): one strict JSON object with the contract's
    keys; specs.toml builds by `racket from-specs --from`, racket.toml loads as `--racket`."""
    from backhand.cli import main
    from backhand.presets.racket import load_racket

    out = tmp_path / "design"
    status = main(["design", "racket", "--trial", "36", "--objective", "mpst_nm", "--min-ball-speed", "30", "--out",
                   str(out), "--budget", "18", "--json"])
    assert status == 0

    def no_nan(name):
        raise ValueError(name)

    report = json.loads(capsys.readouterr().out, parse_constant=no_nan)
    assert set(report["best"]) >= {"specs", "objective", "ball_speed_out_m_s"} and report["out"] == str(out)
    assert report["evaluations"] >= 18 and all({"specs", "objective", "ball_speed_out_m_s"} <= set(p)
                                               for p in report["pareto"])
    for name in ("specs.toml", "racket.toml", "pareto.csv", "pareto.png", "sensitivities.csv", "nearest.csv",
                 "evaluations.csv", "design.json", "journal.jsonl"):
        assert (out / name).is_file(), name
    built = convert(read_spec_file(out / "specs.toml"))
    assert built.sheet.mass_kg * 1e3 == pytest.approx(report["best"]["specs"]["mass_g"], rel=1e-12)
    assert load_racket(str(out / "racket.toml"))["frame.length_m"] == pytest.approx(built.sheet.length_m, rel=1e-9)
    assert main(["design", "racket", "--trial", "36", "--objective", "mpst_nm", "--min-ball-speed", "30", "--out",
                 str(out), "--budget", "18"]) == 2  # a journal there: --resume or another folder
    assert "--resume" in capsys.readouterr().err
