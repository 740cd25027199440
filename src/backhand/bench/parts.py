"""Parts that sweeps and studies call thousands of times, timed for ``backhand bench`` (their
speed was once a test's)."""

from __future__ import annotations

import time

import numpy as np

from backhand.loads.chain_loads import joint_loads
from backhand.motion.chain import chain_state
from backhand.rackets.build import build
from backhand.rackets.specs import read_specs


def part_timings(repeats: int) -> dict:
    """A spec-sheet racket built, and the joint loads of a 100-sample window by Kane's method."""
    sheet = read_specs(dict(mass_g=318, strung=True, balance_cm=32.5, swingweight=325, ra=63, length_in=27,
                            head_in2=98, pattern="16x19", tension_lbs=55))
    build(sheet)
    started = time.perf_counter()
    for _ in range(10 * repeats):
        build(sheet)
    racket_ms = (time.perf_counter() - started) / (10 * repeats) * 1e3
    t = np.linspace(0.0, 0.05, 100)
    values = np.outer(np.sin(40 * t), np.linspace(0.1, 1.0, 14))
    rates = np.outer(40 * np.cos(40 * t), np.linspace(0.1, 1.0, 14))
    state = chain_state(t, values, rates, -1600 * values)  # a smooth motion: sin(40 t) per joint
    joint_loads(state)
    started = time.perf_counter()
    for _ in range(2 * repeats):
        joint_loads(state)
    loads_ms = (time.perf_counter() - started) / (2 * repeats) * 1e3
    return {"racket_build_ms": racket_ms, "joint_loads_100_samples_ms": loads_ms}
