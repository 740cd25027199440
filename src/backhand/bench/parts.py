"""Parts that sweeps and studies call thousands of times, timed for ``backhand bench`` (their
speed was once a test's)."""

from __future__ import annotations

import time

import numpy as np

from backhand.loads.chain_loads import joint_loads
from backhand.motion.chain import chain_state
from backhand.muscles.sharing import share, share_numpy
from backhand.rackets.build import build
from backhand.rackets.specs import read_specs


def part_timings(repeats: int) -> dict:
    """A spec-sheet racket built, the joint loads of a 100-sample window by Kane's method, and the
    muscles' force sharing, compiled and in numpy."""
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
    return {"racket_build_ms": racket_ms, "joint_loads_100_samples_ms": loads_ms} | sharing_timings(repeats)


def sharing_timings(repeats: int) -> dict:
    """The force sharing of a trial's shape (101 samples, three joints, thirty units, half of them
    with a floor; torques from a few N m to beyond the muscles), compiled and numpy's in turn."""
    rng = np.random.default_rng(0)
    arms = rng.normal(size=(101, 3, 30)) * np.abs(rng.normal(size=(1, 1, 30))) * 3
    torque = rng.normal(size=(101, 3)) * np.linspace(0.5, 20.0, 101)[:, None]
    lo = np.zeros((101, 30))
    lo[:, :15] = 0.05
    hi = np.ones_like(lo)
    timings = {"compiled": [], "numpy": []}
    share(arms, torque, lo, hi, compiled=True)  # load the compiled code
    for _ in range(5 * repeats):
        for kind, solve in (("compiled", lambda: share(arms, torque, lo, hi, compiled=True)),
                            ("numpy", lambda: share_numpy(arms, torque, lo, hi))):
            started = time.perf_counter()
            solve()
            timings[kind].append(time.perf_counter() - started)
    compiled, numpy_ms = (float(np.median(timings[k])) * 1e3 for k in ("compiled", "numpy"))
    return {"muscle_sharing_ms": compiled, "muscle_sharing_numpy_ms": numpy_ms,
            "muscle_sharing_speedup": numpy_ms / compiled}
