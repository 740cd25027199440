"""The torque-driven joints on their own: the forearm and hand on a fixed elbow (rig
``arm-fixed-elbow``). The generators equal the strength module's functions; the joint torques' work
is the change in energy; a joint at its range-of-motion limit is held by the passive torque."""

import numpy as np
import pytest
import sympy as sm
from scipy.integrate import trapezoid
from scipy.optimize import brentq

from backhand.components.arm import JOINTS
from backhand.components.torque_generator import max_voluntary_torque
from backhand.mechanics.assembly import Assembly
from backhand.mechanics.problem import solve
from backhand.motion.chain import ChainParameters
from backhand.player.strength import load_strength
from backhand.player.strength import max_voluntary_torque as numeric_torque
from backhand.presets.run_defaults import defaults
from backhand.simulation.arm import fixed_elbow_problem


def test_symbolic_generator_is_the_strength_function():
    asm = Assembly("generator")
    angle, velocity = sm.symbols("angle velocity", real=True)
    strength = load_strength()
    for joint, movement in (("wrist", "extension"), ("elbow", "supination"), ("wrist", "radial_deviation")):
        expr = max_voluntary_torque(asm, f"strength.{joint}.{movement}", angle, velocity)
        p = strength[joint][movement]
        values = {asm.param(f"strength.{joint}.{movement}.{name}"): getattr(p, name)
                  for name in ("t0_nm", "tmax_nm", "omega_max_rad_s", "omega_c_rad_s", "a_min", "m_rad_s",
                               "omega1_rad_s", "q_per_rad2", "theta_opt_rad")}
        values[asm.param(f"strength.{joint}.{movement}.eccentric_slope_ratio")] = p.k
        f = sm.lambdify((angle, velocity), expr.subs(values), "math")
        for theta in np.linspace(p.theta_opt_rad - 1.0, p.theta_opt_rad + 1.0, 7):
            for w in (-20.0, -3.0, -0.2, 0.0, 0.4, 5.0, 40.0):  # eccentric, isometric, concentric, past w_max
                assert f(theta, w) == pytest.approx(float(numeric_torque(p, theta, w)), rel=1e-12, abs=1e-12)


def _energy(out):
    return (out["kinetic_energy_j"] + out["potential_energy_j"]).to_numpy()


def test_without_joint_torques_energy_is_conserved():
    no_torque = {f"arm.{j.angle}.{name}": 0.0 for j in JOINTS for name in ("passive_stiffness_nm", "damping_nms_rad")}
    out = solve(fixed_elbow_problem(u={"arm.forearm_supination": 8.0, "arm.wrist_flexion": -5.0,
                               "arm.wrist_ulnar_deviation": 3.0}, changes=no_torque)).outputs()
    energy = _energy(out)
    assert out["kinetic_energy_j"].max() > 0.05
    assert np.ptp(energy) < 1e-8 * np.abs(energy).max()


def test_the_joint_torques_work_is_the_change_in_energy():
    activations = {"activation.wrist_flexion.extension": 0.4, "activation.wrist_flexion.flexion": 0.1,
                   "activation.forearm_supination.supination": 0.3, "activation.wrist_ulnar_deviation.ulnar_deviation":
                   0.2}
    out = solve(fixed_elbow_problem(activations, u={"arm.wrist_flexion": 10.0, "arm.forearm_supination": -6.0},
                            t_end=0.1, sample_dt=2e-5)).outputs()
    power = sum(out[f"arm_{j.angle}_power_w"] for j in JOINTS).to_numpy()
    work = np.concatenate([[0.0], np.cumsum(0.5 * (power[1:] + power[:-1]) * np.diff(out["time_s"]))])
    change = _energy(out) - _energy(out)[0]
    assert np.abs(work).max() > 0.1  # the generators did real work
    assert np.abs(change - work).max() < 1e-4 * np.abs(work).max()
    # and the active part alone is not the whole: the damping and passive torques are in the balance too
    active = sum(out[f"arm_{j.angle}_active_torque_nm"] * out[f"arm_{j.angle}_rate_rad_s"] for j in JOINTS)
    assert trapezoid(active, out["time_s"]) != pytest.approx(work[-1], rel=1e-6)


def _hand_com(q: float, chain: ChainParameters) -> np.ndarray:
    """The hand's mass centre from the wrist in base axes 1, 2 at flexion q (supination, deviation 0)."""
    c, s = np.cos(q), np.sin(q)
    return np.array([c * chain.wrist_to_hand_com_m - s * chain.hand_com_offset_m,
                     s * chain.wrist_to_hand_com_m + c * chain.hand_com_offset_m])


def test_a_joint_at_its_limit_is_held_by_the_passive_torque():
    limit = defaults()["arm.wrist_flexion.upper_limit_rad"]
    chain = ChainParameters.listing()
    start = {"arm.forearm_supination": 0.0, "arm.wrist_flexion": limit, "arm.wrist_ulnar_deviation": 0.0}
    # Gravity in the base's 1-2 plane, square to the hand at its limit: it flexes the wrist past the
    # limit (and turns neither other joint).
    r = _hand_com(limit, chain)
    g = 9.81 * np.array([-r[1], r[0]]) / np.linalg.norm(r)
    gravity = (g[0], g[1], 0.0)
    # The other two joints held at zero by ranges of motion of zero width (the hanging hand would
    # otherwise roll the forearm over).
    locked = {f"arm.{j}.{name}": value for j in ("forearm_supination", "wrist_ulnar_deviation") for name, value in
              (("lower_limit_rad", 0.0), ("upper_limit_rad", 0.0), ("passive_stiffness_nm", 10.0),
               ("passive_exponent_per_rad", 100.0), ("damping_nms_rad", 0.1))}
    held = solve(fixed_elbow_problem(q=start, gravity=gravity, t_end=2.0, sample_dt=1e-2, changes=locked)).outputs()
    free = solve(fixed_elbow_problem(q=start, gravity=gravity, t_end=2.0, sample_dt=1e-2,
                                     changes=locked | {"arm.wrist_flexion.passive_stiffness_nm": 0.0})).outputs()
    k = defaults()["arm.wrist_flexion.passive_stiffness_nm"]
    e = defaults()["arm.wrist_flexion.passive_exponent_per_rad"]

    def weight_torque(q):
        r = _hand_com(q, chain)
        return chain.hand_mass_kg * (r[0] * g[1] - r[1] * g[0])

    balance = brentq(lambda q: k * (np.exp(e * (q - limit)) - 1) - weight_torque(q), limit, limit + 1.0)
    final = held["arm_wrist_flexion_rad"].iloc[-1]
    assert final == pytest.approx(balance, abs=np.radians(0.2))
    assert limit < final < limit + np.radians(15)
    assert held["arm_wrist_flexion_passive_torque_nm"].iloc[-1] < -0.1  # the passive torque holds it
    assert np.abs(held[["arm_forearm_supination_rad", "arm_wrist_ulnar_deviation_rad"]].to_numpy()).max() < 1e-3
    assert free["arm_wrist_flexion_rad"].iloc[-1] > limit + np.radians(45)  # without it the hand sinks on
