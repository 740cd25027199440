"""Every command on a user's own trial (issue 18): a synthetic C3D trial and a real third-party C3D
file go from-c3d -> trial file -> simulate --out (report.html) -> animate (GIF) -> a study."""

import json
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from backhand.capture import c3d
from backhand.cli import main

DATA = Path(__file__).parent / "data"


class _Page(HTMLParser):
    """The report's title, summary rows (by key) and header cells."""

    def __init__(self):
        super().__init__()
        self.title, self.rows, self.headers, self._key, self._cells, self._where = "", {}, [], None, [], None

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag == "tr" and "data-key" in attrs:
            self._key, self._cells = attrs["data-key"], []
        if tag in ("title", "th", "td"):  # a <br> or <code> inside a cell stays in that cell
            self._where = tag

    def handle_endtag(self, tag):
        if tag == "tr" and self._key is not None:
            self.rows[self._key], self._key = self._cells, None
        if tag in ("title", "th", "td"):
            self._where = None

    def handle_data(self, data):
        if self._where == "title":
            self.title += data
        elif self._where == "th":
            self.headers.append(data)
        elif self._where == "td" and self._key is not None:
            self._cells.append(data)


def _json(capsys) -> dict:
    return json.loads(capsys.readouterr().out)


def _through_every_command(trial_file: Path, tmp_path: Path, capsys, name: str) -> dict:
    out = tmp_path / "run"
    assert main(["simulate", "--trial-file", str(trial_file), "--out", str(out), "--end-ms", "20", "--json"]) == 0
    summary = _json(capsys)
    assert summary["trial_name"] == name and summary["bundled_trial"] is False
    page = _Page()
    page.feed((out / "report.html").read_text(encoding="utf-8"))
    assert f"trial {name}" in page.title
    assert "thesis simulation" not in page.headers  # no thesis values beside a user's trial
    borrowed = "".join(page.rows["borrowed"])
    for path in summary["borrowed"]:
        assert path in borrowed
    assert (out / f"{name}-summary.json").is_file()
    for gif, args in (("from.gif", ["--from", str(out)]), ("fresh.gif", ["--trial-file", str(trial_file),
                                                                        "--end-ms", "4"])):
        assert main(["animate", *args, "--views", "side", "--dpi", "40", "--out", str(tmp_path / gif), "--json"]) == 0
        facts = _json(capsys)
        assert name in facts["title"]
        with Image.open(tmp_path / gif) as image:
            assert image.n_frames == facts["frames"] > 1
    assert main(["study", "rackets", "--rackets", "lm8-75,lm-prestige-57", "--trial-file", str(trial_file),
                 "--json"]) == 0
    study = _json(capsys)
    assert study["trial"] == name and len(study["rows"]) == 2
    assert main(["parameters", "--trial-file", str(trial_file), "--json"]) == 0
    assert _json(capsys)["borrowed"] == summary["borrowed"]
    return summary


def test_synthetic_capture_through_every_command(synthetic, tmp_path, capsys):
    t, _, _, _, markers = synthetic
    path = tmp_path / "stroke.c3d"
    c3d.write_c3d(path, markers, 1.0 / (t[1] - t[0]))
    trial = tmp_path / "my-stroke.toml"
    assert main(["motion", "from-c3d", str(path), "--elbow-reference", "wrist", "--trial-file", str(trial),
                 "--ball-speed-in-m-s", "15", "--contact-time-ms", "4.5", "--json"]) == 0
    made = _json(capsys)
    assert "performance.contact_time_ms" not in made["borrowed"] and "grip.thenar_stiffness_n_m" in made["borrowed"]
    summary = _through_every_command(trial, tmp_path, capsys, "my-stroke")
    assert "borrowed" in " ".join(summary["warnings"])
    # evaluate and identify grip take the trial file too (its own racket kinematics score as a perfect match)
    kinematics = tmp_path / "run" / "my-stroke-racket-kinematics.csv"
    assert main(["evaluate", "--trial-file", str(trial), "--performance", str(kinematics), "--json"]) == 0
    scored = _json(capsys)
    assert scored["trial"] == "my-stroke" and np.isfinite(scored["s_mod_percent"])
    assert main(["identify", "grip", "--trial-file", str(trial), "--performance", str(kinematics),
                 "--max-evaluations", "2", "--no-progress", "--json"]) == 0
    assert _json(capsys)["trial"] == "my-stroke"
    assert main(["session", "--trial-file", str(trial), "--players", "elite", "--strokes", "1", "--workers", "1",
                 "--json"]) == 0
    assert _json(capsys)["trial"] == "my-stroke"


def test_the_trial_file_names_its_player(synthetic, tmp_path, capsys):
    t, _, _, _, markers = synthetic
    path = tmp_path / "stroke.c3d"
    c3d.write_c3d(path, markers, 1.0 / (t[1] - t[0]))
    player = tmp_path / "player.toml"
    player.write_text('[meta]\nname = "player-b"\n\n[subject]\nmeasurements = "glynn-2007"\nweight_n = 850.0\n\n'
                      "[marker_model]\nelbow_width_mm = 84\n", encoding="utf-8")
    trial = tmp_path / "with-player.toml"
    assert main(["motion", "from-c3d", str(path), "--elbow-reference", "wrist", "--subject", str(player),
                 "--trial-file", str(trial), "--json"]) == 0
    capsys.readouterr()
    assert 'file = { value = "player.toml"' in trial.read_text(encoding="utf-8")
    assert main(["simulate", "--trial-file", str(trial), "--end-ms", "5", "--json"]) == 0
    with_player = _json(capsys)
    assert with_player["subject"] == "player-b"
    assert main(["parameters", "--trial-file", str(trial), "--json"]) == 0
    rows = {r["path"]: r for r in _json(capsys)["parameters"]}
    assert "player-b" in rows["chain.hand_mass_kg"]["source"]


def test_real_third_party_capture_reaches_report_and_animation(tmp_path, capsys):
    """NexGen Ergonomics' sample of C3D.org (Plug-in Gait, 128 Hz, metres, y up): not a tennis stroke,
    but a real capture as a system writes it."""
    trial = tmp_path / "nexgen.toml"
    assert main(["motion", "from-c3d", str(DATA / "nexgen-test1.c3d"), "--up", "y", "--impact-frame", "360",
                 "--window-ms", "200,200", "--trial-file", str(trial), "--json"]) == 0
    made = _json(capsys)
    assert made["rate_hz"] == 128.0 and any("128 Hz" in w for w in made["warnings"])
    summary = _through_every_command(trial, tmp_path, capsys, "nexgen")
    assert any("128 Hz" in w for w in summary["warnings"])


def test_bundled_trial_keeps_its_number_and_thesis_values(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["simulate", "--trial", "36", "--out", str(out), "--end-ms", "5", "--json"]) == 0
    summary = _json(capsys)
    assert summary["borrowed"] == [] and summary["bundled_trial"] is True and (out / "trial-36-summary.json").exists()
    page = _Page()
    page.feed((out / "report.html").read_text(encoding="utf-8"))
    assert "thesis simulation" in page.headers


@pytest.mark.parametrize("command", [["simulate"], ["animate", "--out", "x.gif"],
                                     ["evaluate", "--performance", "p.csv"], ["parameters"],
                                     ["study", "rackets", "--rackets", "lm8-75"]])
def test_trial_and_trial_file_exclude_each_other(command, capsys):
    with pytest.raises(SystemExit) as stopped:
        main([*command, "--trial", "36", "--trial-file", "t.toml"])
    assert stopped.value.code == 2
    assert "not allowed with" in capsys.readouterr().err
