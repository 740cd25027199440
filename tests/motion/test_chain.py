import math

import numpy as np
import pytest
import sympy as sm
import sympy.physics.mechanics as me

from backhand import InputError
from backhand.motion import ChainParameters, chain_state
from backhand.motion import rotations as rot
from motion_analytic import analytic_motion

P = ChainParameters.listing()


def test_body321_matches_sympy_and_inverts():
    q = np.array([0.7, -0.4, 2.1])
    a, b = me.ReferenceFrame("a"), me.ReferenceFrame("b")
    b.orient_body_fixed(a, tuple(sm.Float(x) for x in q), "321")
    expected = np.array(a.dcm(b).evalf(), dtype=float)  # columns: b's axes in a
    np.testing.assert_allclose(rot.matrix(*q), expected, atol=1e-14)
    np.testing.assert_allclose(rot.angles(rot.matrix(*q)), q, atol=1e-12)


def test_fixed_thorax_rotation_is_the_listings():
    # DIRCOS(INTNA, A, BODY321, -pi/2, -pi/2, 0): A1 = INTNA3, A2 = INTNA1, A3 = INTNA2.
    np.testing.assert_allclose(rot.matrix(-math.pi / 2, -math.pi / 2, 0.0),
                               [[0, 1, 0], [0, 0, 1], [1, 0, 0]], atol=1e-15)


def _state(t, seed=0):
    return chain_state(t, *analytic_motion(t, seed), P)


def test_geometry_is_the_listings():
    s = _state(np.linspace(0, 1, 7))
    pts = s.points

    def dist(a, b):
        return np.linalg.norm(pts[a].position - pts[b].position, axis=1)

    np.testing.assert_allclose(dist("thorax_centre", "shoulder"), P.thorax_to_shoulder_m)
    np.testing.assert_allclose(dist("shoulder", "elbow"), P.upper_arm_length_m)
    np.testing.assert_allclose(dist("elbow", "wrist"), P.forearm_length_m)
    hand = math.hypot(P.wrist_to_hand_com_m, P.hand_com_offset_m)
    np.testing.assert_allclose(dist("wrist", "hand_com"), hand)
    r = s.bodies["hand"].rotation
    eye = np.broadcast_to(np.eye(3), r.shape)
    np.testing.assert_allclose(np.einsum("kij,kil->kjl", r, r), eye, atol=1e-13)
    np.testing.assert_allclose(np.linalg.det(r), 1.0)


def test_velocities_and_accelerations_are_derivatives_of_positions():
    t0, h = 0.37, 1e-5
    s = _state(np.array([t0 - h, t0, t0 + h]))
    for name, p in s.points.items():
        fd_v = (p.position[2] - p.position[0]) / (2 * h)
        fd_a = (p.velocity[2] - p.velocity[0]) / (2 * h)
        np.testing.assert_allclose(p.velocity[1], fd_v, rtol=1e-6, atol=1e-7, err_msg=name)
        np.testing.assert_allclose(p.acceleration[1], fd_a, rtol=1e-6, atol=1e-5, err_msg=name)
    # An arbitrary body-fixed point as well.
    p = s.point("hand", [0.1, -0.2, 0.3])
    np.testing.assert_allclose(p.velocity[1], (p.position[2] - p.position[0]) / (2 * h), rtol=1e-6)


@pytest.mark.parametrize("body", ["thorax", "upper_arm", "forearm", "hand"])
def test_angular_velocity_from_rotation_matrices(body):
    t0, h = 0.61, 1e-5
    k = _state(np.array([t0 - h, t0, t0 + h]), seed=4).bodies[body]
    r = k.rotation
    skew = (r[2] - r[0]) / (2 * h) @ r[1].T  # dR/dt R^T = [omega]x
    omega = np.array([skew[2, 1], skew[0, 2], skew[1, 0]])
    np.testing.assert_allclose(skew, -skew.T, atol=1e-6)
    np.testing.assert_allclose(k.angular_velocity[1], omega, rtol=1e-6, atol=1e-7)
    fd_alpha = (k.angular_velocity[2] - k.angular_velocity[0]) / (2 * h)
    np.testing.assert_allclose(k.angular_acceleration[1], fd_alpha, rtol=1e-6, atol=1e-5)


def test_bad_shapes_and_parameters_are_refused():
    with pytest.raises(InputError):
        chain_state([0.0, 1.0], np.zeros((3, 14)), np.zeros((2, 14)), np.zeros((2, 14)))
    with pytest.raises(InputError) as err:
        ChainParameters.listing(upper_arm_length_m=-0.3)
    assert err.value.field == "chain.upper_arm_length_m"
    assert ChainParameters.listing_names()["upper_arm_length_m"] == "L4"


def test_a_state_at_some_of_its_samples_is_the_state_computed_there():
    t = np.linspace(0.0, 1.0, 41)
    rows = np.arange(0, 41, 4)
    part, direct = _state(t).at(rows), _state(t[rows])
    np.testing.assert_array_equal(part.time, t[rows])
    for name, body in direct.bodies.items():
        for field in ("rotation", "angular_velocity", "angular_acceleration"):
            np.testing.assert_allclose(getattr(part.bodies[name], field), getattr(body, field), rtol=1e-13,
                                       atol=1e-13, err_msg=f"{name}.{field}")
    for name, point in direct.points.items():
        for field in ("position", "velocity", "acceleration"):
            np.testing.assert_allclose(getattr(part.points[name], field), getattr(point, field), rtol=1e-13,
                                       atol=1e-13, err_msg=f"{name}.{field}")
    for a, b in zip(part.inputs, direct.inputs, strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-13, atol=1e-13)


def _same_state(a, b):
    for name, body in a.bodies.items():
        for field in ("rotation", "angular_velocity", "angular_acceleration"):
            np.testing.assert_array_equal(getattr(b.bodies[name], field), getattr(body, field), err_msg=name)
        np.testing.assert_array_equal(b.bodies[name].origin.position, body.origin.position, err_msg=name)
    for name, point in a.points.items():
        for field in ("position", "velocity", "acceleration"):
            np.testing.assert_array_equal(getattr(b.points[name], field), getattr(point, field), err_msg=name)


def test_a_chain_that_shares_the_upper_arm_of_another_is_the_chain_computed_whole():
    """A torque-driven run's chain takes the prescribed chain's thorax and upper arm where the
    two agree there: the same numbers to the bit; where they do not agree, nothing is taken."""
    t = np.linspace(0.0, 1.0, 21)
    prescribed = _state(t)
    q, qd, qdd = (a.copy() for a in prescribed.inputs)
    for a in (q, qd, qdd):
        a[:, 11:] += 0.1 * np.sin(3 * t)[:, None]  # the forearm's rotation and the wrist change
    whole, shared = chain_state(t, q, qd, qdd, prescribed.params), chain_state(t, q, qd, qdd, prescribed.params,
                                                                                upper=prescribed)
    _same_state(whole, shared)
    assert shared.bodies["upper_arm"] is prescribed.bodies["upper_arm"]
    assert not np.array_equal(shared.bodies["hand"].rotation, prescribed.bodies["hand"].rotation)
    q[:, 7] += 0.2  # now the shoulder differs too: the upper arm must be computed
    moved = chain_state(t, q, qd, qdd, prescribed.params, upper=prescribed)
    assert moved.bodies["upper_arm"] is not prescribed.bodies["upper_arm"]
    _same_state(chain_state(t, q, qd, qdd, prescribed.params), moved)


@pytest.mark.parametrize("shape", [(3,), (200, 3), (4, 5, 3)])
def test_the_chains_cross_product_is_numpys_to_the_bit(shape):
    rng = np.random.default_rng(7)
    a = rng.normal(size=shape) * 10.0 ** rng.uniform(-4, 4, size=shape)
    b = rng.normal(size=shape)
    assert np.array_equal(rot.cross(a, b), np.cross(a, b))
    one = a.reshape(-1, 3)[0]  # one vector against many: broadcast as numpy does
    assert np.array_equal(rot.cross(one, b), np.cross(one, b))
