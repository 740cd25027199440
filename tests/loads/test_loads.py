import math

import numpy as np
import pytest

from backhand import InputError
from backhand.loads import Couple, ExternalLoads, PointForce, joint_loads, kane
from backhand.motion import ChainParameters, chain_state
from backhand.motion.columns import INDEX, N_SIGNALS
from motion_analytic import analytic_motion

P = ChainParameters.listing()
G = 9.81


def _horizontal_arm(m=3, thorax_velocity=(0.0, 0.0, 0.0)):
    """Thorax pitched so that A1 (and with zero joint angles B1 = C1 = D1) is horizontal, -N1,
    and A2 = B2 = C2 = D2 is vertical; the chain held still (or carried at constant velocity)."""
    q = np.zeros((m, N_SIGNALS))
    q[:, INDEX["thorax_pitch"]] = -math.pi / 2
    qd = np.zeros((m, N_SIGNALS))
    qd[:, :3] = thorax_velocity
    return chain_state(np.arange(m) * 0.1, q, qd, np.zeros((m, N_SIGNALS)), P)


@pytest.mark.parametrize("method", ["kane", "newton-euler"])
def test_statics_of_a_horizontal_arm(method):
    state = _horizontal_arm()
    np.testing.assert_allclose(state.bodies["upper_arm"].axis(1)[0], [-1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(state.bodies["hand"].axis(2)[0], [0, 0, 1], atol=1e-15)
    loads = joint_loads(state, method=method)
    mb, mc, md = P.upper_arm_mass_kg, P.forearm_mass_kg, P.hand_mass_kg
    l3, l4, l6, l7, l9 = (P.shoulder_to_upper_arm_com_m, P.upper_arm_length_m, P.elbow_to_forearm_com_m,
                          P.forearm_length_m, P.wrist_to_hand_com_m)
    # By hand: each joint holds up the weight beyond it; its torque is the sum of m g r about it.
    # The axis-3 of every segment is +N2 here, and a weight beyond the joint along -N1 needs a
    # positive moment about +N2 (r x F = (-r N1) x (-m g N3) = -r m g N2, balanced by +r m g N2).
    shoulder = G * (mb * l3 + mc * (l4 + l6) + md * (l4 + l7 + l9))
    elbow = G * (mc * l6 + md * (l7 + l9))
    wrist = G * md * l9
    row = loads.iloc[0]
    assert row["shoulder_torque_flexion_nm"] == pytest.approx(shoulder, rel=1e-12)
    assert row["elbow_torque_flexion_nm"] == pytest.approx(elbow, rel=1e-12)
    assert row["wrist_torque_flexion_nm"] == pytest.approx(wrist, rel=1e-12)
    # The joint forces push up along axis 2 (vertical) with the weight beyond the joint.
    assert row["elbow_force_y_n"] == pytest.approx(G * (mc + md), rel=1e-12)
    assert row["wrist_force_y_n"] == pytest.approx(G * md, rel=1e-12)
    assert row["elbow_force_n"] == pytest.approx(G * (mc + md), rel=1e-12)
    for name in ("shoulder_torque_external_rotation_nm", "shoulder_torque_horizontal_adduction_nm",
                 "elbow_torque_supination_nm", "elbow_torque_adduction_nm", "wrist_torque_ulnar_deviation_nm",
                 "elbow_force_x_n", "elbow_force_z_n"):
        assert abs(row[name]) < 1e-12, name


def test_statics_with_an_external_force_and_a_steadily_moving_thorax():
    state = _horizontal_arm(thorax_velocity=(0.3, -1.2, 0.5))  # Galilean: no change
    lift = PointForce("hand", [0.0, 0.0, 10.0], offset_m=[0.05, 0.0, 0.02])
    twist = Couple("forearm", [0.0, 0.0, 1.5])
    loads = joint_loads(state, external=ExternalLoads([lift], [twist]), method="kane").iloc[0]
    base = joint_loads(_horizontal_arm()).iloc[0]
    # The 10 N lift 0.05 m beyond the wrist (hand axis 1 = -N1) relieves each joint by 10 N x its arm.
    arm_from_shoulder = P.upper_arm_length_m + P.forearm_length_m + 0.05
    assert loads["shoulder_torque_flexion_nm"] == pytest.approx(base["shoulder_torque_flexion_nm"]
                                                                - 10.0 * arm_from_shoulder)
    assert loads["wrist_force_y_n"] == pytest.approx(base["wrist_force_y_n"] - 10.0)
    # The couple about N3 on the forearm: N3 = forearm axis 2, so the elbow resists it along -C2.
    assert loads["elbow_torque_adduction_nm"] == pytest.approx(-1.5)
    # The lift's offset along D3 (= +N2) gives a moment about N1 = -D1, seen as no D2/D3 component.
    assert loads["wrist_torque_ulnar_deviation_nm"] == pytest.approx(0.0, abs=1e-12)


def _random_loads(m, rng, state):
    forces = []
    for body in ("upper_arm", "forearm", "hand", "hand", "forearm"):
        forces.append(PointForce(body, rng.normal(size=(m, 3)) * 40, offset_m=rng.normal(size=3) * 0.1))
    hand_point = state.point("hand", [0.06, 0.03, -0.04]).position
    forces.append(PointForce("hand", rng.normal(size=3) * 25, position_m=hand_point))
    couples = [Couple(b, rng.normal(size=(m, 3)) * 2) for b in ("upper_arm", "forearm", "hand")]
    return ExternalLoads(forces, couples)


def test_kane_equals_newton_euler_on_a_moving_chain():
    m = 60
    rng = np.random.default_rng(11)
    t = np.linspace(-0.1, 0.1, m)
    params = ChainParameters.listing(upper_arm_mass_kg=1.3, hand_inertia_2_kg_m2=0.004, hand_com_offset_m=-0.02)
    state = chain_state(t, *analytic_motion(t, seed=5, scale=2.0), params)
    external = _random_loads(m, rng, state)
    k = joint_loads(state, external=external, method="kane")
    n = joint_loads(state, external=external, method="newton-euler")
    scale = np.abs(n.to_numpy()).max()
    assert scale > 10.0  # a real test: large dynamic loads
    np.testing.assert_allclose(k.to_numpy(), n.to_numpy(), rtol=1e-10, atol=1e-10 * scale)
    assert list(k.columns) == list(n.columns)


def test_kane_repeats_itself_exactly():
    """The cached kernel gives the same loads on every call (its speed is `backhand bench`'s
    joint_loads_100_samples_ms, not a test's)."""
    t = np.linspace(0.0, 0.05, 100)
    state = chain_state(t, *analytic_motion(t, seed=2), P)
    external = _random_loads(100, np.random.default_rng(1), state)
    first = joint_loads(state, external=external)
    again = joint_loads(state, external=external)
    assert first.equals(again)


def test_bad_requests_are_refused():
    state = _horizontal_arm()
    with pytest.raises(InputError) as err:
        joint_loads(state, method="lagrange")
    assert err.value.field == "method"
    with pytest.raises(InputError):
        joint_loads(state, ChainParameters.listing(forearm_length_m=0.3))
    with pytest.raises(InputError) as err:
        ExternalLoads([PointForce("racket", [0, 0, 1], offset_m=[0, 0, 0])])
    assert "body" in err.value.field
    with pytest.raises(InputError):
        ExternalLoads([PointForce("hand", [0, 0, 1])])
    with pytest.raises(InputError):
        joint_loads(state, external=ExternalLoads([PointForce("hand", np.zeros((5, 3)), offset_m=[0, 0, 0])]))


def test_kane_cache_key_is_stable():
    assert kane.cache_key() == kane.cache_key() and kane.cache_key().startswith(f"kane-chain-{kane.source_hash()}")


def test_the_compiled_joint_loads_are_the_numpy_modules(monkeypatch):
    # The kernel is a rewrite of the numpy module's statements, compiled by the models' translator:
    # at random arguments (angles, rates, parameters, loads) the two give the same numbers.
    rng = np.random.default_rng(3)
    x = rng.normal(size=(len(kane.kane_derivation.ARGUMENTS), 37))
    compiled = kane.joint_load_rows(x)
    assert kane.joint_load_kernel() is not None
    reference = kane.compiled().joint_loads(x)
    assert compiled.shape == reference.shape == (len(kane.kane_derivation.UNKNOWNS), 37)
    np.testing.assert_allclose(compiled, reference, rtol=1e-12, atol=1e-12 * np.abs(reference).max())
    # and the numba setting keeps the numpy module
    kane.joint_load_kernel.cache_clear()
    monkeypatch.setenv("BACKHAND_COMPILER", "numba")
    try:
        assert kane.joint_load_kernel() is None
        np.testing.assert_array_equal(kane.joint_load_rows(x), reference)
    finally:
        kane.joint_load_kernel.cache_clear()
