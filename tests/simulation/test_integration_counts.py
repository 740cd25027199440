"""What `backhand bench` says of a trial's integrations: each run's right-hand sides and accepted
steps, as the run itself makes them."""

import pytest

from backhand.bench.trial import integration_counts
from backhand.mechanics.problem import solve
from backhand.simulation import trial as sim


@pytest.fixture(scope="module")
def setup():
    return sim.prepare(36)


def test_each_integration_is_counted_as_the_run_makes_it(setup):
    counts = integration_counts(setup)
    assert set(counts) == {"with_ball", "without_ball", "upper_arm_tissue", "forearm_tissue"}
    chain = sim.chain_state_from_motion(setup.trial.motion, sim.time_grid(setup.end_s), setup.chain)
    solution = solve(sim.racket_problem(setup, chain).problem)
    assert counts["with_ball"] == {"rhs_evaluations": solution.n_rhs, "steps": solution.n_steps}
    for name, count in counts.items():
        # Each phase starts with one evaluation; each attempted step adds six (the last stage is the
        # next step's first), and some attempts are rejected.
        phases = 2 if name == "with_ball" else 1
        assert count["steps"] > 0 and count["rhs_evaluations"] >= phases + 6 * count["steps"], name
    # The ball rings the strings and frame: more steps than the same swing without it.
    assert counts["with_ball"]["steps"] > counts["without_ball"]["steps"]
