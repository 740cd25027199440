"""The tennis ball: a point mass with a visco-elastic contact and friction (thesis 3.3.4, 5.5).

Normal force (Eq. 3.3), acting while the ball presses on the surface::

    P = (k d + c d') * ramp(t),     k = a_k |v_in| + b_k,   c = a_c |v_in| + b_c

with ``d`` the penetration along the surface normal, ``v_in`` the inbound normal speed of the
impact and the linear fits of Table 5.9 (the listing's 1549.1 |v| + 16522 N/m and
1.1934 |v| - 3.0662 Ns/m). The ramp is the quintic smooth step, 0.1 ms long in the listing and
0.5 ms in the text (5.5.1); the listing's length is the default. The ball leaves when
``k d + c d'`` falls to zero.

Friction (Eq. 3.4): ``mu P`` in the plane of the surface, either against the sliding velocity
(the text) or, as the listing writes it, against the ball's in-plane offset from the struck
particle (``friction_law = "listing"``; the default is the text, see docs/decisions.md); both are regularised
(``v / sqrt(|v|^2 + eps^2)``) so the right-hand side stays smooth.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sm
import sympy.physics.mechanics as me

from backhand.mechanics.assembly import Assembly


@dataclass
class BallHandle:
    point: me.Point
    position: list  # coordinates in base components
    velocity: list


def add_ball(asm: Assembly) -> BallHandle:
    """The ball as a particle with three translational coordinates in the base frame."""
    qs, us = zip(*(asm.coordinate(f"ball.{axis}") for axis in "xyz"), strict=True)
    point = asm.origin.locatenew("ball", qs[0] * asm.base.x + qs[1] * asm.base.y + qs[2] * asm.base.z)
    point.set_vel(asm.base, us[0] * asm.base.x + us[1] * asm.base.y + us[2] * asm.base.z)
    if asm.moving_base:
        asm.carry(point, asm.origin, asm.base, moving=True)
    mass = asm.param("ball.mass_kg")
    asm.add_body(me.Particle("ball_particle", point, mass))
    asm.add_force(point, mass * asm.gravity)
    for axis, q, u in zip("xyz", qs, us, strict=True):
        asm.add_output(f"ball_position_{axis}_m", q, "m")
        asm.add_output(f"ball_velocity_{axis}_m_s", u, "m/s")
    return BallHandle(point, list(qs), list(us))


def add_contact(asm: Assembly, ball: BallHandle, surface: me.Point, normal: me.Vector,
                friction: sm.Expr | None = None, weight: sm.Expr = sm.S.One, label: str = "",
                carrier: me.ReferenceFrame | None = None,
                reaction_points: list[tuple[me.Point, sm.Expr]] | None = None) -> sm.Expr:
    """The ball pressing on a surface point with the given unit normal (pointing to the side
    the ball comes from). ``weight`` (0 or 1, a parameter) switches this contact on, so one
    compiled model can strike any of several points. Returns the normal force expression.

    As in the listing, the force on the ball and its reaction on the string particle act at
    two different points once the ball has slid or sunk in, so together they form a small
    couple that angular momentum does not balance. With ``carrier`` (the racket head) and the
    parameter ``ball.contact_couple_on_head`` = 1 the head takes the opposite couple, which
    restores conservation of angular momentum; the faithful default is 0."""
    k = asm.param("ball.contact_stiffness_n_m")
    c = asm.param("ball.contact_damping_ns_m")
    active = asm.param("ball.in_contact")
    ramp = asm.input("ramp.ball_force")
    offset = ball.point.pos_from(surface)
    relative_velocity = ball.point.vel(asm.N) - surface.vel(asm.N)
    if carrier is not None and asm.formulation == "lean":  # in the carrier's axes, as the normal
        offset, relative_velocity = offset.express(carrier), relative_velocity.express(carrier)
    depth = -offset.dot(normal)
    depth_rate = -relative_velocity.dot(normal)
    pressing = k * depth + c * depth_rate
    force = weight * active * ramp * pressing
    total = force * normal
    if friction is not None:
        # Two friction laws, blended by the parameter ball.friction_law (0 or 1):
        # 0 (Eq. 3.4): against the sliding velocity in the plane of the strings;
        # 1 (the listing, UNITVEC(P_P45_P50S)): against the ball's in-plane offset from the
        #   particle, so friction pulls the ball back towards the point it struck.
        sliding = relative_velocity - relative_velocity.dot(normal) * normal
        eps = asm.param("ball.friction_regularisation_m_s")
        drift = offset - offset.dot(normal) * normal
        delta = asm.param("ball.friction_offset_regularisation_m")
        law = asm.param("ball.friction_law")
        direction = ((1 - law) * sliding / sm.sqrt(sliding.dot(sliding) + eps**2)
                     + law * drift / sm.sqrt(drift.dot(drift) + delta**2))
        total = total - friction * force * direction
    # Conservative only without damping and after the ramp; energy tests use it so.
    asm.add_potential(weight * active * k * depth**2 / 2)
    asm.add_force(ball.point, total)
    if reaction_points is None:
        asm.add_force(surface, -total)
    else:  # the surface point is a blend of these points: each takes its share of the reaction
        for point, share in reaction_points:
            asm.add_force(point, -share * total)
    if carrier is not None:
        couple = asm.param("ball.contact_couple_on_head") * offset.cross(total)
        asm.add_torque(carrier, -couple)
    tag = f"_{label}" if label else ""
    asm.add_event(f"ball_leaves{tag}", weight * pressing + (1 - weight) * 1.0)
    asm.add_output(f"ball_force{tag}_n", force, "N", "normal force between ball and strings")
    asm.add_output(f"ball_penetration{tag}_m", depth * weight, "m")
    return force


def add_stringbed_contact(asm: Assembly, ball: BallHandle, strings, normal: me.Vector,
                          carrier: me.ReferenceFrame) -> sm.Expr:
    """The ball on whichever of the nine string particles the parameters ``ball.target.R_C``
    select (one of them 1, the others 0), with that particle's friction coefficient
    ``ball.friction_mu.R_C``. The struck point is the weighted blend of the nine particles, so
    one contact law is evaluated instead of nine (a third of the racket model's right-hand side)
    and a sweep over impact points still uses one compiled model. In the lean formulation the
    reaction acts at the blend too: the blend moves as the weighted mean of the particles, so the
    work done through each speed is the weighted sum of what the shares at the particles would do
    (the weights sum to one), and Kane's method projects one force instead of nine (the
    reference formulation's)."""
    from backhand.components.face import POINTS

    weights = {point: asm.param(f"ball.target.{point[0]}_{point[1]}") for point in POINTS}
    struck = strings.blend(asm, weights)
    mu = sum((w * asm.param(f"ball.friction_mu.{r}_{c}") for (r, c), w in weights.items()), sm.S.Zero)
    shares = [(strings.nodes[point], w) for point, w in weights.items()] if asm.formulation == "reference" else None
    force = add_contact(asm, ball, struck, normal, friction=mu, carrier=carrier, reaction_points=shares)
    for (r, c), w in weights.items():
        asm.add_output(f"ball_force_{r}_{c}_n", w * force, "N", "normal force between ball and this particle")
    return force
