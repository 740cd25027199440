"""Segment inertia of the player from Yeadon's (1990) geometric model (thesis 4.3).

The ``yeadon`` package builds the body from stadium solids defined by the 95 measurements.
Following 4.3.2, every segment starts from the densities of Chandler et al. (1975) and all of
them are scaled by one factor until the model's whole-body mass equals the weighed mass.

What the simulation needs from it (4.3.3):

- the right upper arm, forearm and hand, and the torso (hips to the base of the neck, without
  head and arms) for the thorax body;
- the upper arm lengthened by the offset between the model's shoulder joint centre and the
  motion-capture one (49 mm, 4.3.3), its centre of mass moved in the same ratio;
- the hand while gripping the racket: the hand's mass as a hollow cylinder around the handle.

Axes: moments of inertia are about the segment's centre of mass and its lateral (x), frontal
(y) and longitudinal (z) axes in the anatomical position, as in Table 4.2 (Yeadon 1990a). For
the gripping hand, Table 4.2's lateral value is the moment about the handle axis.

Two things about the ``yeadon`` package are worked around here rather than trusted:
its density table is a class attribute that ``scale_human_by_mass`` rewrites for every later
model, so densities are set per model instead; and (version 2.0.1) it builds the right arm's
solids from the *left* arm's perimeters and widths, so the right arm is taken from a model
whose left-arm measurements are the right arm's, and the left arm (needed only for the
whole-body mass) from a model of the measurements as given.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
import yeadon
from yeadon import inertia as yeadon_inertia

from backhand.errors import InputError
from backhand.player.measurements import LAYOUT, Anthropometry, load_measurements

DENSITY_SET = "Chandler"  # 4.3.2: Chandler et al. (1975) as initial estimates
SHOULDER_OFFSET_M = 0.049  # 4.3.3: Vicon upper-arm lengths exceeded the model's by 49 mm on average
# A grip-size 4 3/8 handle has a perimeter of 111 mm; the circle of that perimeter has this radius.
HANDLE_RADIUS_M = 0.0177


@dataclass(frozen=True)
class SegmentInertia:
    """Inertia of one segment: mass, length, centre of mass from the proximal joint, and
    principal moments about the centre of mass (lateral, frontal, longitudinal)."""

    mass_kg: float
    length_m: float
    com_from_proximal_m: float
    inertia_kgm2: tuple[float, float, float]

    def as_dict(self) -> dict:
        out = asdict(self)
        out["inertia_kgm2"] = list(self.inertia_kgm2)
        return out


@dataclass(frozen=True)
class GripGeometry:
    """The gripping hand as a hollow cylinder around the racket handle (3.4.4, 4.3.3).

    Appendix 5 has no measurement of the hand closed around a handle, so each dimension
    defaults to the measurement that Table 4.2 reports beside the hand: the cylinder's
    length (along the handle) is the breadth of the palm, the mean of the widths at the base
    of the thumb and at the knuckles (0.098 m for the thesis subject); the wall (palm and
    fingers wrapped round) is half the width at the fingernails (Table 4.2's 0.05 m); the
    centre of mass, on the handle axis, lies at the base-of-thumb level from the wrist, where
    the handle crosses the palm. ``None`` means "use that default"; give numbers to override.
    """

    handle_radius_m: float = HANDLE_RADIUS_M
    length_m: float | None = None
    wall_thickness_m: float | None = None
    com_from_wrist_m: float | None = None

    def resolved(self, body: Anthropometry, side: str = "right") -> GripGeometry:
        hand = f"{side}_hand"
        length = self.length_m
        if length is None:
            length = 0.5 * (body.mm(f"{hand}.width.thumb") + body.mm(f"{hand}.width.knuckle")) / 1000
        wall = self.wall_thickness_m
        if wall is None:
            wall = 0.5 * body.mm(f"{hand}.width.nails") / 1000
        com = self.com_from_wrist_m
        if com is None:
            com = body.mm(f"{hand}.length.thumb") / 1000
        for name, value in (("handle_radius_m", self.handle_radius_m), ("length_m", length),
                            ("wall_thickness_m", wall), ("com_from_wrist_m", com)):
            if not (math.isfinite(value) and value > 0):
                raise InputError(f"grip.{name}", f"must be a positive length in m, got {value!r}")
        return GripGeometry(self.handle_radius_m, length, wall, com)


def hollow_cylinder_inertia(mass_kg: float, inner_radius_m: float, outer_radius_m: float,
                            length_m: float) -> tuple[float, float]:
    """Moments of a uniform thick-walled cylinder about its centre: (about its axis, about a
    diameter)."""
    radii = inner_radius_m**2 + outer_radius_m**2
    return mass_kg * radii / 2, mass_kg * (3 * radii + length_m**2) / 12


class _Human(yeadon.Human):
    """A yeadon model with its own, uniformly scaled, copy of the density table."""

    def __init__(self, metres: dict[str, float], density_scale: float = 1.0):
        self.segmental_densities = {
            name: {segment: density * density_scale for segment, density in table.items()}
            for name, table in yeadon.Human.segmental_densities.items()
        }
        super().__init__(dict(metres), symmetric=False, density_set=DENSITY_SET)


def _solids_inertia(solids, proximal_point: np.ndarray) -> tuple[float, float, np.ndarray]:
    """Mass, centre-of-mass distance from a proximal point on the axis, and moments about the
    centre of mass along the global axes, of solids stacked along the vertical."""
    mass = sum(s.mass for s in solids)
    com = sum(s.mass * s.center_of_mass for s in solids) / mass
    tensor = sum(yeadon_inertia.parallel_axis(s.inertia, s.mass, (com - s.center_of_mass).ravel())
                 for s in solids)
    distance = float(np.linalg.norm(com - proximal_point))
    return float(mass), distance, np.diag(tensor).copy()


def _with_left_arm_as_right(metres: dict[str, float]) -> dict[str, float]:
    out = dict(metres)
    for code in LAYOUT.values():
        if code.startswith("La"):
            out[code] = metres["Lb" + code[2:]]
    return out


@dataclass(frozen=True)
class YeadonModel:
    """The subject's yeadon model at mass-matched densities."""

    right_arm_model: yeadon.Human  # its right-arm (and mirrored left-arm) solids are the right arm's
    whole_body_mass_kg: float
    density_scale: float
    densities_kg_m3: dict[str, float]

    def right_arm_segment(self, name: str) -> SegmentInertia:
        """``upper_arm``, ``forearm`` or ``hand`` of the right arm, in the anatomical position."""
        solids = self.right_arm_model._b_solids
        index = {"upper_arm": slice(0, 2), "forearm": slice(2, 4), "hand": slice(4, 7)}[name]
        chosen = solids[index]
        mass, com, moments = _solids_inertia(chosen, chosen[0].end_pos)  # arms hang: proximal end on top
        length = sum(s.height for s in chosen)
        return SegmentInertia(mass, float(length), com, tuple(float(v) for v in moments))

    def torso(self) -> tuple[SegmentInertia, list[float]]:
        """The torso from the hips to the base of the neck (the thorax body of the model), and
        the vector from its centre of mass to the right shoulder joint centre (lateral, frontal,
        vertical)."""
        model = self.right_arm_model
        solids = model._s[0:5]  # pelvis, abdomen and thorax stadium solids; head-neck excluded
        mass, com_height, moments = _solids_inertia(solids, solids[0].pos)
        com = solids[0].pos + np.array([[0.0], [0.0], [com_height]])
        length = float(sum(s.height for s in solids))
        shoulder = (model.B1.pos - com).ravel()
        torso = SegmentInertia(mass, length, com_height, tuple(float(v) for v in moments))
        return torso, [float(v) for v in shoulder]


def _whole_body_mass(metres: dict[str, float], density_scale: float) -> tuple[yeadon.Human, float]:
    mirrored = _Human(_with_left_arm_as_right(metres), density_scale)
    as_given = _Human(metres, density_scale)
    total = (mirrored.mass - mirrored.A1.mass - mirrored.A2.mass) + as_given.A1.mass + as_given.A2.mass
    return mirrored, float(total)


def yeadon_model(body: Anthropometry) -> YeadonModel:
    """Build the model with Chandler densities, then scale them to the measured body mass."""
    metres = body.yeadon_metres()
    _, chandler_mass = _whole_body_mass(metres, 1.0)
    scale = body.body_mass_kg / chandler_mass
    model, mass = _whole_body_mass(metres, scale)
    densities = dict(model.segmental_densities[DENSITY_SET])
    return YeadonModel(model, mass, scale, densities)


def segment_inertia(body: Anthropometry | None = None, weight_n: float | None = None,
                    shoulder_offset_m: float = SHOULDER_OFFSET_M,
                    grip: GripGeometry | None = None) -> dict:
    """Table 4.2 for a subject: the right upper arm (with the motion-capture offset), forearm
    and gripping hand, plus the torso and the upper arm as the geometric model gives it.

    Returns a dict with ``body_mass_kg``, ``whole_body_model_mass_kg``, ``density_scale``,
    ``densities_kg_m3``, ``upper_arm``, ``forearm``, ``hand``, ``torso`` and
    ``yeadon_upper_arm`` (:class:`SegmentInertia` each), ``hand_anatomical`` (the open hand of
    the geometric model), ``grip`` (the resolved :class:`GripGeometry`, with
    ``outer_radius_m``) and ``torso_com_to_shoulder_m``.
    """
    body = (body or load_measurements()).with_weight(weight_n)
    if not (math.isfinite(shoulder_offset_m) and shoulder_offset_m >= 0):
        raise InputError("shoulder_offset_m",
                         f"must be a non-negative length in m, got {shoulder_offset_m!r}")
    model = yeadon_model(body)

    yeadon_upper_arm = model.right_arm_segment("upper_arm")
    stretch = (yeadon_upper_arm.length_m + shoulder_offset_m) / yeadon_upper_arm.length_m
    upper_arm = SegmentInertia(yeadon_upper_arm.mass_kg, yeadon_upper_arm.length_m * stretch,
                               yeadon_upper_arm.com_from_proximal_m * stretch, yeadon_upper_arm.inertia_kgm2)

    open_hand = model.right_arm_segment("hand")
    geometry = (grip or GripGeometry()).resolved(body)
    outer_radius = geometry.handle_radius_m + geometry.wall_thickness_m
    about_handle, about_diameter = hollow_cylinder_inertia(open_hand.mass_kg, geometry.handle_radius_m,
                                                           outer_radius, geometry.length_m)
    hand = SegmentInertia(open_hand.mass_kg, geometry.length_m, geometry.com_from_wrist_m,
                          (about_handle, about_diameter, about_diameter))

    torso, shoulder = model.torso()
    return {
        "body_mass_kg": body.body_mass_kg,
        "whole_body_model_mass_kg": model.whole_body_mass_kg,
        "density_scale": model.density_scale,
        "densities_kg_m3": model.densities_kg_m3,
        "upper_arm": upper_arm,
        "forearm": model.right_arm_segment("forearm"),
        "hand": hand,
        "torso": torso,
        "yeadon_upper_arm": yeadon_upper_arm,
        "hand_anatomical": open_hand,
        "grip": {**asdict(geometry), "outer_radius_m": outer_radius},
        "torso_com_to_shoulder_m": shoulder,
        "shoulder_offset_m": shoulder_offset_m,
    }
