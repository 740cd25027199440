"""Synthetic capture: trial 36's prior-only reconstruction (``method="priors"``, a swing of
chapter 2's shape; without elbow ab/adduction, which a single elbow marker cannot see,
docs/motion-capture.md) driven through the chain, markers placed on it."""

import numpy as np
import pytest

from backhand.capture.synthetic import arm_markers, noisy, racket_markers
from backhand.motion import chain_state
from backhand.trials import load_trial
from backhand.trials.reconstruct import motion_derivatives, reconstruct
from backhand.trials.trial_file import trial_targets

RATE_HZ = 500.0  # a modern Vicon rate; at the thesis's 250 Hz (4.2.2) the 0.5 mm noise leaves up to 0.6 deg RMS


def known_motion(rate_hz=RATE_HZ):
    t = np.arange(-0.1, 0.1 + 1e-9, 1.0 / rate_hz)
    rec = reconstruct(trial_targets(load_trial(36, with_motion=False)), method="priors")
    values, rates, accelerations = motion_derivatives(t, rec.impact_values, rec.impact_rates, rec.info["shape"])
    values[:, 10] = rates[:, 10] = accelerations[:, 10] = 0.0
    return t, values, chain_state(t, values, rates, accelerations)


@pytest.fixture(scope="session")
def synthetic():
    t, values, state = known_motion()
    clean = {**arm_markers(state), **racket_markers(state, impact_kink_m_s=2.0)}
    return t, values, state, clean, noisy(clean, 0.0005, seed=1)
