"""``backhand animate`` from a results folder: one JSON object, a GIF that reads back; bad
destinations are refused in one line before anything runs."""

import json

import pytest
from PIL import Image

from backhand.cli import main
from backhand.report.run_folder import write_outputs


def test_animate_from_a_results_folder(short_run, tmp_path, capsys):
    _, result = short_run
    write_outputs(result, tmp_path / "run")
    gif = tmp_path / "movie.gif"
    assert main(["animate", "--from", str(tmp_path / "run"), "--out", str(gif), "--dpi", "30", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    with Image.open(gif) as image:
        assert image.n_frames == out["frames"] == (len(result.series) + 1) // 2
        assert image.size == (out["width_px"], out["height_px"])
    assert out["playback_speed"] == pytest.approx(0.02)


@pytest.mark.parametrize("argv, field", [
    (["--trial", "36", "--out", "movie.png"], "--out"),
    (["--trial", "36", "--out", "movie.gif", "--views", "front"], "--views"),
    (["--trial", "36", "--out", "movie.gif", "--speed", "0"], "--speed"),
    (["--out", "movie.gif"], "--trial"),
    (["--from", "nowhere", "--out", "movie.gif"], "--from"),
])
def test_bad_input_is_one_line_and_exit_2(argv, field, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["animate", *argv]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err.count("\n") == 1 and field in captured.err
    assert list(tmp_path.iterdir()) == []
