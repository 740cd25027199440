"""The marker model recovers the chain's angles from markers placed on it."""

import numpy as np
import pytest

from backhand.capture import c3d, marker_model, pipeline
from backhand.capture.geometry import chord
from backhand.errors import InputError
from backhand.motion import rotations


def _angle_error_deg(a, b):
    return np.degrees(np.angle(np.exp(1j * (a - b))))


def _rms(err):
    return np.sqrt(np.mean(err**2, axis=0))


def test_chord_is_the_right_angle_point():
    p, q, r = np.array([[0.0, 0, 0]]), np.array([[0.3, 0, 0]]), np.array([[0.1, 1.0, 0.0]])
    j = chord(0.04, p, q, r)
    assert np.linalg.norm(j - p) == pytest.approx(0.04)
    assert np.dot((p - j)[0], (q - j)[0]) == pytest.approx(0.0, abs=1e-15)
    assert j[0, 1] > 0 and j[0, 2] == 0.0  # R's side, in the plane


def test_noise_free_markers_give_the_chain_exactly(synthetic):
    _, values, state, clean, _ = synthetic
    model = marker_model.arm_model(clean, elbow_reference="wrist")
    for name in ("shoulder", "elbow", "wrist"):
        assert np.abs(getattr(model, name) - state.points[name].position).max() < 1e-12
    q = marker_model.chain_inputs(model)
    assert np.abs(_angle_error_deg(q[:, 3:], values[:, 3:])).max() < 1e-9


def test_angles_recovered_from_noisy_c3d(synthetic, tmp_path):
    t, values, _, _, markers = synthetic
    path = tmp_path / "trial.c3d"
    c3d.write_c3d(path, markers, 1.0 / (t[1] - t[0]))
    cap = pipeline.from_c3d(path, impact_time_s=float(-t[0]), elbow_reference="wrist",  # file clock starts at 0
                            window_ms=(50.0, 50.0))  # the window this accuracy was measured on
    k = np.searchsorted(t, cap.time_s - 1e-9)
    err = _angle_error_deg(cap.smoothed[:, 3:], values[k, 3:])
    assert _rms(err).max() < 0.5
    assert np.abs(cap.smoothed[:, :3] - (values[k, :3] - values[np.argmin(np.abs(t)), :3])).max() < 1e-3


def test_rigid_motion_leaves_joint_angles_unchanged(synthetic):
    _, _, _, _, markers = synthetic
    rot = rotations.matrix(0.7, -0.3, 1.1)
    moved = {k: v @ rot.T + np.array([1.0, -2.0, 0.5]) for k, v in markers.items()}
    for ref in marker_model.ELBOW_REFERENCES:
        q0 = marker_model.chain_inputs(marker_model.arm_model(markers, elbow_reference=ref))
        q1 = marker_model.chain_inputs(marker_model.arm_model(moved, elbow_reference=ref))
        assert np.abs(_angle_error_deg(q1[:, 6:], q0[:, 6:])).max() < 1e-8


def test_replace4_fills_a_ten_frame_gap(synthetic):
    _, _, _, _, markers = synthetic
    full = marker_model.chain_inputs(marker_model.arm_model(markers, elbow_reference="wrist"))
    gappy = dict(markers)
    gappy["T10"] = markers["T10"].copy()
    gappy["T10"][20:30] = np.nan
    model = marker_model.arm_model(gappy, elbow_reference="wrist")
    assert model.filled["T10"] == 10
    q = marker_model.chain_inputs(model)
    assert np.all(np.isfinite(q))
    assert np.abs(_angle_error_deg(q[:, 3:], full[:, 3:])).max() < 1.0


def test_missing_required_marker_is_named(synthetic):
    _, _, _, _, markers = synthetic
    partial = {k: v for k, v in markers.items() if k != "RELB"}
    with pytest.raises(InputError, match="RELB"):
        marker_model.arm_model(partial)
