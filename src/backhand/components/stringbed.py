"""The nine-mass stringbed (thesis 3.3.3, 5.6).

Nine particles on a 3 x 3 grid, each with one coordinate along the face normal F2, joined to
each other and to the head by 24 linear springs with an initial tension (Eq. 3.2)::

    tension = k_s (L - L0) + ST0

No string damping, as in the thesis (strings return about 95 % of the energy, Brody 1995).

The points, their names and places on the head are the face's geometry
(:mod:`backhand.components.face`).

Stiffness pattern (listing): KS1 centre main string, KS2 centre cross string, KS3 side mains,
KS4 side crosses; K5..K10 scale the springs that reach the frame: K5 side crosses, K6 centre
cross, K7 centre main at the throat, K8 centre main at the tip, K9 side mains at the throat,
K10 side mains at the tip.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from backhand.components.face import GEOMETRY, LISTING_PARTICLE, POINT_NAMES, POINTS, layout
from backhand.errors import InputError

if TYPE_CHECKING:
    import sympy as sm
    import sympy.physics.mechanics as me

    from backhand.mechanics.assembly import Assembly

# sympy is imported by the functions that build the model: the checks below serve a racket preset's
# validation (backhand.presets.racket), which the command line runs before any model.

BASE_STIFFNESS = {"KS1": "centre_main_stiffness_n_m", "KS2": "centre_cross_stiffness_n_m",
                  "KS3": "side_main_stiffness_n_m", "KS4": "side_cross_stiffness_n_m"}
FRAME_FACTOR = {"K5": "side_cross_frame_factor", "K6": "centre_cross_frame_factor",
                "K7": "centre_main_throat_factor", "K8": "centre_main_tip_factor",
                "K9": "side_main_throat_factor", "K10": "side_main_tip_factor"}

def layout_parameter(n: int, axis: str) -> str:
    """Run-time parameter of a point's place on the head (``axis`` lateral or along)."""
    return f"racket.stringbed.layout.{POINT_NAMES[n]}_{axis}_m"


def rest_length_parameter(a: int, b: int) -> str:
    return f"racket.stringbed.rest_length.{POINT_NAMES[a]}_to_{POINT_NAMES[b]}_m"


# The 24 springs of the listing, in its order: (end A, end B, base stiffness, frame factor).
# Ends are listing numbers: 41..49 particles, 29..40 frame points.
SPRINGS = (
    (40, 41, "KS3", "K9"), (41, 39, "KS4", "K5"), (41, 44, "KS3", None), (42, 41, "KS4", None),
    (29, 42, "KS1", "K7"), (42, 45, "KS1", None), (43, 42, "KS4", None), (30, 43, "KS3", "K9"),
    (43, 46, "KS3", None), (31, 43, "KS4", "K5"), (44, 38, "KS2", "K6"), (44, 47, "KS3", None),
    (45, 44, "KS2", None), (45, 48, "KS1", None), (46, 45, "KS2", None), (46, 49, "KS3", None),
    (32, 46, "KS2", "K6"), (47, 37, "KS4", "K5"), (47, 36, "KS3", "K10"), (48, 47, "KS4", None),
    (48, 35, "KS1", "K8"), (49, 48, "KS4", None), (49, 34, "KS3", "K10"), (33, 49, "KS4", "K5"),
)
# The listing writes this one spring's pre-tension ST0/KS4*K5 where its siblings have
# ST0/(KS*K): by operator precedence its initial tension is K5^2 * ST0 (docs/decisions.md).
LISTING_PRECEDENCE_SPRING = (31, 43)

def spring_lengths(pos: dict[int, tuple[float, float]]) -> np.ndarray:
    """Each spring's length in :data:`SPRINGS` order from the layout's positions: one vectorised
    hypot, the same numbers as one call per spring in half the time (13 us against 25; a batch over
    tensions computes them for every variant)."""
    ends = np.array([(*pos[a], *pos[b]) for a, b, _, _ in SPRINGS])
    return np.hypot(ends[:, 0] - ends[:, 2], ends[:, 1] - ends[:, 3])


def check_geometry(geometry: dict[str, float]) -> None:
    pos = layout(geometry)
    coincide = np.flatnonzero(spring_lengths(pos) <= 0)
    if coincide.size:
        a, b, _, _ = SPRINGS[coincide[0]]
        raise InputError("racket.stringbed.geometry", f"points {POINT_NAMES[a]} and {POINT_NAMES[b]} coincide",
                         "check the stringbed.geometry lengths")
    if pos[35][1] <= pos[49][1] or pos[31][0] <= pos[43][0]:
        raise InputError("racket.stringbed.geometry", "the frame points must lie outside the string grid")


@dataclass
class StringbedHandle:
    nodes: dict[tuple[int, int], me.Point]
    deflections: dict[tuple[int, int], sm.Expr]
    rates: dict[tuple[int, int], sm.Expr]
    lateral: dict[tuple[int, int], sm.Symbol]  # each particle's place on the head, from the pin
    along: dict[tuple[int, int], sm.Symbol]
    head: me.ReferenceFrame
    pin: me.Point

    def blend(self, asm: Assembly, weights: dict[tuple[int, int], sm.Expr]) -> me.Point:
        """The point at the weighted mean of the particles (weights summing to one), moving as
        that mean does: with one weight 1 and the others 0 it is that particle exactly."""
        import sympy as sm

        F = self.head

        def mean(values):
            return sum((weights[p] * values[p] for p in weights), sm.S.Zero)

        point = self.pin.locatenew("struck_point", mean(self.lateral) * F.x + mean(self.along) * F.z
                                   + mean(self.deflections) * F.y)
        point.set_vel(F, mean(self.rates) * F.y)
        asm.carry(point, self.pin, F, moving=True)
        return point


def _p(asm: Assembly, name: str) -> sm.Symbol:
    return asm.param(f"racket.stringbed.{name}")


def add_stringbed(asm: Assembly, F: me.ReferenceFrame, pin: me.Point) -> StringbedHandle:
    """Nine string particles on head F, their 24 springs, and a normal load on each particle
    (``racket.stringbed.node_load_n.R_C``, zero unless a static test hangs a weight)."""
    import sympy as sm
    import sympy.physics.mechanics as me

    points: dict[int, me.Point] = {}
    nodes, deflections, rates = {}, {}, {}
    speeds: dict[int, sm.Function] = {}
    lateral = {n: asm.param(layout_parameter(n, "lateral")) for n in range(29, 50)}
    along = {n: asm.param(layout_parameter(n, "along")) for n in range(29, 50)}
    for n in range(29, 41):
        points[n] = pin.locatenew(f"P{n}", lateral[n] * F.x + along[n] * F.z)
        points[n].v2pt_theory(pin, asm.N, F)
    mass = _p(asm, "node_mass_kg")
    for point, n in LISTING_PARTICLE.items():
        q, u = asm.coordinate(f"string_{point[0]}_{point[1]}")
        node = pin.locatenew(f"P{n}", lateral[n] * F.x + along[n] * F.z + q * F.y)
        node.set_vel(F, u * F.y)
        asm.carry(node, pin, F, moving=True)
        points[n] = node
        nodes[point] = node
        deflections[point] = q
        rates[point] = u
        speeds[n] = u
        asm.add_body(me.Particle(f"string_particle_{n}", node, mass))
        load = asm.param(f"racket.stringbed.node_load_n.{point[0]}_{point[1]}")
        # No string damping in the thesis; the option exists to let a dynamic run settle.
        damping = -_p(asm, "damping_ns_m") * u
        asm.add_force(node, mass * asm.gravity + (load + damping) * F.y)
        asm.add_potential(-load * q)
        asm.add_output(f"string_deflection_{point[0]}_{point[1]}_m", q, "m")
    tension0 = _p(asm, "initial_tension_n")
    precedence = _p(asm, "listing_precedence")
    for a, b, base, factor in SPRINGS:
        k = _p(asm, BASE_STIFFNESS[base]) * (_p(asm, FRAME_FACTOR[factor]) if factor else 1)
        pretension = tension0
        if (a, b) == LISTING_PRECEDENCE_SPRING:
            pretension = tension0 * (1 + precedence * (_p(asm, FRAME_FACTOR[factor]) ** 2 - 1))
        rest = asm.param(rest_length_parameter(a, b))
        span = points[b].pos_from(points[a])
        length = sm.sqrt(span.dot(span))
        tension = k * (length - rest) + pretension
        asm.add_potential(k * (length - rest) ** 2 / 2 + pretension * (length - rest))
        if asm.formulation == "reference":
            pull = tension / length * span  # on A toward B; B feels the opposite
            asm.add_force(points[a], pull)
            asm.add_force(points[b], -pull)
            continue
        # Both ends ride on the head (the anchors fixed in it, the particles along its normal F2)
        # and the spring pulls along the line joining them, so it does work only through the
        # particles' own speeds: on each, the pull's component along F2. Given so, as generalised
        # forces, instead of as a pair of forces that Kane's method projects onto every speed of
        # the frame only for the projections to cancel (the reference formulation).
        along_normal = tension / length * span.dot(F.y)
        if a in speeds:
            asm.add_generalised_force(speeds[a], along_normal)
        if b in speeds:
            asm.add_generalised_force(speeds[b], -along_normal)
    return StringbedHandle(nodes, deflections, rates, {p: lateral[n] for p, n in LISTING_PARTICLE.items()},
                           {p: along[n] for p, n in LISTING_PARTICLE.items()}, F, pin)


def stringbed_parameters(racket, variant: str = "equation") -> dict[str, float]:
    """Run-time parameters of the stringbed from a racket preset. ``variant`` 'listing' gives
    spring P31-P43 the listing's pre-tension K5^2 ST0."""
    section = {k[len("stringbed."):]: v for k, v in racket.values.items() if k.startswith("stringbed.")}
    geometry = {name: section[f"geometry.{name}"] for name in GEOMETRY}
    pos = layout(geometry)
    out = {f"racket.stringbed.{name}": section[name] for name in
           ("node_mass_kg", "initial_tension_n", *BASE_STIFFNESS.values(), *FRAME_FACTOR.values())}
    out["racket.stringbed.listing_precedence"] = 1.0 if variant == "listing" else 0.0
    out["racket.stringbed.damping_ns_m"] = 0.0
    for n, (x, z) in pos.items():
        out[layout_parameter(n, "lateral")] = x
        out[layout_parameter(n, "along")] = z
    for (a, b, _, _), length in zip(SPRINGS, spring_lengths(pos).tolist(), strict=True):
        out[rest_length_parameter(a, b)] = length
    for r, c in POINTS:
        out[f"racket.stringbed.node_load_n.{r}_{c}"] = 0.0
    return out
