"""What a spec sheet measures, computed from a racket preset as the model assembles it.

The model's racket is handle part E, head part F on a pin at ``frame.pin_from_butt_m`` and nine
string particles fixed in F (they move only along the face normal). From a preset this module
computes the whole racket's mass, balance, swingweight (about the axis 10 cm from the butt, in
the plane of the face), twistweight (about the long axis) and the free-free bending frequencies,
the last from the model's equations linearised at rest: a small mass and stiffness matrix (E's
translation and rotation, the bend at the pin, and for the out-of-plane mode the nine string
deflections with the membrane stiffness ST0 / L of each pre-tensioned spring), whose generalised
eigenvalues are the squared angular frequencies. No time integration, no compiled model: a few
hundred rackets take well under a second. ``tests/rackets/test_racket_specs.py`` checks these frequencies
against the compiled model's own linearisation and the closed-form two-body frequency.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import linalg

from backhand.components.face import LISTING_PARTICLE, POINTS, layout
from backhand.components.stringbed import FRAME_FACTOR, LISTING_PRECEDENCE_SPRING, SPRINGS
from backhand.presets.racket import stringbed_geometry

SWINGWEIGHT_AXIS_M = 0.10  # the RDC's and every retailer's swingweight axis: 10 cm from the butt


@dataclass(frozen=True)
class Part:
    """A rigid part's mass, centre along the racket (from the butt) and central moments."""

    mass: float
    centre: float
    transverse: float
    frontal: float
    longitudinal: float


@dataclass(frozen=True)
class Nodes:
    """The string particles: their common mass and places (lateral, from the butt)."""

    mass: float
    lateral: np.ndarray
    along: np.ndarray


def parts(racket) -> tuple[Part, Part, Nodes]:
    """Handle part, head part and string particles of a preset (anything indexable by path)."""
    pin = racket["frame.pin_from_butt_m"]
    handle = Part(racket["frame.handle_mass_kg"], racket["frame.handle_com_from_butt_m"],
                  *(racket[f"frame.handle_inertia_{a}_kgm2"] for a in ("transverse", "frontal", "longitudinal")))
    head = Part(racket["frame.head_mass_kg"], pin + racket["frame.head_com_from_pin_m"],
                *(racket[f"frame.head_inertia_{a}_kgm2"] for a in ("transverse", "frontal", "longitudinal")))
    pos = layout(stringbed_geometry(racket))
    places = [pos[LISTING_PARTICLE[p]] for p in POINTS]
    nodes = Nodes(racket["stringbed.node_mass_kg"], np.array([x for x, _ in places]),
                  pin + np.array([z for _, z in places]))
    return handle, head, nodes


def mass_properties(racket) -> dict[str, float]:
    """Mass (kg), balance (m from the butt), swingweight and twistweight (kg m^2) of the model."""
    handle, head, nodes = parts(racket)
    n = len(nodes.along)
    mass = handle.mass + head.mass + n * nodes.mass
    balance = (handle.mass * handle.centre + head.mass * head.centre + nodes.mass * nodes.along.sum()) / mass
    axis = SWINGWEIGHT_AXIS_M
    swing = (handle.transverse + handle.mass * (handle.centre - axis) ** 2
             + head.transverse + head.mass * (head.centre - axis) ** 2
             + nodes.mass * np.sum((nodes.along - axis) ** 2))
    twist = handle.longitudinal + head.longitudinal + nodes.mass * np.sum(nodes.lateral**2)
    # About the face normal through the same axis (the thesis's Table 5.1 "MOI about Y").
    polar = (handle.frontal + handle.mass * (handle.centre - axis) ** 2
             + head.frontal + head.mass * (head.centre - axis) ** 2
             + nodes.mass * np.sum((nodes.along - axis) ** 2 + nodes.lateral**2))
    return {"mass_kg": float(mass), "balance_m": float(balance), "swingweight_kgm2": float(swing),
            "twistweight_kgm2": float(twist), "polar_kgm2": float(polar)}


def _rigid_rows(pin: float, x: float, on_head: bool) -> np.ndarray:
    """Displacement normal to the axis of a point at ``x`` from the butt in the coordinates
    (translation of the butt, rotation of E, bend at the pin), to first order."""
    return np.array([1.0, x, (x - pin) if on_head else 0.0])


def _membrane_stiffness(racket) -> np.ndarray:
    """The nine string particles' stiffness normal to the face at rest: each spring at its rest
    length carries its pre-tension T, so a sideways offset d of one end costs T d^2 / (2 L)."""
    pos = layout(stringbed_geometry(racket))
    tension = racket["stringbed.initial_tension_n"]
    listing = racket.get("stringbed.pretension_variant", "equation") == "listing"
    index = {LISTING_PARTICLE[p]: i for i, p in enumerate(POINTS)}
    k = np.zeros((len(POINTS), len(POINTS)))
    for a, b, _, factor in SPRINGS:
        t = tension
        if listing and (a, b) == LISTING_PRECEDENCE_SPRING:
            t = tension * racket[f"stringbed.{FRAME_FACTOR[factor]}"] ** 2
        length = float(np.hypot(pos[a][0] - pos[b][0], pos[a][1] - pos[b][1]))
        ends = [index.get(a), index.get(b)]
        for i in ends:
            for j in ends:
                if i is not None and j is not None:
                    k[i, j] += (t / length) * (1.0 if i == j else -1.0)
    return k


def out_of_plane_hz(racket, k_out: float | None = None) -> float:
    """First free-free bending frequency out of the face's plane, strings included."""
    handle, head, nodes = parts(racket)
    pin = racket["frame.pin_from_butt_m"]
    stiffness = racket["frame.out_of_plane_stiffness_nm_rad"] if k_out is None else k_out
    n = len(nodes.along)
    size = 3 + n
    mass = np.zeros((size, size))
    for part, on_head in ((handle, False), (head, True)):
        row = np.zeros(size)
        row[:3] = _rigid_rows(pin, part.centre, on_head)
        turn = np.zeros(size)
        turn[1] = 1.0
        turn[2] = 1.0 if on_head else 0.0
        mass += part.mass * np.outer(row, row) + part.transverse * np.outer(turn, turn)
    for i, x in enumerate(nodes.along):
        row = np.zeros(size)
        row[:3] = _rigid_rows(pin, x, True)
        row[3 + i] = 1.0
        mass += nodes.mass * np.outer(row, row)
    k = np.zeros((size, size))
    k[2, 2] = stiffness
    k[3:, 3:] = _membrane_stiffness(racket)
    return _first_elastic_hz(k, mass)


def in_plane_hz(racket, k_in: float | None = None) -> float:
    """First free-free bending frequency in the face's plane (the string particles ride on F)."""
    handle, head, nodes = parts(racket)
    pin = racket["frame.pin_from_butt_m"]
    stiffness = racket["frame.in_plane_stiffness_nm_rad"] if k_in is None else k_in
    # Coordinates: lateral translation of the butt, rotation of E, bend; along-axis translation.
    mass = np.zeros((4, 4))
    for part, on_head in ((handle, False), (head, True)):
        row = np.zeros(4)
        row[:3] = _rigid_rows(pin, part.centre, on_head)
        turn = np.array([0.0, 1.0, 1.0 if on_head else 0.0, 0.0])
        mass += part.mass * np.outer(row, row) + part.frontal * np.outer(turn, turn)
    for lateral, x in zip(nodes.lateral, nodes.along, strict=True):
        across = np.zeros(4)
        across[:3] = _rigid_rows(pin, x, True)
        along = np.array([0.0, -lateral, -lateral, 1.0])  # a turn about the normal moves it along the axis
        mass += nodes.mass * (np.outer(across, across) + np.outer(along, along))
    k = np.zeros((4, 4))
    k[2, 2] = stiffness
    return _first_elastic_hz(k, mass)


def _first_elastic_hz(k: np.ndarray, mass: np.ndarray) -> float:
    eigenvalues = linalg.eigh(k, mass, eigvals_only=True)
    scale = max(float(np.max(np.abs(eigenvalues))), 1.0)
    elastic = eigenvalues[eigenvalues > 1e-9 * scale]  # the rigid-body modes are zero
    return float(np.sqrt(elastic[0]) / (2 * np.pi))


def stiffness_for_frequency(racket, target_hz: float, *, plane: str = "out_of_plane", tol: float = 1e-6,
                            max_iter: int = 20) -> float:
    """The pin's torsional stiffness that puts the free-free mode at ``target_hz``: the two-body
    frequency goes as the square root of the stiffness, so each step scales by the squared ratio
    (the strings' small coupling makes a few steps necessary)."""
    frequency = out_of_plane_hz if plane == "out_of_plane" else in_plane_hz
    k = racket[f"frame.{plane}_stiffness_nm_rad"]
    for _ in range(max_iter):
        got = frequency(racket, k)
        if abs(got / target_hz - 1) < tol:
            break
        k *= (target_hz / got) ** 2
    return float(k)
