"""Synthetic marker trajectories from the chain's forward kinematics, placed as the marker model
expects (the inverse of :mod:`~backhand.capture.marker_model`); for tests and examples."""

from __future__ import annotations

import numpy as np

from backhand.capture.geometry import unit
from backhand.capture.marker_model import SHOULDER_DROP_M, SubjectMarkers
from backhand.motion import rotations
from backhand.motion.chain import ChainState

THORAX_DEPTH_M = 0.10  # half the C7-CLAV distance
STERNUM_DROP_M, T10_DROP_M = 0.20, 0.25
WRIST_BAR_HALF_M = 0.04
HAND_POINT_M = 0.10  # RHND along the hand from the wrist centre (knuckles)


def arm_markers(state: ChainState, subject: SubjectMarkers | None = None) -> dict[str, np.ndarray]:
    """Markers (m, lab = N) that the marker model maps back onto ``state``'s joints and frames."""
    s = subject or SubjectMarkers()
    a = state.bodies["thorax"]
    a1, a2, a3 = a.axis(1), a.axis(2), a.axis(3)  # lateral, up, back
    po, p1, p2, p5 = (state.points[k].position for k in ("thorax_centre", "shoulder", "elbow", "wrist"))
    b, c, d = (state.bodies[k] for k in ("upper_arm", "forearm", "hand"))
    markers = {
        "CLAV": po - THORAX_DEPTH_M * a3,
        "C7": po + THORAX_DEPTH_M * a3,
        "STRN": po - THORAX_DEPTH_M * a3 - STERNUM_DROP_M * a2 + 0.01 * a1,
        "T10": po + THORAX_DEPTH_M * a3 - T10_DROP_M * a2 - 0.01 * a1,
        # RSJC = RSHO + LSO (thorax y = back) + 60 mm (thorax z = down)
        "RSHO": p1 - s.lateral_shoulder_offset_m * a3 + SHOULDER_DROP_M * a2,
        "RELB": p2 - s.elbow_offset_m * b.axis(2),  # behind the elbow
    }
    radial = c.axis(3)
    wri = p5 - s.wrist_thickness_m / 2 * radial
    markers["RWRA"] = wri + WRIST_BAR_HALF_M * radial  # thumb side
    markers["RWRB"] = wri - WRIST_BAR_HALF_M * radial
    d1 = d.axis(1)
    hnd = p5 + HAND_POINT_M * d1
    markers["RFIN"] = hnd + s.hand_offset_m * unit(radial - np.sum(radial * d1, axis=-1, keepdims=True) * d1)
    return markers


def racket_markers(state: ChainState, grip_rad=(-2.29, -0.31, -0.6), impact_kink_m_s: float = 0.0) -> dict:
    """Six racket markers rigid in the hand (handle frame E = D @ BODY321(grip)), and a ball at the
    stringbed centre at t = 0. ``impact_kink_m_s`` plants a sudden change of the head's velocity
    along the face normal at t = 0, as the ball's blow gives it."""
    d = state.bodies["hand"]
    e = np.einsum("kij,jl->kil", d.rotation, rotations.matrix(*grip_rad))
    e1, e2, e3 = e[:, :, 0], e[:, :, 1], e[:, :, 2]
    grip = state.points["wrist"].position + HAND_POINT_M * d.axis(1)
    head = grip + 0.45 * e3 - np.maximum(state.time, 0.0)[:, None] * impact_kink_m_s * e2
    out = {
        "RKT1": head + 0.1 * e3 + 0.1 * e1, "RKT2": head + 0.1 * e3 - 0.1 * e1,
        "RKT3": head - 0.1 * e3 - 0.1 * e1, "RKT4": head - 0.1 * e3 + 0.1 * e1,
        "RKT5": grip + 0.12 * e3, "RKT6": grip - 0.08 * e3,
    }
    k0 = int(np.argmin(np.abs(state.time)))
    out["BALL"] = head[k0] + 0.033 * e2[k0] + (state.time[:, None] * np.array([0.0, -9.0, 0.0]))
    return out


def noisy(markers: dict, sd_m: float, seed: int = 0) -> dict:
    rng = np.random.default_rng(seed)
    return {k: v + rng.normal(0.0, sd_m, v.shape) for k, v in markers.items()}
