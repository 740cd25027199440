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


def test_a_kept_chain_keeps_what_is_derived_from_it_and_a_writable_one_does_not():
    from backhand.motion.chain import chain_state_from_motion

    motion, params = StillMotion(0.2), ChainParameters.listing()
    kept = sim.prescribed_chain(motion, 0.02, 0.0005, params)[0]
    made = []
    def make():
        made.append(1)
        return len(made)
    assert kept.derived("count", make) == kept.derived("count", make) == 1
    writable = chain_state_from_motion(motion, kept.time.copy(), params)
    assert writable.derived("count", make) == 2 and writable.derived("count", make) == 3


def test_the_racket_s_inputs_from_a_kept_chain_are_those_made_afresh():
    from backhand.motion.chain import chain_state_from_motion
    from backhand.simulation.racket_group import racket_problem
    from backhand.simulation.wobbling import wobbling_problem

    setup = sim.prepare(36, end_ms=10.0)
    kept = sim.prescribed_chain(setup.trial.motion, setup.end_s, setup.sample_s, setup.chain)[0]
    afresh = chain_state_from_motion(setup.trial.motion, kept.time.copy(), setup.chain)
    for make in (lambda c: racket_problem(setup, c).problem, lambda c: wobbling_problem(setup, c, "forearm")):
        first, again, fresh = make(kept), make(kept), make(afresh)
        assert first.inputs.columns.keys() == fresh.inputs.columns.keys()
        for name, values in fresh.inputs.columns.items():
            assert np.array_equal(first.inputs.columns[name], values), name
            assert first.inputs.columns[name] is again.inputs.columns[name]  # made once
            assert not first.inputs.columns[name].flags.writeable
        assert first.inputs.columns is not again.inputs.columns  # each run's own mapping
