"""Captures as they come (issue 18): gaps, a left-handed player, another vertical axis, the sampling
rate, the C3D.org sample files, what the user measured and what is borrowed."""

from pathlib import Path

import numpy as np
import pytest

from backhand.capture import c3d, pipeline
from backhand.capture.c3d import MarkerData
from backhand.capture.gaps import cluster_fill, spline_fill
from backhand.capture.laboratory import RACKET_MIRROR, with_up
from backhand.errors import InputError
from backhand.trials.trial_file import load_trial_file

DATA = Path(__file__).parent / "data"
IMPACT = 50  # frame of t = 0 in the synthetic capture (500 Hz from -0.1 s)


def _data(markers: dict, rate_hz: float = 500.0) -> MarkerData:
    return MarkerData({k: np.array(v, dtype=float) for k, v in markers.items()}, rate_hz, 0, "m", "synthetic")


def _process(markers: dict, **kwargs):
    return pipeline.process(_data(markers), impact_frame=IMPACT, window_ms=(40.0, 40.0), elbow_reference="wrist",
                            **kwargs)


def _angle_error_deg(a, b):
    return np.degrees(np.abs(a[:, 3:] - b[:, 3:])).max()


def test_spline_bridges_a_gap_at_impact_within_a_degree(synthetic):
    _, _, _, clean, _ = synthetic
    reference = _process(clean)
    gapped = {k: v.copy() for k, v in clean.items()}
    for name in ("RELB", "RSHO"):
        gapped[name][IMPACT - 4:IMPACT + 4] = np.nan  # 8 frames (16 ms) across the impact
    with pytest.raises(InputError) as refused:
        _process(gapped, max_gap_frames=5)  # too long a bridge for this setting: refused by name
    assert refused.value.field in ("RELB", "RSHO") and "--max-gap-frames" in refused.value.problem
    filled = _process(gapped)
    assert filled.gaps.filled["RELB"] == {"spline": 8} and filled.gaps.filled["RSHO"] == {"spline": 8}
    assert _angle_error_deg(filled.raw, reference.raw) < 1.0
    assert filled.summary()["gaps_filled"]["RELB"]["spline"] == 8


def test_a_gap_at_the_file_edge_in_the_window_is_refused():
    track = np.ones((30, 3))
    track[:3] = np.nan
    filled, n, left = spline_fill(track, 10)
    assert n == 0 and left == [(0, 3)] and np.isnan(filled[:3]).all()


def test_rigid_cluster_rebuilds_a_racket_marker(synthetic):
    _, _, _, clean, _ = synthetic
    racket = {k: clean[k].copy() for k in ("RKT1", "RKT2", "RKT3", "RKT4", "RKT5", "RKT6")}
    racket["RKT3"][10:40] = np.nan  # 30 frames: too long for a spline, not for the cluster
    rebuilt, counts = cluster_fill(racket)
    assert counts["RKT3"] == 30
    assert np.abs(rebuilt["RKT3"][10:40] - clean["RKT3"][10:40]).max() < 1e-9


def _mirrored(markers: dict) -> dict:
    """A left-handed player's markers: the right-handed stroke seen in a mirror (x -> -x)."""
    out = {}
    for label, track in markers.items():
        if label[0] == "R" and label[1:] in ("SHO", "ELB", "WRA", "WRB", "FIN"):
            label = "L" + label[1:]
        out[RACKET_MIRROR.get(label, label)] = track * np.array([-1.0, 1.0, 1.0])
    return out


def test_left_handed_mirror_gives_the_right_handed_angles(synthetic):
    _, _, _, clean, _ = synthetic
    right = _process(clean)
    left = _process(_mirrored(clean), side="left")
    assert np.abs(left.raw - right.raw).max() < 1e-9
    assert left.racket["impact_point"] == right.racket["impact_point"]
    assert np.allclose(left.racket["in_hand_orientation_rad"], right.racket["in_hand_orientation_rad"], atol=1e-9)
    with pytest.raises(InputError) as refused:
        _process(clean, side="left")  # a right-handed capture has no L arm
    assert refused.value.field == "LSHO" and "--side left" in refused.value.fix


def test_left_handed_mirror_gives_the_same_loads(synthetic, tmp_path):
    from backhand.simulation.trial import simulate_trial

    _, _, _, clean, _ = synthetic
    runs = []
    for name, markers, side in (("right", clean, "right"), ("left", _mirrored(clean), "left")):
        pipeline.write_trial_file(_process(markers, side=side), tmp_path / f"{name}.toml")
        runs.append(simulate_trial(load_trial_file(tmp_path / f"{name}.toml"), end_ms=4.0).summary)
    for key in ("mijf_n", "mpst_nm", "mfet_nm", "peak_grip_thenar_n"):
        assert runs[1][key] == pytest.approx(runs[0][key], rel=1e-6, abs=1e-6)


def test_another_vertical_axis_is_turned_onto_z(synthetic):
    _, _, _, clean, _ = synthetic
    y_up = {k: np.stack([v[:, 0], v[:, 2], -v[:, 1]], axis=1) for k, v in clean.items()}  # the lab's y is up
    turned = with_up(_data(y_up), "y")
    assert np.allclose(turned.positions["RELB"], clean["RELB"], atol=1e-12)
    assert np.abs(_process(y_up, up="y").raw - _process(clean).raw).max() < 1e-9


def test_in_hand_speeds_of_a_racket_held_still_are_zero(synthetic):
    _, _, _, clean, _ = synthetic
    r = _process(clean).racket
    assert np.abs(r["in_hand_handle_velocity_m_s"]).max() < 1e-3
    assert np.abs(r["in_hand_angle_rates_rad_s"]).max() < 1e-3


def test_low_sampling_rate_warns_and_the_trial_file_carries_it(synthetic, tmp_path):
    _, _, _, clean, _ = synthetic
    slow = {k: v[::5] for k, v in clean.items()}  # 100 Hz
    cap = pipeline.process(_data(slow, 100.0), impact_frame=10, window_ms=(100.0, 100.0), elbow_reference="wrist")
    assert any("100 Hz" in w and "500 Hz" in w for w in cap.warnings)
    assert not pipeline.rate_warning(500.0)
    pipeline.write_trial_file(cap, tmp_path / "slow.toml")
    trial = load_trial_file(tmp_path / "slow.toml")
    assert any("100 Hz" in w for w in trial.capture_warnings)


def test_measured_values_replace_the_template_and_the_rest_is_borrowed(synthetic, tmp_path):
    _, _, _, clean, _ = synthetic
    cap = _process(clean)
    pipeline.write_trial_file(cap, tmp_path / "own.toml", measured={
        "ball_speed_in_m_s": 18.0, "ball_velocity_out_m_s": [0.0, 25.0, 4.0], "contact_time_ms": 4.6,
        "impact_point": "1,0"})
    trial = load_trial_file(tmp_path / "own.toml")
    assert np.linalg.norm(trial.ball_inbound_velocity_m_s) == pytest.approx(18.0, rel=1e-6)
    assert trial.contact_time_ms == pytest.approx(4.6) and trial.impact_point == "1,0"
    assert np.allclose(trial.ball_outbound_velocity_m_s, [0.0, 25.0, 4.0])
    borrowed = trial.borrowed
    assert "grip.thenar_stiffness_n_m" in borrowed and "impact.ball_inbound_velocity_m_s" in borrowed  # its direction
    assert "performance.contact_time_ms" not in borrowed and "trial.impact_point" not in borrowed
    assert "performance.ball_outbound_velocity_m_s" not in borrowed
    assert not any(path.startswith("reconstruction.") for path in borrowed)  # unused by a measured motion


# -- the C3D.org sample suite: which files are read, which refused and why (docs/own-trial.md) --

@pytest.mark.parametrize(("name", "points", "frames"), [("Eb015pi.c3d", 26, 450), ("dec_int.c3d", 36, 89)])
def test_c3d_org_samples_with_more_labels_than_points_are_read(name, points, frames):
    markers = c3d.read_c3d(DATA / name)
    assert len(markers.positions) == points and markers.n_frames == frames and markers.rate_hz == 50.0
    assert list(markers.positions)[:3] == ["RFT1", "RFT2", "RFT3"]
    # 450 frames of 26 points in mm: the foot markers lie within a few metres of the origin
    values = np.concatenate([v[np.isfinite(v).all(axis=1)] for v in markers.positions.values()])
    assert 0.01 < np.abs(values).max() < 5.0


def test_sgi_sample_is_refused_by_name():
    with pytest.raises(InputError) as refused:
        c3d.read_c3d(DATA / "sgi_int.c3d")
    assert "SGI" in refused.value.problem and "Intel" in refused.value.fix


def test_labels_beyond_used_and_in_labels2():
    point = {"LABELS": {"value": [f"M{i}" for i in range(255)]}, "LABELS2": {"value": ["S:EXTRA", "UNUSED"]},
             "USED": {"value": [256]}}
    labels = c3d.point_labels(point, 256, "f.c3d")
    assert len(labels) == 256 and labels[-1] == "EXTRA"
    with pytest.raises(InputError) as refused:
        c3d.point_labels({"LABELS": {"value": ["A"]}, "USED": {"value": [2]}}, 2, "f.c3d")
    assert refused.value.field == "POINT:LABELS"


def test_real_plug_in_gait_capture_reaches_a_trial(tmp_path):
    """NexGen Ergonomics' sample (C3D.org): 40 Plug-in Gait markers, 128 Hz, metres, y up."""
    cap = pipeline.from_c3d(DATA / "nexgen-test1.c3d", impact_frame=360, window_ms=(200.0, 200.0), up="y")
    assert cap.markers.rate_hz == 128.0 and len(cap.time_s) == 51
    assert 0.2 < cap.lengths["upper_arm_length_m"] < 0.4 and 0.2 < cap.lengths["forearm_length_m"] < 0.35
    assert any("128 Hz" in w for w in cap.warnings)
    left = pipeline.from_c3d(DATA / "nexgen-test1.c3d", impact_frame=360, window_ms=(200.0, 200.0), up="y",
                             side="left")
    assert 0.2 < left.lengths["upper_arm_length_m"] < 0.4


def test_from_c3d_says_each_warning_once_and_offers_only_what_is_still_borrowed(tmp_path, capsys):
    from backhand.cli import main

    trial = tmp_path / "own" / "nexgen.toml"
    assert main(["motion", "from-c3d", str(DATA / "nexgen-test1.c3d"), "--up", "y", "--impact-frame", "360",
                 "--window-ms", "200,200", "--ball-speed-in-m-s", "15", "--trial-file", str(trial)]) == 0
    out, err = capsys.readouterr()
    assert "warning" not in out.replace("warnings (on standard error above)", "")  # warnings on stderr alone
    assert "[" not in out and "True" not in out and "False" not in out  # readable lines, no Python reprs
    borrowed = next(line for line in err.splitlines() if "borrowed from the template" in line)
    assert "in the template's direction: impact.ball_inbound_velocity_m_s" in borrowed
    assert "--ball-speed-in-m-s" not in borrowed  # given already: only the direction is left to give
    assert "--ball-velocity-in-m-s" in borrowed and "--contact-time-ms" in borrowed
    assert sum("128 Hz" in line for line in err.splitlines()) == 1
