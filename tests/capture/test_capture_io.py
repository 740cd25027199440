"""C3D reading, OpenSim export and the round trip C3D -> motion CSV -> simulate."""

import dataclasses

import numpy as np
import pytest

from backhand.capture import c3d, opensim, pipeline
from backhand.errors import InputError
from backhand.motion import read_csv


def test_c3d_round_trip_keeps_gaps_and_units(tmp_path):
    p = np.linspace(0.1, 1, 30)[:, None] * np.array([1.0, 2.0, 3.0])  # (0, 0, 0) would read as a gap
    gap = p.copy()
    gap[5:8] = np.nan
    c3d.write_c3d(tmp_path / "a.c3d", {"A": p, "B": gap}, 200.0)
    data = c3d.read_c3d(tmp_path / "a.c3d")
    assert data.rate_hz == 200.0 and data.units == "mm"
    assert np.allclose(data.positions["A"], p, atol=1e-6)
    assert data.gaps() == {"A": 0, "B": 3}


def test_not_a_c3d_file_is_named(tmp_path):
    bad = tmp_path / "bad.c3d"
    bad.write_bytes(b"not a c3d file at all" * 10)
    with pytest.raises(InputError, match="bad.c3d"):
        c3d.read_c3d(bad)


def test_mot_parses_with_a_plain_reader(tmp_path):
    t = np.linspace(0, 0.1, 11)
    values = np.outer(t, np.arange(1, 15))
    opensim.write_mot(tmp_path / "a.mot", t, values)
    header, names, data = opensim.read_mot(tmp_path / "a.mot")
    assert header["inDegrees"] == "yes" and int(header["nRows"]) == 11 and names[7] == "shoulder_elv"
    assert np.allclose(data[:, 1], values[:, 0], atol=1e-8)  # metres stay metres
    assert np.allclose(data[:, 10], np.degrees(values[:, 9]), atol=1e-6)  # elbow flexion in degrees


def test_mot_reads_in_opensim(tmp_path):
    osim = pytest.importorskip("opensim")
    t = np.linspace(0, 0.1, 11)
    opensim.write_mot(tmp_path / "a.mot", t, np.outer(t, np.arange(1, 15)))
    table = osim.TimeSeriesTable(str(tmp_path / "a.mot"))
    assert table.getNumRows() == 11


def test_round_trip_to_simulate(synthetic, tmp_path):
    from backhand.simulation.trial import prepare, simulate
    from backhand.trials import load_trial

    t, _, _, _, markers = synthetic
    path = tmp_path / "trial.c3d"
    c3d.write_c3d(path, markers, 1.0 / (t[1] - t[0]))
    cap = pipeline.from_c3d(path, elbow_reference="wrist")
    assert cap.impact_detected and abs(cap.impact_time_s - 0.1) < 1e-9  # the planted blow at t = 0
    assert cap.racket["impact_point"] == "0,0"
    assert np.allclose(cap.racket["in_hand_orientation_rad"], [-2.29, -0.31, -0.6], atol=0.01)
    csv_path = pipeline.write_trial_file(cap, tmp_path / "captured.toml")
    table = read_csv(csv_path)
    assert np.allclose(table.values, cap.smoothed, atol=1e-6)
    trial = dataclasses.replace(load_trial(36), motion_path=csv_path)
    result = simulate(prepare(trial, end_ms=5))
    assert np.isfinite(result.series.to_numpy(dtype=float)).all()
    # the trial file written beside the motion runs as a user's own trial (simulate --trial-file)
    from backhand.trials.trial_file import load_trial_file

    own = load_trial_file(tmp_path / "captured.toml")
    assert own.motion_path == csv_path.resolve() and own.reconstructed is False
    # the in-hand speeds are the racket markers' (held still here, 0.5 mm noise), not the template's listing values
    assert np.abs(own.racket_in_hand_handle_velocity_m_s).max() < 0.2
    assert np.abs(own.racket_in_hand_angle_rates_rad_s).max() < 1.0
    assert own.sources["racket_in_hand.angle_rates_rad_s"].startswith("measured")
    assert np.isfinite(simulate(prepare(own, end_ms=5)).series.to_numpy(dtype=float)).all()
