"""The racket face's geometry: the nine string particles, the frame points around them, and where
on the face a ball lands (thesis 3.3.3; docs/impact-location.md).

Points are named ``(row, column)`` with row -1 nearest the throat and +1 nearest the tip,
column along F1; ``(0, 0)`` is the geometric stringbed centre. The listing's particle and
frame-point numbers, used only in the mapping tables here, are:

    row +1 (tip):     P47 P48 P49        frame points P33..P37 around the tip
    row  0:           P44 P45 P46        frame points P32 (column +1), P38 (column -1)
    row -1 (throat):  P41 P42 P43        frame points P29 (pin), P30, P31, P39, P40

:func:`layout` places them from a racket's ``stringbed.geometry`` lengths; the stringbed model
(:mod:`backhand.components.stringbed`) builds its springs on that layout.

The racket model's contact acts on a weighted blend of the nine particles (the parameters
``ball.target.R_C``, one compiled model for every impact point): the struck point is
``sum w_i x_i`` of the particles' places and deflections, and each particle takes ``w_i`` of
the ball's reaction. A point given in millimetres (``--impact-mm ALONG,ACROSS`` from the centre
particle, along towards the tip, across towards column +1) is spread over the four particles
of the grid cell it falls in by bilinear weights (tent functions): non-negative, summing to
one, placing the struck point exactly at the requested place, equal to a node run at a node
and continuous between nodes. The friction coefficient blends with the same weights.

The nine-mass stringbed has no particle between its outer rows and columns and the frame, so
a point there cannot be represented (it would need negative weights); it is refused, as is a
point outside the frame itself. Nothing here imports sympy: a racket preset's checks and an
impact's weights come before any model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from backhand.errors import InputError

POINTS = [(r, c) for r in (-1, 0, 1) for c in (-1, 0, 1)]
LISTING_PARTICLE = {point: 45 + 3 * point[0] + point[1] for point in POINTS}  # (0,0) -> P45

# Points by role, the listing's numbers only in this table: string particles by (row, column);
# frame anchors by where they hold the strings (throat and tip ends of the three mains by
# column, side ends of the three crosses by row and side).
POINT_NAMES = {
    29: "throat_anchor_0", 30: "throat_anchor_1", 40: "throat_anchor_-1",
    31: "side_anchor_-1_1", 39: "side_anchor_-1_-1", 32: "side_anchor_0_1", 38: "side_anchor_0_-1",
    33: "side_anchor_1_1", 37: "side_anchor_1_-1",
    34: "tip_anchor_1", 36: "tip_anchor_-1", 35: "tip_anchor_0",
    **{n: f"node_{r}_{c}" for (r, c), n in LISTING_PARTICLE.items()},
}


GEOMETRY = ("throat_anchor_offset_m", "throat_string_length_m", "main_spacing_m", "side_cross_length_m",
            "side_anchor_step_m", "row1_to_row2_m", "row2_to_row3_m", "tip_side_anchor_step_m",
            "tip_side_cross_length_m", "tip_string_length_m", "tip_anchor_offset_m")


def layout(geometry: dict[str, float]) -> dict[int, tuple[float, float]]:
    """(lateral, longitudinal) positions in F, from the pin, of the listing's points 29..49."""
    g = {name: geometry[name] for name in GEOMETRY}
    x_main, z1 = g["main_spacing_m"], g["throat_anchor_offset_m"] + g["throat_string_length_m"]
    z2, z3 = z1 + g["row1_to_row2_m"], z1 + g["row1_to_row2_m"] + g["row2_to_row3_m"]
    pos = {particle: (c * x_main, (z1, z2, z3)[r + 1]) for (r, c), particle in LISTING_PARTICLE.items()}
    pos[29] = (0.0, 0.0)
    pos[30] = (x_main, g["throat_anchor_offset_m"])
    pos[31] = (x_main + g["side_cross_length_m"], z1)
    pos[32] = (pos[31][0] + g["side_anchor_step_m"], z2)
    pos[33] = (pos[32][0] - g["tip_side_anchor_step_m"], z3)
    pos[34] = (pos[33][0] - g["tip_side_cross_length_m"], z3 + g["tip_string_length_m"])
    pos[35] = (0.0, pos[34][1] + g["tip_anchor_offset_m"])
    for right, left in ((30, 40), (31, 39), (32, 38), (33, 37), (34, 36)):
        pos[left] = (-pos[right][0], pos[right][1])
    return pos


def node_position(geometry: dict[str, float], point: tuple[int, int]) -> tuple[float, float]:
    """(lateral, longitudinal) position in F, from the pin, of the string particle at ``point``."""
    return layout(geometry)[LISTING_PARTICLE[point]]


def parse_point(text: str) -> tuple[int, int]:
    """``R,C`` (each -1, 0 or 1) or ``centre`` to a stringbed point."""
    if text.strip().lower() in ("centre", "center"):
        return (0, 0)
    try:
        r, c = (int(part) for part in text.split(","))
    except ValueError:
        raise InputError("--point", f"cannot read {text!r}", "give R,C with R and C in -1, 0, 1, or 'centre'") from None
    if r not in (-1, 0, 1) or c not in (-1, 0, 1):
        raise InputError("--point", f"{text!r} is not a stringbed point",
                         "R (row, -1 throat to +1 tip) and C (column) must each be -1, 0 or 1")
    return (r, c)


# Each particle's friction region of Fig. 3.6, read from the listing's KF1 (P45), KF2 (P46, P48),
# KF3 (P49): by how many of its row and column are off the centre.
FRICTION_REGION = {point: ("centre", "edge", "corner")[sum(1 for v in point if v != 0)] for point in POINTS}


def friction_region(point: tuple[int, int]) -> str:
    return FRICTION_REGION[point]


FIELD = "--impact-mm"


@dataclass(frozen=True)
class Impact:
    """Contact weights over the nine particles; ``offset_mm`` is the requested place (along,
    across from the centre particle) or None for a node named by ``--point``."""

    weights: tuple[tuple[tuple[int, int], float], ...]
    offset_mm: tuple[float, float] | None = None

    @property
    def nearest(self) -> tuple[int, int]:
        """The particle with the largest weight (the node itself for a node impact)."""
        return max(self.weights, key=lambda pw: pw[1])[0]

    @property
    def place_mm(self) -> list[float] | None:
        """The requested place as a JSON list, None for a node impact (the summaries' ``impact_mm``)."""
        return list(self.offset_mm) if self.offset_mm is not None else None

    def weight(self, point: tuple[int, int]) -> float:
        return dict(self.weights).get(point, 0.0)

    def target_values(self) -> dict[str, float]:
        """The weights as the racket model's contact parameters ``ball.target.R_C``, all nine."""
        weights = dict(self.weights)
        return {f"ball.target.{r}_{c}": weights.get((r, c), 0.0) for r, c in POINTS}

    def position(self, geometry: dict[str, float]) -> tuple[float, float]:
        """(lateral, along) place in the head frame, from the pin, of the struck point."""
        pos = layout(geometry)
        lateral = sum(w * pos[LISTING_PARTICLE[p]][0] for p, w in self.weights)
        along = sum(w * pos[LISTING_PARTICLE[p]][1] for p, w in self.weights)
        return lateral, along


def at_node(point: tuple[int, int] | str) -> Impact:
    point = point if isinstance(point, tuple) else parse_point(point)
    return Impact(((point, 1.0),))


def parse_impact_mm(text) -> tuple[float, float]:
    """``ALONG,ACROSS`` in millimetres (a string, or a pair of numbers)."""
    try:
        parts = [float(x) for x in (text.split(",") if isinstance(text, str) else text)]
    except (TypeError, ValueError):
        parts = []
    if len(parts) != 2 or not all(math.isfinite(x) for x in parts):
        raise InputError(FIELD, f"cannot read {text!r} as a place on the face",
                         "give ALONG,ACROSS in mm from the stringbed centre, e.g. 0,30")
    return parts[0], parts[1]


def _frame_outline(pos: dict[int, tuple[float, float]]) -> np.ndarray:
    """The frame anchors in order around the head (the strung area's polygon), (lateral, along)."""
    ring = (29, 30, 31, 32, 33, 34, 35, 36, 37, 38, 39, 40)
    return np.array([pos[n] for n in ring])


def _inside(polygon: np.ndarray, x: float, z: float) -> bool:
    """Even-odd rule; the frame outline is a simple polygon."""
    inside = False
    for (x1, z1), (x2, z2) in zip(polygon, np.roll(polygon, -1, axis=0), strict=True):
        if (z1 > z) != (z2 > z) and x < x1 + (z - z1) * (x2 - x1) / (z2 - z1):
            inside = not inside
    return inside


def _grid(geometry: dict[str, float]):
    """The particles' rows (along) and columns (lateral) in the head frame, and the centre's place."""
    pos = layout({name: geometry[name] for name in GEOMETRY})
    rows = np.array([pos[LISTING_PARTICLE[(r, 0)]][1] for r in (-1, 0, 1)])
    columns = np.array([pos[LISTING_PARTICLE[(0, c)]][0] for c in (-1, 0, 1)])
    return pos, rows, columns, pos[LISTING_PARTICLE[(0, 0)]]


def reach_mm(geometry: dict[str, float]) -> tuple[float, float, float, float]:
    """The places the nine particles span, in mm from the centre particle: along low, high,
    across low, high."""
    _, rows, columns, (centre_lateral, centre_along) = _grid(geometry)
    return ((rows[0] - centre_along) * 1e3, (rows[-1] - centre_along) * 1e3,
            (columns[0] - centre_lateral) * 1e3, (columns[-1] - centre_lateral) * 1e3)


def at_offset(geometry: dict[str, float], along_mm: float, across_mm: float) -> Impact:
    """Bilinear weights of the place ``along_mm``, ``across_mm`` from the centre particle."""
    pos, rows, columns, (centre_lateral, centre_along) = _grid(geometry)
    x, z = centre_lateral + across_mm * 1e-3, centre_along + along_mm * 1e-3
    if not _inside(_frame_outline(pos), x, z):
        raise InputError(FIELD, f"{along_mm:g},{across_mm:g} mm is outside the strung area of this racket",
                         "give a place inside the frame")
    tol = 1e-9
    if not (rows[0] - tol <= z <= rows[-1] + tol and columns[0] - tol <= x <= columns[-1] + tol):
        reach = reach_mm(geometry)
        raise InputError(FIELD, f"{along_mm:g},{across_mm:g} mm lies between the outer string particles and "
                         "the frame, where the nine-mass stringbed has no particle to take the ball",
                         "give ALONG in [{:.0f}, {:.0f}] mm and ACROSS in [{:.0f}, {:.0f}] mm".format(*reach))
    i = int(np.clip(np.searchsorted(rows, z) - 1, 0, 1))
    j = int(np.clip(np.searchsorted(columns, x) - 1, 0, 1))
    s = float(np.clip((z - rows[i]) / (rows[i + 1] - rows[i]), 0.0, 1.0))
    t = float(np.clip((x - columns[j]) / (columns[j + 1] - columns[j]), 0.0, 1.0))
    row, column = (-1, 0, 1), (-1, 0, 1)
    shares = {(row[i], column[j]): (1 - s) * (1 - t), (row[i + 1], column[j]): s * (1 - t),
              (row[i], column[j + 1]): (1 - s) * t, (row[i + 1], column[j + 1]): s * t}
    weights = tuple((p, shares[p]) for p in POINTS if p in shares and shares[p] > 0.0)
    return Impact(weights, (float(along_mm), float(across_mm)))


def resolve(geometry: dict[str, float], point=None, impact_mm=None, default: str = "0,0") -> Impact:
    """The impact of a run from ``--point`` or ``--impact-mm`` (not both); else ``default``."""
    if isinstance(point, Impact):
        return point
    if point is not None and impact_mm is not None:
        raise InputError(FIELD, "both --point and --impact-mm were given", "give one of them")
    if impact_mm is not None:
        return at_offset(geometry, *parse_impact_mm(impact_mm))
    return at_node(point if point is not None else default)
