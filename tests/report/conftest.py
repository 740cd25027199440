"""A short real run of trial 36 (8 ms after impact), shared by the report tests."""

import pytest


@pytest.fixture(scope="session")
def short_run():
    from backhand.simulation.trial import prepare, simulate

    setup = prepare(36, end_ms=8.0)
    return setup, simulate(setup)
