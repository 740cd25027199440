"""Session load: impact places drawn per player level, strokes equal to single runs at their
places, accumulated load counted against the stated threshold."""

import json

import numpy as np
import pytest

pytest.importorskip("xarray")
pytest.importorskip("netCDF4")

from backhand.errors import InputError  # noqa: E402
from backhand.simulation.trial import prepare, simulate  # noqa: E402
from backhand.studies import session  # noqa: E402
from backhand.trials.trial_file import load_trial  # noqa: E402


def test_bundled_levels_carry_a_source_for_every_value():
    players = session.bundled_players()
    assert {"recreational", "elite"} <= set(players)
    for player in players.values():
        assert {k for k, _ in player.sources} == {"mean_along_mm", "mean_across_mm", "sd_along_mm",
                                                 "sd_across_mm", "correlation"}
        assert all(len(text) > 10 for _, text in player.sources)


def test_draws_follow_the_distribution_inside_the_modelled_face():
    player = session.bundled_players()["recreational"]
    reach = (-68.0, 68.0, -65.0, 65.0)
    places, redrawn = session.draw_places(player, 20000, np.random.default_rng(0), reach)
    assert places.shape == (20000, 2)
    assert places[:, 0].min() >= -68 and places[:, 0].max() <= 68 and np.abs(places[:, 1]).max() <= 65
    # Truncation at about 2.1 sd along and 2.3 sd across: the share redrawn is what the normal says.
    from scipy.stats import norm

    sa, sc = player.sd_mm
    inside = (norm.cdf(68, player.mean_mm[0], sa) - norm.cdf(-68, player.mean_mm[0], sa)) * (
        norm.cdf(65, 0, sc) - norm.cdf(-65, 0, sc))
    assert redrawn == pytest.approx(1 - inside, abs=0.01)
    # The kept draws' spread is the truncated normal's: a little under the sd.
    assert 0.85 * sa < places[:, 0].std() < sa


def test_a_users_csv_is_resampled_and_bad_files_refused(tmp_path):
    good = tmp_path / "mine.csv"
    good.write_text("along_mm,across_mm\n10,5\n-20,0\n")
    player = session.player_from_csv(good)
    draws = player.draw(np.random.default_rng(1), 50)
    assert {tuple(p) for p in draws} <= {(10.0, 5.0), (-20.0, 0.0)}
    bad = tmp_path / "bad.csv"
    bad.write_text("x,y\n1,2\n")
    with pytest.raises(InputError, match="along_mm"):
        session.player_from_csv(bad)
    with pytest.raises(InputError, match="unknown player"):
        session.resolve_players(["professional"])


def test_session_strokes_equal_single_runs_and_counts_follow_the_threshold():
    players = session.resolve_players(["recreational", "elite"])
    report, ds, strokes = session.run_session(players, 4, load_trial(36), seed=2, backend="serial")
    assert report["runs"] == 9 and report["failed"] == 0
    centre = simulate(prepare(36, impact_mm="0,0"), no_ball_baseline=False).summary
    assert report["centre_impact"]["mijf_n"] == pytest.approx(centre["mijf_n"], rel=1e-12)
    s = strokes["recreational"]
    single = simulate(prepare(36, impact_mm=(s["along_mm"][1], s["across_mm"][1])), no_ball_baseline=False).summary
    assert s["mijf_n"][1] == pytest.approx(single["mijf_n"], rel=1e-12)
    for name, p in report["players"].items():
        acc = p["accumulated"]["mijf_n"]
        values = strokes[name]["mijf_n"]
        assert acc["sum"] == pytest.approx(np.abs(values).sum())
        assert acc["threshold"] == pytest.approx(session.THRESHOLD_FACTOR * centre["mijf_n"])
        assert acc["count_above"] == int(np.sum(np.abs(values) > acc["threshold"]))
        low, mid, high = p["mijf_n"]
        assert low <= mid <= high


def test_command_line_session_json_shape(tmp_path, run_cli):
    run = run_cli("session", "--strokes", "3", "--players", "elite", "--out", str(tmp_path / "s"), "--json")
    assert run.returncode == 0, run.stderr
    report = json.loads(run.stdout)
    elite = report["players"]["elite"]
    assert elite["strokes"] == 3 and len(elite["mijf_n"]) == 3 and len(elite["mpst_nm"]) == 3
    assert "accumulated" in elite
    for name in ("strokes.nc", "strokes.csv", "face.png", "distributions.png", "session.json"):
        assert (tmp_path / "s" / name).stat().st_size > 0


def test_level_names_give_their_impact_distribution_and_a_hold_sets_the_level():
    skilled, novice = session.resolve_players(["skilled", "novice"])
    elite, recreational = (session.bundled_players()[n] for n in ("elite", "recreational"))
    assert (skilled.mean_mm, skilled.sd_mm) == (elite.mean_mm, elite.sd_mm)
    assert (novice.mean_mm, novice.sd_mm) == (recreational.mean_mm, recreational.sd_mm)
    places = np.zeros((2, 2))
    spec = session.session_spec(places, load_trial(36), None, None, "torque-driven", hold="skilled")
    assert spec.fixed == {"options.player_level": "skilled"}
    assert session.session_spec(places, load_trial(36), None, None, "torque-driven").fixed == {}
    with pytest.raises(InputError, match="--hold"):
        session.run_session([skilled], 1, load_trial(36), hold="pro", backend="serial")
