"""``backhand motion from-c3d`` and ``plot``: one JSON object, errors as one line."""

import json

import numpy as np

from backhand.capture import c3d, opensim
from backhand.cli import main
from backhand.motion import read_csv


def test_from_c3d_then_plot(synthetic, tmp_path, capsys):
    t, values, _, _, markers = synthetic
    path = tmp_path / "t.c3d"
    c3d.write_c3d(path, markers, 1.0 / (t[1] - t[0]))
    out, mot = tmp_path / "m.csv", tmp_path / "m.mot"
    code = main(["motion", "from-c3d", str(path), "--impact-frame", "50", "--window-ms", "40,60",
                 "--elbow-reference", "wrist", "--out", str(out), "--mot", str(mot), "--trc", str(tmp_path / "m.trc"),
                 "--json"])
    result = json.loads(capsys.readouterr().out)
    assert code == 0 and result["impact_frame"] == 50
    assert abs(result["window_ms"][0] - 40) < 1e-6 and abs(result["window_ms"][1] - 60) < 1e-6
    table = read_csv(out)
    _, _, data = opensim.read_mot(mot)
    assert np.allclose(data[:, 10], np.degrees(table.values[:, 9]), atol=1e-5)
    assert main(["motion", "plot", str(out), "--json"]) == 0
    assert (tmp_path / "m.png").stat().st_size > 1000


def test_missing_marker_is_one_line(synthetic, tmp_path, capsys):
    t, _, _, _, markers = synthetic
    path = tmp_path / "t.c3d"
    c3d.write_c3d(path, {k: v for k, v in markers.items() if k != "RFIN"}, 500.0)
    assert main(["motion", "from-c3d", str(path), "--impact-frame", "50", "--json"]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and "RFIN" in captured.err and captured.err.count("\n") == 1
