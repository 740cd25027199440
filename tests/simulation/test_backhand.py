"""The full backhand (issue: the whole angle-driven model): checks that could fail."""

import dataclasses

import numpy as np
import pytest

from backhand.motion.chain import chain_state_from_motion
from backhand.motion.csvfile import write_csv
from backhand.simulation import trial as sim
from backhand.trials.trial_file import load_trial

GRAVITY = np.array([0.0, 0.0, -9.81])
# Trial 36 carries the listing's racket speeds in the hand (U17..U22); tests of what the impact
# alone does start the racket at rest in the hand, so that the grip's arrest of that initial
# slip (the same for every variant) does not mask the effect compared.
AT_REST = {"racket_in_hand.handle_velocity_m_s": [0.0, 0.0, 0.0], "racket_in_hand.angle_rates_rad_s": [0.0, 0.0, 0.0]}


@pytest.fixture(scope="module")
def trial36():
    return load_trial(36)


@pytest.fixture(scope="module")
def baseline(trial36):
    return sim.simulate_trial(trial36)


def _still_trial(tmp_path, trial):
    """Trial 36's pose at impact, held still: every angle constant."""
    values, _, _ = trial.motion.evaluate(np.array([0.0]))
    times = np.linspace(-0.1, 0.1, 101)
    path = tmp_path / "still.csv"
    write_csv(path, times, np.repeat(values, times.size, axis=0), {"trial": "still"})
    still = load_trial(36, with_motion=False)
    return dataclasses.replace(still, motion_path=path, _with_motion=True)


def test_motionless_arm_without_ball_or_gravity_leaves_the_racket_at_rest(tmp_path, trial36):
    result = sim.simulate_trial(_still_trial(tmp_path, trial36), end_ms=20.0,
                                overrides={"options.ball": False, "options.gravity": False, **AT_REST})
    series = result.series
    for column in ("handle_point_1_m", "handle_point_2_m", "handle_point_3_m", "frame_bend_out_of_plane_rad"):
        assert np.ptp(series[column]) < 1e-9, column
    assert series["elbow_force_n"].max() < 1e-6
    assert np.abs(series["elbow_torque_flexion_nm"]).max() < 1e-6


def test_statically_held_racket_gives_the_statics_by_hand(tmp_path, trial36):
    """Arm held still under gravity, no ball: the elbow torque is, by hand, the moment about the
    elbow of the forearm bone's and the hand's weights plus what the racket does to the hand
    (its reaction force at the hand's centre and its moment). The soft tissue hangs free at
    first (its springs start unstretched), so it adds nothing at the start."""
    setup = sim.prepare(_still_trial(tmp_path, trial36), end_ms=5.0, overrides={"options.ball": False})
    result = sim.simulate(setup)
    chain = chain_state_from_motion(setup.trial.motion, result.series["time_s"].to_numpy()[:1], setup.chain)
    elbow = chain.points["elbow"].position[0]
    hand = chain.bodies["hand"].rotation[0]
    hand_com = chain.points["hand_com"].position[0]
    moment = np.zeros(3)
    for body in ("forearm", "hand"):
        com = chain.points[f"{body}_com"].position[0]
        moment += np.cross(com - elbow, setup.chain.mass(body) * GRAVITY)
    row = result.series.iloc[0]
    reaction = hand @ np.array([row[f"hand_reaction_force_{a}_n"] for a in "xyz"])
    couple = hand @ np.array([row[f"hand_reaction_moment_{a}_nm"] for a in "xyz"])
    moment += np.cross(hand_com - elbow, reaction) + couple
    assert np.linalg.norm(reaction) > 1.0  # the grip carries the racket
    forearm = chain.bodies["forearm"].rotation[0]
    expected = -(forearm.T @ moment)  # what the upper arm must apply to hold it, forearm axes
    got = np.array([row["elbow_torque_supination_nm"], row["elbow_torque_adduction_nm"],
                    row["elbow_torque_flexion_nm"]])
    assert np.allclose(got, expected, atol=1e-9 * np.linalg.norm(expected) + 1e-12)


def test_kane_loads_equal_newton_euler_loads(trial36, baseline):
    check = sim.simulate_trial(trial36, overrides={"options.joint_load_method": "newton-euler"})
    for column in ("elbow_force_n", "elbow_torque_flexion_nm", "elbow_torque_supination_nm", "wrist_force_n",
                   "shoulder_torque_flexion_nm", "wrist_torque_flexion_nm"):
        a, b = baseline.series[column].to_numpy(), check.series[column].to_numpy()
        assert np.allclose(a, b, rtol=1e-8, atol=1e-8 * np.abs(a).max()), column


def test_peak_loads_converge_as_tolerances_tighten(trial36, baseline):
    tight = sim.simulate_trial(trial36, rtol=1e-8, atol=1e-9)
    for key in ("mfet_nm", "mpst_nm", "mijf_n", "mwmf_n", "contact_time_ms", "ball_speed_out_m_s"):
        assert tight.summary[key] == pytest.approx(baseline.summary[key], rel=5e-3), key


def test_without_a_racket_the_wrist_carries_only_the_hand(trial36, baseline):
    bare = sim.simulate_trial(trial36, overrides={"options.racket": False})
    chain = chain_state_from_motion(trial36.motion, bare.series["time_s"].to_numpy())
    hand_mass = sim.ChainParameters.listing().mass("hand")
    expected = hand_mass * np.linalg.norm(chain.points["hand_com"].acceleration - GRAVITY, axis=1)
    assert np.allclose(bare.series["wrist_force_n"], expected, rtol=1e-9)
    early = bare.series["time_s"] < 0.015
    assert (baseline.series["elbow_force_n"][early] > bare.series["elbow_force_n"][early]).mean() > 0.8


def test_ball_and_loads_are_physically_sensible(baseline):
    s = baseline.summary
    assert 2.0 < s["contact_time_ms"] < 8.0
    assert 10.0 < s["ball_speed_out_m_s"] < 60.0
    assert 50.0 < s["mijf_n"] < 2000.0
    assert s["peak_grip_hypothenar_n"] > 0 and s["peak_grip_thenar_n"] > 0
    assert s["reconstructed"] is True


def test_off_centre_impacts_twist_the_racket_and_load_the_elbow_more(trial36):
    """A hit beside the long axis twists the racket in the hand (either side); a hit towards the
    tip raises the resultant elbow force. (Table 6.9's higher MIJF beside the axis is not reproduced
    on the at-rest reconstruction of trial 36: docs/chapter6-comparison.md.)"""
    centre = sim.simulate_trial(trial36, overrides=AT_REST).summary
    for point in ((0, -1), (0, 1)):
        side = sim.simulate_trial(trial36, point=point, overrides=AT_REST).summary
        assert side["peak_handle_twist_moment_nm"] > 3 * centre["peak_handle_twist_moment_nm"]
    tip = sim.simulate_trial(trial36, point=(1, 0), overrides=AT_REST).summary
    assert tip["mijf_n"] > centre["mijf_n"]


def test_doubling_out_of_plane_frame_stiffness_raises_the_elbow_force(trial36, baseline):
    stiff = sim.simulate_trial(trial36, overrides={"racket.frame.out_of_plane_stiffness_nm_rad": 2150.0})
    assert stiff.summary["mijf_n"] > baseline.summary["mijf_n"]


def test_higher_string_tension_shortens_contact(trial36):
    low = sim.simulate_trial(trial36, overrides={"racket.stringbed.initial_tension_n": 735.8})
    high = sim.simulate_trial(trial36, overrides={"racket.stringbed.initial_tension_n": 967.7})
    assert high.summary["contact_time_ms"] < low.summary["contact_time_ms"]
    assert high.summary["peak_ball_force_n"] > low.summary["peak_ball_force_n"]


def test_stiffer_frame_loses_less_energy_to_vibration(trial36):
    baseline = sim.simulate_trial(trial36, overrides=AT_REST)
    stiff = sim.simulate_trial(trial36, overrides={"racket.frame.out_of_plane_stiffness_nm_rad": 2150.0, **AT_REST})
    assert stiff.summary["ball_speed_out_m_s"] > baseline.summary["ball_speed_out_m_s"]
    assert np.abs(stiff.series["frame_bend_out_of_plane_rad"]).max() < np.abs(
        baseline.series["frame_bend_out_of_plane_rad"]).max()


def test_bad_overrides_are_refused(trial36):
    from backhand.errors import InputError

    with pytest.raises(InputError, match="initial_tension_n"):
        sim.prepare(trial36, overrides={"racket.stringbed.initial_tension_n": -1.0})
    with pytest.raises(InputError, match="not a parameter"):
        sim.prepare(trial36, overrides={"grip.colour": 1.0})
    with pytest.raises(InputError, match="trial"):
        sim.prepare(99)


def test_fast_path_agrees_with_the_reference_path(trial36):
    from dataclasses import replace

    from backhand.mechanics.problem import Settings, solve

    setup = sim.prepare(trial36, end_ms=2.0)
    chain = chain_state_from_motion(trial36.motion, sim.time_grid(0.002), setup.chain)
    problem = sim.racket_problem(setup, chain).problem
    problem = replace(problem, settings=Settings(rtol=1e-10, atol=1e-12, sample_dt=5e-4, h_max=2e-5))
    fast, slow = solve(problem), solve(problem, "reference")
    assert fast.t_final == slow.t_final == pytest.approx(0.002)
    assert np.allclose(fast.final_state, slow.final_state, rtol=1e-5, atol=1e-8)
    for wobbling in ("upper_arm", "forearm"):
        tissue = sim.wobbling_problem(setup, chain, wobbling)
        assert np.allclose(solve(tissue).final_state, solve(tissue, "reference").final_state, rtol=1e-5, atol=1e-9)


def test_the_subject_body_comes_from_the_players_measurements(trial36):
    from backhand.player import subject_parameters

    setup = sim.prepare(trial36, overrides={"options.body": "subject"})
    subject = subject_parameters()
    assert setup.chain.upper_arm_length_m == pytest.approx(subject["upper_arm"]["length_m"])
    assert setup.chain.forearm_mass_kg == pytest.approx(subject["forearm"]["fixed_mass_kg"])
    assert setup.wobbling["forearm"]["mass_kg"] == pytest.approx(subject["forearm"]["wobbling_mass_kg"])
    assert setup.chain.upper_arm_length_m != sim.ChainParameters.listing().upper_arm_length_m
    result = sim.simulate(setup)
    assert 2.0 < result.summary["contact_time_ms"] < 8.0


def test_racket_at_rest_in_the_lab_stays_there_while_the_hand_moves(trial36):
    """The racket group is written on the moving hand. With the grip, ball and gravity taken
    away, a racket at rest in the laboratory must stay there however the hand moves: any error
    in the moving-base terms (hand angular velocity, acceleration, origin acceleration) would
    push it off."""
    from backhand.motion import rotations

    setup = sim.prepare(trial36, end_ms=10.0, overrides={"options.ball": False, "options.gravity": False})
    chain = chain_state_from_motion(trial36.motion, sim.time_grid(setup.end_s), setup.chain)
    problem = sim.racket_problem(setup, chain).problem
    m = problem.model
    values = dict(zip(m.parameters, problem.parameters, strict=True))
    for name in list(values):
        if name.startswith("grip.") and ("stiffness" in name or "damping" in name or "preload" in name
                                         or "initial" in name):
            values[name] = 0.0
    hand, com = chain.bodies["hand"], chain.points["hand_com"]
    w_hand = hand.rotation[0].T @ hand.angular_velocity[0]
    v_hand = hand.rotation[0].T @ com.velocity[0]
    q = {c: problem.initial_state[m.coordinates.index(c)] for c in sim.HANDLE_COORDINATES}
    a, b, c = q["racket.handle_angle_3"], q["racket.handle_angle_2"], q["racket.handle_angle_1"]
    handle = np.array([q["racket.handle_x"], q["racket.handle_y"], q["racket.handle_z"]])
    # Relative motion that cancels the hand's: E turns at -w_hand relative to the hand.
    w_rel_child = rotations.matrix(a, b, c).T @ (-w_hand)
    rates_map = np.array([[-np.sin(b), 0.0, 1.0], [np.cos(b) * np.sin(c), np.cos(c), 0.0],
                          [np.cos(b) * np.cos(c), -np.sin(c), 0.0]])
    rates = np.linalg.solve(rates_map, w_rel_child)
    v_rel = -(v_hand + np.cross(w_hand, handle))
    y0 = problem.initial_state.copy()
    for name, value in zip(sim.HANDLE_COORDINATES, [*v_rel, *rates], strict=True):
        y0[m.n + m.coordinates.index(name)] = value
    from dataclasses import replace

    from backhand.mechanics.problem import Settings, solve

    run = solve(replace(problem.with_parameters(values).with_state(y0),
                        settings=Settings(rtol=1e-10, atol=1e-12, sample_dt=5e-4)))
    samples = chain_state_from_motion(trial36.motion, run.times, setup.chain)
    local = run.states[:, [m.coordinates.index(c) for c in sim.HANDLE_COORDINATES[:3]]]
    lab = samples.points["hand_com"].position + np.einsum("kij,kj->ki", samples.bodies["hand"].rotation, local)
    assert np.ptp(np.linalg.norm(samples.points["hand_com"].position - lab, axis=1)) > 0.05  # the hand moved away
    assert np.abs(lab - lab[0]).max() < 1e-6


def test_outputs_are_written_in_every_format_and_read_back(tmp_path, trial36):
    import json

    import pandas as pd
    import xarray

    from backhand.report.run_folder import write_outputs

    result = sim.simulate_trial(trial36, end_ms=5.0)
    files = write_outputs(result, tmp_path)
    for key in ("series_csv", "series_parquet", "series_netcdf", "summary_json", "elbow_force", "grip_forces"):
        assert key in files
    csv = pd.read_csv(files["series_csv"])
    parquet = pd.read_parquet(files["series_parquet"])
    netcdf = xarray.open_dataset(files["series_netcdf"])
    assert np.allclose(csv["elbow_force_n"], result.series["elbow_force_n"])
    assert np.allclose(parquet["elbow_force_n"], result.series["elbow_force_n"])
    assert np.allclose(netcdf["elbow_force_n"].values, result.series["elbow_force_n"])
    summary = json.loads(open(files["summary_json"]).read())
    assert summary["summary"]["reconstructed"] is True and summary["parameters"]["backhand_version"]
