"""The rigidly held racket: its mass properties against Table 5.5's whole racket, and its loads
on the hand against Newton's and Euler's laws in motions with known answers."""

import numpy as np
import pytest

from backhand.loads.held_racket import held_racket_loads, rigid_racket
from backhand.motion.chain import ChainParameters, chain_state
from backhand.motion.columns import INDEX, N_SIGNALS
from backhand.motion.rotations import matrix
from backhand.presets.racket import load_racket
from backhand.trials.reconstruct import GRIP_ORIENTATION_RAD, RACKET_GEOMETRY


@pytest.mark.parametrize("name", ["lm8-57", "lm-prestige-57"])
def test_parts_add_up_to_the_measured_whole_racket(name):
    """Handle and head parts (Table 5.5 E, F) combined give the whole frame's measured mass,
    balance point and transverse inertia (Table 5.5 'whole'), strings aside."""
    preset = load_racket(name)
    if "reference.unstrung_mass_kg" not in preset.values:
        pytest.skip("no whole-racket reference in this preset")
    racket = rigid_racket(name, RACKET_GEOMETRY[name].handle_to_centre_m)
    strings = 9 * preset["stringbed.node_mass_kg"]
    handle_point = preset["frame.handle_point_from_butt_m"]
    assert racket.mass_kg - strings == pytest.approx(preset["reference.unstrung_mass_kg"], rel=0.025)
    # With the strings put at the handle point they add no moment about it: the frame's own balance.
    frame_only = rigid_racket(name, 0.0)
    com_frame = handle_point + frame_only.com_from_handle_m * frame_only.mass_kg / (frame_only.mass_kg - strings)
    assert com_frame == pytest.approx(preset["reference.unstrung_com_from_butt_m"], abs=0.005)
    assert racket.inertia_kgm2[2] == pytest.approx(
        preset["frame.handle_inertia_longitudinal_kgm2"] + preset["frame.head_inertia_longitudinal_kgm2"])
    assert racket.inertia_kgm2[0] == pytest.approx(preset["reference.unstrung_inertia_transverse_kgm2"], rel=0.15)


def _state(values, rates, accelerations, params):
    return chain_state([0.0], values[None], rates[None], accelerations[None], params)


def test_a_translating_hand_carries_the_racket_with_force_m_times_g_minus_a():
    params = ChainParameters.listing()
    racket = rigid_racket("lm8-57", RACKET_GEOMETRY["lm8-57"].handle_to_centre_m)
    values, rates, accelerations = (np.zeros(N_SIGNALS) for _ in range(3))
    values[INDEX["elbow_flexion"]], values[INDEX["wrist_ulnar_deviation"]] = 0.4, 0.2
    rates[INDEX["thorax_y"]] = 3.0
    accelerations[INDEX["thorax_x"]], accelerations[INDEX["thorax_z"]] = 40.0, -15.0
    state = _state(values, rates, accelerations, params)
    loads = held_racket_loads(state, racket, GRIP_ORIENTATION_RAD, params)
    (force,), (couple,) = loads.forces, loads.couples
    expected = racket.mass_kg * (np.array([0.0, 0.0, -params.gravity_m_s2]) - np.array([40.0, 0.0, -15.0]))
    assert np.allclose(np.asarray(force.force_n)[0], expected, atol=1e-9)
    assert np.allclose(np.asarray(couple.torque_nm)[0], 0.0, atol=1e-12)


def test_a_hand_turning_from_rest_feels_minus_i_alpha_and_the_tangential_inertial_force():
    params = ChainParameters.listing(gravity_m_s2=0.0)
    racket = rigid_racket("lm8-75", RACKET_GEOMETRY["lm8-75"].handle_to_centre_m)
    values, rates, accelerations = (np.zeros(N_SIGNALS) for _ in range(3))
    accelerations[INDEX["wrist_flexion"]] = 200.0  # rad/s^2 about the wrist, from rest
    state = _state(values, rates, accelerations, params)
    hand = state.bodies["hand"]
    alpha = hand.angular_acceleration[0]
    assert np.linalg.norm(alpha) == pytest.approx(200.0)
    loads = held_racket_loads(state, racket, GRIP_ORIENTATION_RAD, params)
    grip = hand.rotation[0] @ matrix(*GRIP_ORIENTATION_RAD)
    inertia = grip @ np.diag(racket.inertia_kgm2) @ grip.T
    assert np.allclose(np.asarray(loads.couples[0].torque_nm)[0], -inertia @ alpha, atol=1e-12)
    com = params.com_offset("hand") + matrix(*GRIP_ORIENTATION_RAD) @ np.array([0, 0, racket.com_from_handle_m])
    arm = hand.rotation[0] @ com  # from the wrist, which is at rest
    assert np.allclose(np.asarray(loads.forces[0].force_n)[0], -racket.mass_kg * np.cross(alpha, arm), atol=1e-9)
