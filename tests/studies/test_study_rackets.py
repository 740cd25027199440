"""``backhand study rackets``: several rackets on one trial, solved together, ranked."""

import json

import pytest

from backhand.errors import InputError
from backhand.rackets.files import convert, preset_text
from backhand.simulation.trial import simulate_trial
from backhand.studies import rackets

SPECS = dict(mass_g=318, strung=True, balance_cm=32.5, swingweight=325, ra=63, length_in=27, head_in2=98,
             pattern="16x19", tension_lbs=55)


@pytest.fixture(scope="module")
def spec_racket(tmp_path_factory):
    path = tmp_path_factory.mktemp("rackets") / "spec-racket.toml"
    path.write_text(preset_text(convert(SPECS)), encoding="utf-8")
    return str(path)


@pytest.fixture(scope="module")
def result(spec_racket):
    return rackets.study(["lm8-57", spec_racket, "lm-prestige-57"], trial=36)


def test_rows_cover_every_racket_and_are_ranked(result, spec_racket):
    assert {row["racket"] for row in result["rows"]} == {"lm8-57", spec_racket, "lm-prestige-57"}
    assert result["points"] == ["0,0"]
    assert sorted(row["rank"] for row in result["rows"]) == [1, 2, 3]
    forces = [row["mijf_n"] for row in sorted(result["rows"], key=lambda row: row["rank"])]
    assert forces == sorted(forces)
    for row in result["rows"]:
        for key in rackets.KEYS:
            assert row[key] is not None, key
        assert 2.0 < row["contact_time_ms"] < 8.0
        assert 10.0 < row["ball_speed_out_m_s"] < 60.0
    assert [r["racket"] for r in result["overall"]][0] == next(r["racket"] for r in result["rows"] if r["rank"] == 1)


def test_the_batch_gives_what_one_run_gives(result):
    alone = simulate_trial(36, racket="lm8-57").summary
    row = next(r for r in result["rows"] if r["racket"] == "lm8-57")
    for key in ("mijf_n", "mpst_nm", "contact_time_ms", "ball_speed_out_m_s"):
        assert row[key] == pytest.approx(alone[key], rel=1e-6, abs=1e-3)


def test_rackets_differ_where_their_specs_do(result):
    """The racket matters: the lighter-headed spec racket and the LM 8 do not load the elbow alike."""
    by_name = {row["racket"]: row for row in result["rows"]}
    forces = [row["mijf_n"] for row in by_name.values()]
    assert max(forces) - min(forces) > 1.0
    info = {r["racket"]: r for r in result["rackets"]}
    assert info["lm8-57"]["balance_cm"] > info["lm-prestige-57"]["balance_cm"]


def test_points_and_rackets_are_checked():
    assert rackets.parse_points("all") == rackets.POINTS
    assert rackets.parse_points("0,0;1,-1") == [(0, 0), (1, -1)]
    assert rackets.parse_points(None) is None
    with pytest.raises(InputError):
        rackets.parse_points("0,0;0,0")
    with pytest.raises(InputError):
        rackets.parse_points("2,0")
    with pytest.raises(InputError, match="twice"):
        rackets.check_rackets(["lm8-57", "lm8-57"])
    with pytest.raises(InputError, match="does not exist"):
        rackets.check_rackets(["/nonexistent/racket.toml"])
    with pytest.raises(InputError, match="unknown preset"):
        rackets.check_rackets(["no-such-racket"])


def test_command_line_json_csv_plot_markdown(tmp_path, spec_racket, run_cli):
    csv_path, plot, doc = tmp_path / "rows.csv", tmp_path / "rackets.png", tmp_path / "rackets.md"
    run = run_cli("study", "rackets", "--rackets", f"lm8-57,{spec_racket}", "--trial", "36", "--points", "0,0;1,0",
                  "--json", "--csv", str(csv_path), "--plot", str(plot), "--markdown", str(doc))
    assert run.returncode == 0, run.stderr
    result = json.loads(run.stdout)
    assert len(result["rows"]) == 4 and result["points"] == ["0,0", "1,0"]
    assert csv_path.read_text().count("\n") == 5
    assert plot.stat().st_size > 1000
    assert "### overall" in doc.read_text()
    bad = run_cli("study", "rackets", "--rackets", "lm8-57", "--set", "racket.stringbed.initial_tension_n=700")
    assert bad.returncode == 2 and "racket file" in bad.stderr
