"""Symbolic joint loads of the prescribed chain by Kane's method with auxiliary speeds.

This follows the listing (Appendix 1): the chain's motion is fully prescribed, and fourteen
auxiliary generalised speeds are added that the real motion keeps at zero:

* U11..U13: translation of the forearm's elbow point PE relative to the upper arm's P2, along
  C1..C3; U14..U16: translation of the hand's PW relative to the forearm's P5, along D1..D3;
* U37..U39: extra angular velocity of B relative to A along B1..B3; U40..U42: of C relative to
  B along C1..C3; U43, U44: of D relative to C along D2, D3.

The generalised active and inertia forces for those speeds, F_r + F*_r = 0, are linear in the
fourteen unknown joint loads (elbow force FEX..FEZ along C axes, wrist force FWX..FWZ along D
axes, shoulder torques TORB1..3 along B axes, elbow TORC1..3 along C, wrist TORD2, TORD3 along
D2, D3), which they bring into evidence. Everything else (gravity, the external loads on each
bone, inertia) is known from the prescribed motion.

Inputs of the resulting expressions, in order (see :data:`ARGUMENTS`): the 14 prescribed
values, their rates and accelerations; 20 parameters; per loaded bone one force (N frame)
at a body-fixed point (body axes, from the bone's origin joint) and one couple (N frame).
"""

from __future__ import annotations

import sympy as sm
import sympy.physics.mechanics as me

from backhand.motion.columns import SIGNALS

DERIVATION_VERSION = "1"

UNKNOWNS = ("FEX", "FEY", "FEZ", "FWX", "FWY", "FWZ", "TORB1", "TORB2", "TORB3",
            "TORC1", "TORC2", "TORC3", "TORD2", "TORD3")
PARAMETERS = ("MB", "MC", "MD", "IB1", "IB2", "IB3", "IC1", "IC2", "IC3", "ID1", "ID2", "ID3",
              "L2", "L3", "L4", "L6", "L7", "L9", "L35", "G")
BODY_CODES = ("B", "C", "D")


def argument_names() -> list[str]:
    names = [s.listing for s in SIGNALS]
    names += [n + "_D" for n in names[:14]] + [n + "_DD" for n in names[:14]]
    names += list(PARAMETERS)
    for b in BODY_CODES:
        names += [f"F{b}{i}" for i in "XYZ"] + [f"R{b}{i}" for i in "123"] + [f"T{b}{i}" for i in "XYZ"]
    return names


ARGUMENTS = tuple(argument_names())


def derive() -> tuple[list[sm.Expr], list[sm.Symbol]]:
    """The 14 joint loads (in :data:`UNKNOWNS` order) as expressions of :data:`ARGUMENTS`."""
    t = me.dynamicsymbols._t
    listing = [s.listing for s in SIGNALS]
    q = me.dynamicsymbols(" ".join(n.lower() for n in listing))
    fixx, fixy, fixz, ana3, ana2, ana1, aab3, aab2, aab1, abc3, abc2, abc1, acd3, acd2 = q
    aux = me.dynamicsymbols("u11:17") + me.dynamicsymbols("u37:45")
    u11, u12, u13, u14, u15, u16, u37, u38, u39, u40, u41, u42, u43, u44 = aux
    p = {n: sm.Symbol(n.lower()) for n in PARAMETERS}
    loads = {}
    for b in BODY_CODES:
        code = b.lower()
        loads[b] = (sm.symbols(f"f{code}x:z"), sm.symbols(f"r{code}1:4"), sm.symbols(f"t{code}x:z"))
    unknown = {n: sm.Symbol(n.lower()) for n in UNKNOWNS}

    # Frames, as the listing's DIRCOS statements.
    N, INTNA, A, B, C, D = (me.ReferenceFrame(n) for n in ("N", "INTNA", "A", "B", "C", "D"))
    INTNA.orient_body_fixed(N, (ana3, ana2, ana1), "321")
    A.orient_body_fixed(INTNA, (-sm.pi / 2, -sm.pi / 2, 0), "321")
    B.orient_body_fixed(A, (aab3, aab2, aab1), "321")
    C.orient_body_fixed(B, (abc3, abc2, abc1), "321")
    D.orient_body_fixed(C, (acd3, acd2, 0), "321")
    # Auxiliary rotations on top of the prescribed relative angular velocities.
    B.set_ang_vel(A, B.ang_vel_in(A) + u37 * B.x + u38 * B.y + u39 * B.z)
    C.set_ang_vel(B, C.ang_vel_in(B) + u40 * C.x + u41 * C.y + u42 * C.z)
    D.set_ang_vel(C, D.ang_vel_in(C) + u43 * D.y + u44 * D.z)

    # Points and velocities, as the listing's position vectors and V2PTS statements.
    O = me.Point("O")
    O.set_vel(N, 0)
    PO = O.locatenew("PO", fixx * N.x + fixy * N.y + fixz * N.z)
    PO.set_vel(N, PO.pos_from(O).dt(N))
    P1 = PO.locatenew("P1", p["L2"] * A.x)
    P1.v2pt_theory(PO, N, A)
    BO = P1.locatenew("BO", p["L3"] * B.x)
    BO.v2pt_theory(P1, N, B)
    P2 = P1.locatenew("P2", p["L4"] * B.x)
    P2.v2pt_theory(P1, N, B)
    PE = P2.locatenew("PE", 0)  # Q11..Q13 are zero; only their speeds U11..U13 enter
    PE.set_vel(N, P2.vel(N) + u11 * C.x + u12 * C.y + u13 * C.z)
    CO = PE.locatenew("CO", p["L6"] * C.x)
    CO.v2pt_theory(PE, N, C)
    P5 = PE.locatenew("P5", p["L7"] * C.x)
    P5.v2pt_theory(PE, N, C)
    PW = P5.locatenew("PW", 0)
    PW.set_vel(N, P5.vel(N) + u14 * D.x + u15 * D.y + u16 * D.z)
    DO = PW.locatenew("DO", p["L9"] * D.x + p["L35"] * D.y)
    DO.v2pt_theory(PW, N, D)
    origins = {"B": (P1, B), "C": (PE, C), "D": (PW, D)}
    load_points = {}
    for b, (origin, frame) in origins.items():
        r = loads[b][1]
        point = origin.locatenew(f"R{b}", r[0] * frame.x + r[1] * frame.y + r[2] * frame.z)
        point.v2pt_theory(origin, N, frame)
        load_points[b] = point

    zero_aux = {u: 0 for u in aux}
    zero_aux.update({u.diff(t): 0 for u in aux})

    def real(vec):
        return me.msubs(vec, zero_aux)

    masses = {"B": p["MB"], "C": p["MC"], "D": p["MD"]}
    centres = {"B": BO, "C": CO, "D": DO}
    frames = {"B": B, "C": C, "D": D}
    bodies = {}
    for b in BODY_CODES:
        fr = frames[b]
        inertia = me.inertia(fr, p[f"I{b}1"], p[f"I{b}2"], p[f"I{b}3"])
        omega = real(fr.ang_vel_in(N))
        alpha = real(omega.dt(N))
        acc = real(real(centres[b].vel(N)).dt(N))
        # Inertia force at the mass centre and inertia torque (Kane's F* terms).
        f_star = -masses[b] * acc
        t_star = -(inertia.dot(alpha) + omega.cross(inertia.dot(omega)))
        bodies[b] = (f_star, t_star)

    gravity = p["G"] * N.z
    fe = unknown["FEX"] * C.x + unknown["FEY"] * C.y + unknown["FEZ"] * C.z
    fw = unknown["FWX"] * D.x + unknown["FWY"] * D.y + unknown["FWZ"] * D.z
    torb = unknown["TORB1"] * B.x + unknown["TORB2"] * B.y + unknown["TORB3"] * B.z
    torc = unknown["TORC1"] * C.x + unknown["TORC2"] * C.y + unknown["TORC3"] * C.z
    tord = unknown["TORD2"] * D.y + unknown["TORD3"] * D.z

    equations = []
    for u in aux:
        def partial(vec, u=u):
            return vec.diff(u, N)

        w_b, w_c, w_d = (partial(frames[b].ang_vel_in(N)) for b in BODY_CODES)
        total = 0
        for b in BODY_CODES:
            f_star, t_star = bodies[b]
            v_com = partial(centres[b].vel(N))
            w_r = partial(frames[b].ang_vel_in(N))
            force, _, torque = loads[b]
            f_ext = force[0] * N.x + force[1] * N.y + force[2] * N.z
            t_ext = torque[0] * N.x + torque[1] * N.y + torque[2] * N.z
            total += v_com.dot(f_star + masses[b] * gravity) + w_r.dot(t_star + t_ext)
            total += partial(load_points[b].vel(N)).dot(f_ext)
        # Joint loads: each acts on the distal body and, reversed, on the proximal one.
        total += (partial(PE.vel(N)) - partial(P2.vel(N))).dot(fe)
        total += (partial(PW.vel(N)) - partial(P5.vel(N))).dot(fw)
        total += w_b.dot(torb) + (w_c - w_b).dot(torc) + (w_d - w_c).dot(tord)
        equations.append(total)

    unknowns = [unknown[n] for n in UNKNOWNS]
    matrix, rhs = sm.linear_eq_to_matrix([sm.expand(e, deep=False) for e in equations], unknowns)
    # Each auxiliary speed brings exactly one joint load into evidence, so the coefficient
    # matrix is a constant (signed) permutation; anything else means a mistake in the model.
    matrix = matrix.applyfunc(lambda e: e if e.is_number else sm.simplify(e))
    if not all(e.is_number for e in matrix):
        raise RuntimeError("auxiliary-speed equations are not decoupled in the joint loads")
    solution = list(matrix.inv() * rhs)

    # Plain symbols for the prescribed inputs: accelerations first, then rates, then values.
    names = ARGUMENTS
    values = [sm.Symbol(n.lower()) for n in names[:14]]
    rates = [sm.Symbol(n.lower()) for n in names[14:28]]
    accels = [sm.Symbol(n.lower()) for n in names[28:42]]
    swap = {qi.diff(t, 2): a for qi, a in zip(q, accels, strict=True)}
    swap.update({qi.diff(t): r for qi, r in zip(q, rates, strict=True)})
    swap.update(dict(zip(q, values, strict=True)))
    solution = [me.msubs(e, swap) for e in solution]
    arguments = values + rates + accels + [p[n] for n in PARAMETERS]
    for b in BODY_CODES:
        arguments += list(loads[b][0]) + list(loads[b][1]) + list(loads[b][2])
    leftover = set().union(*(e.free_symbols for e in solution)) - set(arguments) - {t}
    if leftover:
        raise RuntimeError(f"unexpected symbols in the joint loads: {sorted(map(str, leftover))}")
    return solution, arguments
