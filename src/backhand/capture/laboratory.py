"""The capture's laboratory put into the model's: which axis points up, and which hand holds the racket.

The model's laboratory N has z up (gravity along -N3) and y the outbound ball direction
(3.4.2); the chain is a right arm. A capture with another vertical axis is turned, rigidly, so
that its vertical axis becomes z (``--up``). A left-handed player's capture is mirrored in the
plane x = 0 of that laboratory (``--side left``): every marker's x changes sign, the left arm's
markers (``LSHO``, ``LELB``, ...) take the right arm's names, and the racket's markers swap sides
(RKT1 <-> RKT2, RKT3 <-> RKT4: a mirror turns 11 o'clock into 1 o'clock). A mirror keeps every
distance and every angle's size, so the mirrored stroke is the right-handed stroke whose mirror
image the player made: its joint angles, and the loads the model computes from them, are the
player's (docs/own-trial.md, "Left-handed players"). Loads along the lateral axis x come out in
the mirrored frame: their sign is that of a right-handed player.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from backhand.capture.c3d import MarkerData
from backhand.errors import InputError

UP_AXES = ("x", "y", "z", "-x", "-y", "-z")
SIDES = ("right", "left")
# Rotations taking the named axis onto +z (rows: the new x, y, z in the old axes), each proper.
_TO_Z_UP = {
    "z": np.eye(3),
    "-z": np.diag([1.0, -1.0, -1.0]),  # half a turn about x
    "y": np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]]),  # a quarter turn about x
    "-y": np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]]),
    "x": np.array([[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]]),  # a quarter turn about y
    "-x": np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]]),
}
# The right arm's markers (Appendix 2, Plug-in Gait) a left-handed capture supplies as L...
ARM_NAMES = ("SHO", "ELB", "WRA", "WRB", "FIN", "WRI", "WRE", "UPA", "FRA")
RACKET_MIRROR = {"RKT1": "RKT2", "RKT2": "RKT1", "RKT3": "RKT4", "RKT4": "RKT3"}


def with_up(markers: MarkerData, up: str) -> MarkerData:
    """The capture turned so that its axis ``up`` points along the model's z."""
    if up not in _TO_Z_UP:
        raise InputError("--up", f"unknown axis {up!r}", f"choose one of {', '.join(UP_AXES)}")
    if up == "z":
        return markers
    rotation = _TO_Z_UP[up]
    return replace(markers, positions={k: v @ rotation.T for k, v in markers.positions.items()})


def mirrored_left(markers: MarkerData) -> MarkerData:
    """A left-handed player's capture as the right-handed stroke of the model (see the module notes)."""
    p = markers.positions
    absent = [f"L{name}" for name in ("SHO", "ELB", "WRA", "WRB", "FIN") if f"L{name}" not in p]
    if absent:
        raise InputError(absent[0], "--side left needs the left arm's markers",
                         "label LSHO, LELB, LWRA, LWRB and LFIN, or drop --side left")
    flip = np.array([-1.0, 1.0, 1.0])
    out = {}
    for label, track in p.items():
        if label[:1] in ("L", "R") and label[1:] in ARM_NAMES:
            if label[0] == "R":
                continue  # the right arm does not hold the racket: it has no place in the chain
            label = "R" + label[1:]
        out[RACKET_MIRROR.get(label, label)] = track * flip
    return replace(markers, positions=out, source=markers.source)


def in_model_laboratory(markers: MarkerData, up: str = "z", side: str = "right") -> MarkerData:
    if side not in SIDES:
        raise InputError("--side", f"unknown side {side!r}", "choose right or left (the hand holding the racket)")
    markers = with_up(markers, up)
    return mirrored_left(markers) if side == "left" else markers


__all__ = ["UP_AXES", "SIDES", "with_up", "mirrored_left", "in_model_laboratory"]
