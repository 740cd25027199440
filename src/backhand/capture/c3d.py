"""C3D marker files in and out, through ezc3d (the ``c3d`` extra).

Positions come back in metres, (n_frames, 3) per label, with gaps as NaN: ezc3d reports a point
that the cameras lost with a negative residual or NaN coordinates, and some writers store zeros.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from backhand.errors import InputError

_UNIT_TO_M = {"mm": 1e-3, "cm": 1e-2, "m": 1.0}


@dataclass(frozen=True)
class MarkerData:
    """Marker trajectories: ``positions[label]`` (n, 3) in metres, NaN where missing."""

    positions: dict[str, np.ndarray]
    rate_hz: float
    first_frame: int
    units: str
    source: str = ""

    @property
    def n_frames(self) -> int:
        return len(next(iter(self.positions.values()))) if self.positions else 0

    @property
    def time_s(self) -> np.ndarray:
        return (self.first_frame + np.arange(self.n_frames)) / self.rate_hz

    def gaps(self) -> dict[str, int]:
        """Missing frames per label."""
        return {k: int((~np.all(np.isfinite(v), axis=1)).sum()) for k, v in self.positions.items()}

    def subset(self, start: int, stop: int) -> MarkerData:
        return MarkerData({k: v[start:stop] for k, v in self.positions.items()}, self.rate_hz,
                          self.first_frame + start, self.units, self.source)


def _ezc3d(field: str):
    try:
        import ezc3d
    except ImportError:
        raise InputError(field, "reading C3D files needs ezc3d", "pip install 'backhand[c3d]' (or ezc3d)") from None
    return ezc3d


def _missing_bytes(path: Path) -> int:
    """How many bytes the file lacks for the frames its header announces (0 when whole or when the
    header cannot tell). ezc3d reads a cut-off file without complaint and shortens its own header
    to match, so the original header words are read here (C3D format: 512-byte blocks, 16-bit words:
    2 = points, 3 = analog values per frame, 4/5 = first/last frame, 7-8 = scale (negative: floats),
    9 = first data block). Only Intel byte order (processor code 84) is checked."""
    import struct

    with path.open("rb") as handle:
        header = handle.read(512)
        parameter_block = header[0]
        handle.seek(512 * (parameter_block - 1))
        parameters = handle.read(4)
    if len(header) < 512 or len(parameters) < 4 or parameters[3] != 84:
        return 0
    points, analog, first, last = struct.unpack_from("<4H", header, 2)
    (scale,) = struct.unpack_from("<f", header, 12)
    (data_block,) = struct.unpack_from("<H", header, 16)
    frames = last - first + 1
    if frames <= 0 or data_block == 0:
        return 0
    size = 4 if scale < 0 else 2
    expected = 512 * (data_block - 1) + frames * (4 * points + analog) * size
    return max(0, expected - path.stat().st_size)


def point_labels(point: dict, stored: int, origin: str) -> list[str]:
    """The labels of the ``stored`` points, stripped of spaces and of a ``Subject:`` prefix.

    The standard lets POINT:LABELS hold more entries than POINT:USED (the C3D.org samples
    Eb015pi.c3d: 26 points, 48 labels; dec_int.c3d: 36 and 75): the first USED name the points. Past
    255 points the names go on in LABELS2, LABELS3, ... (C3D.org, "The C3D File Format", POINT
    group)."""
    names = list(point.get("LABELS", {}).get("value", []))
    extra = 2
    while f"LABELS{extra}" in point:
        names += list(point[f"LABELS{extra}"]["value"])
        extra += 1
    used = point.get("USED", {}).get("value")
    count = int(used[0]) if used else stored
    if count != stored:
        raise InputError("POINT:USED", f"{origin}: says {count} points, the file stores {stored}",
                         "export the trial again")
    if len(names) < count:
        raise InputError("POINT:LABELS", f"{origin}: {count} points but only {len(names)} labels",
                         "label every point (LABELS, then LABELS2 past 255)")
    return [str(x).strip().split(":")[-1] for x in names[:count]]


def read_c3d(path: str | Path, field: str = "FILE") -> MarkerData:
    """Read a C3D file's 3-D points. Labels are stripped of spaces and of a ``Subject:`` prefix."""
    if not str(path).strip():
        raise InputError(field, "the file name is empty", "give the path of a .c3d file")
    path = Path(path)
    if not path.exists():
        raise InputError(field, f"file {str(path)!r} does not exist", "check the path")
    if not path.is_file():  # a folder or a FIFO (ezc3d would block on a FIFO)
        raise InputError(field, f"{str(path)!r} is not a regular file", "give the path of a .c3d file")
    if path.stat().st_size < 512:  # the C3D header alone is one 512-byte block
        raise InputError(field, f"{path}: {path.stat().st_size} bytes is too short for a C3D file",
                         "export the trial as C3D")
    ezc3d = _ezc3d(field)
    try:
        c = ezc3d.c3d(str(path))
    except (RuntimeError, ValueError, OSError, IndexError, KeyError, MemoryError) as exc:
        if "MIPS" in str(exc):  # SGI byte order: ezc3d reads Intel and DEC files only
            raise InputError(field, f"{path}: SGI/MIPS byte order, which ezc3d does not read",
                             "convert it to Intel (PC) C3D, e.g. re-export it from the capture software") from None
        raise InputError(field, f"{path}: not a readable C3D file ({exc})", "export the trial as C3D") from None
    point = c["parameters"]["POINT"]
    data = np.asarray(c["data"]["points"], dtype=float)
    if data.ndim != 3 or data.shape[0] < 3:
        raise InputError(field, f"{path}: points of shape {data.shape} are not 3-D trajectories")
    labels = point_labels(point, data.shape[1], f"{path}")
    short = _missing_bytes(path)
    if short:
        raise InputError(field, f"{path}: {short} bytes short of the frames its header announces (the file is "
                         "truncated)", "export or copy the trial again")
    units = str(point["UNITS"]["value"][0]).strip().lower() if point.get("UNITS", {}).get("value") else "mm"
    if units not in _UNIT_TO_M:
        raise InputError(field, f"{path}: unknown point unit {units!r}", "use mm, cm or m")
    rate = float(c["header"]["points"]["frame_rate"])
    if not np.isfinite(rate) or rate <= 0:
        raise InputError(field, f"{path}: point rate {rate!r} is not positive")
    residuals = np.asarray(c["data"]["meta_points"]["residuals"], dtype=float)
    xyz = np.transpose(data[:3], (1, 2, 0)) * _UNIT_TO_M[units]  # (labels, frames, 3)
    lost = (residuals[0] < 0) if residuals.shape[-2:] == xyz.shape[:2] else np.zeros(xyz.shape[:2], bool)
    lost |= np.all(xyz == 0.0, axis=-1)
    xyz[lost] = np.nan
    positions = {}
    for label, track in zip(labels, xyz, strict=True):
        if not label:
            continue
        if label in positions:
            raise InputError(field, f"{path}: label {label!r} appears twice", "relabel the trial")
        positions[label] = track
    if not positions or xyz.shape[1] == 0:
        raise InputError(field, f"{path}: no 3-D points in the file")
    return MarkerData(positions, rate, int(c["header"]["points"]["first_frame"]), units, str(path))


def write_c3d(path: str | Path, markers: dict[str, np.ndarray], rate_hz: float, units: str = "mm") -> None:
    """Write marker trajectories (metres, NaN gaps) as a C3D file in ``units``."""
    ezc3d = _ezc3d("c3d")
    labels = list(markers)
    n = len(next(iter(markers.values())))
    points = np.ones((4, len(labels), n))
    for j, label in enumerate(labels):
        points[:3, j, :] = np.asarray(markers[label], dtype=float).T / _UNIT_TO_M[units]
    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [float(rate_hz)]
    c["parameters"]["POINT"]["LABELS"]["value"] = tuple(labels)
    c["data"]["points"] = points
    c.add_parameter("POINT", "UNITS", [units])
    c.write(str(path))
