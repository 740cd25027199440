"""OpenSim exports: joint angles as a ``.mot`` (Storage) file and markers as a ``.trc`` file.

Plain text formats, written by hand because OpenSim's own package is not on PyPI. Names map the
chain's inputs to the coordinates of OpenSim's upper-limb models (MoBL-ARMS style) by meaning;
the rotation sequences differ (the chain's are the listing's body-321), so a model must define its
coordinates as in docs/motion.md to take the values unchanged (docs/motion-capture.md).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from backhand.motion.columns import SIGNALS

OPENSIM_NAMES = {
    "thorax_x": "thorax_tx", "thorax_y": "thorax_ty", "thorax_z": "thorax_tz",
    "thorax_yaw": "thorax_rotation", "thorax_pitch": "thorax_tilt", "thorax_roll": "thorax_list",
    "shoulder_flexion": "shoulder_elv", "shoulder_horizontal_adduction": "elv_angle",
    "shoulder_external_rotation": "shoulder_rot", "elbow_flexion": "elbow_flexion",
    "elbow_adduction": "elbow_adduction", "forearm_supination": "pro_sup",
    "wrist_flexion": "flexion", "wrist_ulnar_deviation": "deviation",
}


def write_mot(path, time_s, values, name: str = "backhand") -> None:
    """Joint angles in degrees, positions in metres (``inDegrees=yes``), tab separated."""
    values = np.asarray(values, dtype=float)
    cols = [OPENSIM_NAMES[s.name] for s in SIGNALS]
    scaled = np.column_stack([np.asarray(time_s, float)] + [
        values[:, j] * (180.0 / math.pi if s.kind == "angle" else 1.0) for j, s in enumerate(SIGNALS)])
    lines = [name, "version=1", f"nRows={len(scaled)}", f"nColumns={len(cols) + 1}", "inDegrees=yes", "endheader",
             "\t".join(["time", *cols])]
    lines += ["\t".join(f"{v:.8f}" for v in row) for row in scaled]
    Path(path).write_text("\n".join(lines) + "\n", encoding="utf-8")


def read_mot(path) -> tuple[dict[str, str], list[str], np.ndarray]:
    """(header key=values, column names, data) of a ``.mot`` file: a plain reader for checks."""
    lines = Path(path).read_text(encoding="utf-8").splitlines()
    end = lines.index("endheader")
    header = dict(x.split("=", 1) for x in lines[1:end] if "=" in x)
    names = lines[end + 1].split("\t")
    data = np.array([[float(v) for v in line.split("\t")] for line in lines[end + 2:] if line.strip()])
    return header, names, data


def write_trc(path, markers: dict[str, np.ndarray], rate_hz: float, first_frame: int = 1) -> None:
    """Marker trajectories (metres in, millimetres out) in OpenSim's TRC format."""
    labels = list(markers)
    n = len(markers[labels[0]])
    head = [f"PathFileType\t4\t(X/Y/Z)\t{Path(path).name}",
            "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames",
            f"{rate_hz:g}\t{rate_hz:g}\t{n}\t{len(labels)}\tmm\t{rate_hz:g}\t{first_frame}\t{n}",
            "Frame#\tTime\t" + "\t\t\t".join(labels) + "\t\t",
            "\t\t" + "\t".join(f"X{i}\tY{i}\tZ{i}" for i in range(1, len(labels) + 1)), ""]
    rows = []
    for k in range(n):
        cells = [str(first_frame + k), f"{k / rate_hz:.6f}"]
        for label in labels:
            p = markers[label][k] * 1000.0
            cells += ["" if not np.isfinite(v) else f"{v:.4f}" for v in p]
        rows.append("\t".join(cells))
    Path(path).write_text("\n".join(head + rows) + "\n", encoding="utf-8")
