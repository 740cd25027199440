"""The racket's initial speeds in the hand (listing U17..U22) in the full backhand: trial 36 starts
the racket at rest in the hand by default (docs/decisions.md); the listing's speeds stay reachable
by override, and then the model's initial state moves the racket in the hand as
backhand.motion.racket_in_hand says."""

import re
from importlib import resources

import numpy as np
import pytest

from backhand.motion import rotations
from backhand.motion.chain import chain_state_from_motion
from backhand.motion.racket_in_hand import relative_point_velocity
from backhand.presets import parse_assignments
from backhand.simulation import racket_group
from backhand.simulation import trial as sim
from backhand.trials.trial_file import load_trial

AT_REST = {"racket_in_hand.handle_velocity_m_s": [0.0, 0.0, 0.0], "racket_in_hand.angle_rates_rad_s": [0.0, 0.0, 0.0]}
# The listing's INPUT block (Appendix 1): U17..U19 (m/s) and U20..U22 (rad/s), the other reading.
LISTING_U = [-0.2, 3.5, 1.0]
LISTING_RATES = [1.42, -3.14, 0.55]
LISTING = {"racket_in_hand.handle_velocity_m_s": LISTING_U, "racket_in_hand.angle_rates_rad_s": LISTING_RATES}
SUMMARY_KEYS = ("mfet_nm", "mpst_nm", "mijf_n", "mwmf_n", "peak_grip_hypothenar_n", "peak_grip_thenar_n",
                "ball_speed_out_m_s", "contact_time_ms", "peak_handle_twist_moment_nm")


@pytest.fixture(scope="module")
def trial36():
    return load_trial(36)


@pytest.fixture(scope="module")
def at_rest_run(trial36):
    return sim.simulate_trial(trial36).summary


@pytest.fixture(scope="module")
def listing_run(trial36):
    return sim.simulate_trial(trial36, overrides=LISTING).summary


def _racket(setup):
    chain = chain_state_from_motion(setup.trial.motion, sim.time_grid(setup.end_s), setup.chain)
    return sim.racket_problem(setup, chain).problem


def test_trial_36_starts_at_rest_in_the_hand_and_documents_the_listings_speeds(trial36):
    assert np.array_equal(trial36.racket_in_hand_handle_velocity_m_s, np.zeros(3))
    assert np.array_equal(trial36.racket_in_hand_angle_rates_rad_s, np.zeros(3))
    for path in AT_REST:
        source = trial36.sources[path]
        assert "at rest" in source and "decisions.md" in source and "KT = KH = KTORE = 0" in source
    # the trial file names the other reading as the exact --set overrides, and they give the listing's numbers
    text = (resources.files("backhand.presets") / "data" / "trials" / "trial-36.toml").read_text()
    documented = re.findall(r"--set '([^']+)'", text)
    assert parse_assignments(documented) == LISTING
    setup = sim.prepare(trial36, end_ms=1.0, overrides=parse_assignments(documented))
    for path, value in LISTING.items():
        assert setup.parameters[path] == pytest.approx(value, abs=1e-12)
    default = sim.prepare(trial36, end_ms=1.0)
    for path in AT_REST:
        assert setup.parameters[path] != pytest.approx(default.parameters[path], abs=1e-3)


def test_the_default_is_the_run_with_no_handle_speed_at_all(trial36, monkeypatch):
    default = sim.simulate_trial(trial36, end_ms=10.0).summary
    listing = sim.simulate_trial(trial36, end_ms=10.0, overrides=LISTING).summary
    # the run as it was before the speeds existed: no handle speed in the initial state at all
    monkeypatch.setattr(racket_group, "racket_initial_speeds", lambda setup: {})
    old = sim.simulate_trial(trial36, end_ms=10.0).summary
    without = sim.simulate_trial(trial36, end_ms=10.0, overrides=LISTING).summary  # the patch took hold
    for key in SUMMARY_KEYS:
        assert default[key] == pytest.approx(old[key], rel=1e-12, abs=1e-12), key
        assert without[key] == pytest.approx(old[key], rel=1e-12, abs=1e-12), key
    assert listing["mijf_n"] > default["mijf_n"] + 100.0


def test_the_model_state_moves_the_racket_in_the_hand_as_the_listing_defines(trial36):
    """Finite differences of the model's own outputs (handle point in hand axes, handle angles)
    along the initial state's q': the listing's measure numbers Q17..Q19 of PRDO from P9 in the
    handle's axes change at U17..U19, the angles at U20..U22, and the struck particle moves
    relative to the hand at relative_point_velocity's prediction."""
    u = np.array([0.3, -0.5, 0.8])
    rates = np.array([2.0, -1.0, 3.0])
    setup = sim.prepare(trial36, end_ms=1.0, overrides={"racket_in_hand.handle_velocity_m_s": u.tolist(),
                                                        "racket_in_hand.angle_rates_rad_s": rates.tolist()})
    problem = _racket(setup)
    m, y0 = problem.model, problem.initial_state
    qdot = m.derivative(problem.parameters, y0, problem.packed_inputs)[:m.n]
    h = 1e-7

    def outputs(step):
        y = y0.copy()
        y[:m.n] += step * qdot
        row = m.output_frame(np.array([0.0]), y[None, :], problem.parameters, problem.packed_inputs).iloc[0]
        handle = np.array([row[f"handle_point_{i}_m"] for i in (1, 2, 3)])
        angles = np.array([row[f"racket_handle_angle_{i}_rad"] for i in (3, 2, 1)])
        return handle, angles

    g = setup.grip
    grip_axes = rotations.matrix(*trial36.racket_in_hand_orientation_rad)
    p9 = grip_axes @ np.array([g["radius_m"], g["hypothenar_offset_2_m"], g["hypothenar_offset_3_m"]])
    handle0, node0 = sim.racket_initial_pose(setup)
    node_in_e = grip_axes.T @ (node0 - handle0)  # the struck particle from PRDO, handle axes

    def measures(step):
        handle, angles = outputs(step)
        r = rotations.matrix(*angles)
        return r.T @ (handle - p9), angles, handle + r @ node_in_e

    (qa, aa, pa), (qb, ab, pb) = measures(h), measures(-h)
    assert np.allclose(measures(0.0)[0], [-g["radius_m"], 0.0, g["half_eminence_spacing_m"]], atol=1e-12)
    assert np.allclose((qa - qb) / (2 * h), u, atol=1e-6)
    assert np.allclose((aa - ab) / (2 * h), rates, atol=1e-9)
    predicted = relative_point_velocity(trial36.racket_in_hand_orientation_rad, u, rates, node_in_e,
                                        handle_from_hand_point_m=sim.handle_from_hand_point(setup))
    assert np.allclose((pa - pb) / (2 * h), predicted, atol=1e-6)
    assert np.linalg.norm(predicted) > 1.0  # a real motion, not zeros agreeing with zeros


def test_the_initial_grip_forces_still_hold_the_moving_racket_unaccelerated_in_the_hand(trial36):
    setup = sim.prepare(trial36, end_ms=1.0, overrides=LISTING)
    problem = _racket(setup)
    m = problem.model
    rows = [m.n + m.coordinates.index(c) for c in sim.HANDLE_COORDINATES]
    speeds = problem.initial_state[rows]
    assert np.linalg.norm(speeds[:3]) > 3.0 and np.allclose(speeds[3:], LISTING_RATES)
    relative = m.derivative(problem.parameters, problem.initial_state, problem.packed_inputs)[rows]
    assert np.abs(relative).max() < 1e-6 * np.abs(problem.initial_state[rows]).max() + 1e-6


def test_the_listings_speeds_drive_the_struck_point_into_the_ball(trial36, at_rest_run, listing_run):
    """The listing's in-hand speeds move the struck point towards the ball (along the face normal
    the ball comes from). Trial 36's motion is built for the racket at rest in the hand, so on it
    they come on top of the racket velocity the arm already gives: the ball leaves faster."""
    setup = sim.prepare(trial36, overrides=LISTING)
    handle, node = sim.racket_initial_pose(setup)
    grip_axes = rotations.matrix(*trial36.racket_in_hand_orientation_rad)
    v = relative_point_velocity(trial36.racket_in_hand_orientation_rad, LISTING_U, LISTING_RATES,
                                grip_axes.T @ (node - handle),
                                handle_from_hand_point_m=sim.handle_from_hand_point(setup))
    problem = _racket(setup)
    face = dict(zip(problem.model.parameters, problem.parameters, strict=True))["ball.face"]
    towards_ball = face * grip_axes[:, 1]  # the contact normal points to the side the ball comes from
    assert v @ towards_ball > 1.0
    assert listing_run["ball_speed_out_m_s"] > at_rest_run["ball_speed_out_m_s"] + 1.0


def _elbow_force_first_ms(trial36, overrides):
    run = sim.simulate(sim.prepare(trial36, end_ms=2.0, sample_ms=0.05, overrides=overrides), no_ball_baseline=False)
    return run.series["time_s"].to_numpy(), run.series["elbow_force_n"].to_numpy()


def test_the_listings_speeds_start_an_elbow_force_spike_the_racket_at_rest_does_not(trial36):
    """The grip's dampers arrest the listing's 3.6 m/s slip of the handle within a few tenths of a
    millisecond: a spike of well over 1 kN at the elbow, long before the ball's force has built up.
    At rest in the hand the elbow force starts at the swing's own and does not rise."""
    t, rest = _elbow_force_first_ms(trial36, {})
    _, moving = _elbow_force_first_ms(trial36, LISTING)
    assert rest.max() < 1.05 * rest[0]  # no start transient
    assert moving.max() > 1000.0 and t[moving.argmax()] < 0.3e-3
    assert moving.max() > 5.0 * rest.max()
    assert moving[-1] < 0.3 * moving.max()  # and it is over by 2 ms


def test_at_rest_the_impact_sets_the_loads_with_the_listings_speeds_the_start_does(at_rest_run, listing_run):
    # racket at rest in the hand: the elbow force is the swing's own plus the impact's few tens of newtons
    assert 0.0 < at_rest_run["impact_increment_mijf_n"] < 0.2 * at_rest_run["mijf_n"]
    assert at_rest_run["impact_increment_peak_grip_hypothenar_n"] > at_rest_run["no_ball_peak_grip_hypothenar_n"]
    # the listing's speeds: the same swing without the ball has the larger elbow force (the start's spike)
    assert listing_run["no_ball_mijf_n"] > listing_run["mijf_n"]
    assert listing_run["mijf_n"] > 1.8 * at_rest_run["mijf_n"]
    # the wobbling masses do not see the racket's start
    assert listing_run["mwmf_n"] == pytest.approx(at_rest_run["mwmf_n"], rel=1e-9)
