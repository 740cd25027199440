"""The prescribed arm's kinematics kept between runs of one motion (simulation.trial.prescribed_chain)."""

import numpy as np
import pytest

from backhand.motion.chain import ChainParameters
from backhand.motion.columns import N_SIGNALS
from backhand.simulation import trial as sim


class StillMotion:
    """An arm held still at some angles: a motion is anything with ``evaluate``."""

    def __init__(self, angle: float):
        self.angle = angle

    def evaluate(self, time):
        t = np.atleast_1d(np.asarray(time, dtype=float))
        return np.full((len(t), N_SIGNALS), self.angle), np.zeros((len(t), N_SIGNALS)), np.zeros((len(t), N_SIGNALS))


def test_a_motion_is_computed_once_and_shared_read_only():
    motion, params = StillMotion(0.1), ChainParameters.listing()
    first = sim.prescribed_chain(motion, 0.05, 0.0005, params)
    again = sim.prescribed_chain(motion, 0.05, 0.0005, params)
    assert all(a is b for a, b in zip(first, again, strict=True))
    fine, out, samples = first
    assert len(out) == len(samples) == 101 and np.array_equal(out.time, samples)
    with pytest.raises(ValueError, match="read-only"):
        fine.bodies["hand"].rotation[0, 0, 0] = 2.0
    with pytest.raises(ValueError, match="read-only"):
        out.points["hand_com"].velocity[0] = 0.0


def test_another_motion_or_grid_gets_its_own_and_few_are_kept():
    params = ChainParameters.listing()
    a, b = StillMotion(0.1), StillMotion(0.3)
    hand_a = sim.prescribed_chain(a, 0.05, 0.0005, params)[0].bodies["hand"].rotation
    hand_b = sim.prescribed_chain(b, 0.05, 0.0005, params)[0].bodies["hand"].rotation
    assert not np.allclose(hand_a, hand_b)
    assert len(sim.prescribed_chain(a, 0.03, 0.0005, params)[2]) == 61
    kept = [StillMotion(0.01 * k) for k in range(2 * sim.KEPT_CHAINS)]
    for motion in kept:
        sim.prescribed_chain(motion, 0.01, 0.0005, params)
    assert len(sim._CHAINS) == sim.KEPT_CHAINS  # noqa: SLF001 (the table's size is the point)


def test_a_run_of_a_kept_motion_gives_the_first_runs_numbers():
    setup = sim.prepare(36, end_ms=10.0)
    first, second = sim.simulate(setup), sim.simulate(setup)
    assert first.summary["mijf_n"] == second.summary["mijf_n"]
    assert np.array_equal(first.series.to_numpy(), second.series.to_numpy(), equal_nan=True)
