"""Wobbling-mass spring-dampers from soft-tissue vibration (thesis 4.4.2, 3.4.3).

Each wobbling mass hangs from its bone by two identical cubic spring-dampers,
F = -k x^3 - c v (Eq. 3.5). 4.4.2 finds k from the vibration frequency of skin markers: the
slow motion of the arm (about 2 Hz) is filtered out of the marker trajectory, a Fourier
transform gives the vibration frequency (9 Hz upper arm, 14 Hz forearm), and k is varied
until the simulated wobble has that frequency; damping is then set near critical.

A cubic spring has no single natural frequency: it rises in proportion to the amplitude. So
the stiffness here is the one at which the wobbling mass, released at the amplitude seen in
the marker data, oscillates at the measured frequency in simulation (both springs acting
together, undamped so that the frequency is defined). Damping is ``damping_ratio`` times the
critical damping of the linear spring with the same frequency, 2 m omega, shared by the two
springs. Table 4.3's values correspond to damping ratios of 0.96 and 1.10 and amplitudes of
14 and 15 mm (see docs/player.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp
from scipy.signal import butter, detrend, sosfiltfilt

from backhand.errors import InputError

SLOW_MOTION_CUTOFF_HZ = 4.0  # above the ~2 Hz swing, below the 9-14 Hz soft-tissue vibration
SPRINGS_PER_MASS = 2  # one at each end of the bone (3.4.3)
# x'' = -eps x^3 released at amplitude A oscillates at omega = 0.8472 A sqrt(eps):
# pi / (2 K(1/2)), K the complete elliptic integral of the first kind.
CUBIC_FREQUENCY_CONSTANT = math.pi / (2 * 1.8540746773013719)


@dataclass(frozen=True)
class VibrationEstimate:
    """Dominant soft-tissue vibration of a marker, and the spectrum it was read from."""

    frequency_hz: float
    amplitude_m: float
    frequencies_hz: np.ndarray
    power: np.ndarray


def _check_signal(time_s, position_m) -> tuple[np.ndarray, np.ndarray, float]:
    time = np.asarray(time_s, dtype=float)
    position = np.asarray(position_m, dtype=float)
    if position.ndim == 1:
        position = position[:, None]
    if time.ndim != 1 or position.ndim != 2 or position.shape[0] != time.size:
        raise InputError("position_m", f"expected one row per time sample ({time.size}), got shape "
                         f"{np.shape(position_m)}")
    if time.size < 32:
        raise InputError("time_s", f"{time.size} samples are too few for a spectrum", "give at least 32")
    if not (np.all(np.isfinite(time)) and np.all(np.isfinite(position))):
        raise InputError("position_m", "contains NaN or infinite values", "fill gaps before the analysis")
    steps = np.diff(time)
    if np.any(steps <= 0) or np.ptp(steps) > 1e-6 * np.mean(steps) + 1e-12:
        raise InputError("time_s", "samples must be equally spaced and increasing", "resample first")
    return time, position, 1.0 / float(np.mean(steps))


def vibration_frequency(time_s, position_m, slow_motion_cutoff_hz: float = SLOW_MOTION_CUTOFF_HZ,
                        max_frequency_hz: float | None = None) -> VibrationEstimate:
    """Frequency and amplitude of a marker's vibration once the slow limb motion is removed.

    ``position_m`` is one coordinate (n,) or several (n, k) of a marker over equally spaced
    times. The slow motion is removed by a zero-lag high-pass Butterworth filter; the spectrum
    (Hann window, zero-padded) is summed over coordinates and its peak above the cut-off is the
    vibration frequency. The amplitude is the largest excursion at about that frequency
    (band-passed within +-30 % of it).
    """
    _, position, rate = _check_signal(time_s, position_m)
    nyquist = rate / 2
    if not 0 < slow_motion_cutoff_hz < nyquist:
        raise InputError("slow_motion_cutoff_hz", f"must lie between 0 and {nyquist:g} Hz")
    top = nyquist if max_frequency_hz is None else min(max_frequency_hz, nyquist)
    sos = butter(4, slow_motion_cutoff_hz, btype="highpass", fs=rate, output="sos")
    vibration = sosfiltfilt(sos, detrend(position, axis=0), axis=0)

    n = vibration.shape[0]
    padded = 16 * 2 ** math.ceil(math.log2(n))  # fine frequency grid for the peak
    spectrum = np.fft.rfft(vibration * np.hanning(n)[:, None], n=padded, axis=0)
    power = np.sum(np.abs(spectrum) ** 2, axis=1)
    frequencies = np.fft.rfftfreq(padded, d=1.0 / rate)
    band = (frequencies > slow_motion_cutoff_hz) & (frequencies <= top)
    if not np.any(band):
        raise InputError("max_frequency_hz", "no frequencies left between the cut-off and the maximum")
    peak = np.flatnonzero(band)[np.argmax(power[band])]

    # Amplitude from a narrow band around the peak, so that residual swing and marker noise
    # do not count as wobble; the record's ends, where the filters settle, are left out.
    frequency = float(frequencies[peak])
    band_pass = butter(2, [0.7 * frequency, min(1.3 * frequency, 0.99 * nyquist)], btype="bandpass",
                       fs=rate, output="sos")
    wobble = sosfiltfilt(band_pass, vibration, axis=0)
    edge = max(1, n // 10)
    amplitude = float(np.max(np.linalg.norm(wobble[edge:n - edge], axis=1)))
    return VibrationEstimate(frequency, amplitude, frequencies, power)


def simulated_wobble_frequency(stiffness_n_m3: float, mass_kg: float, amplitude_m: float,
                               springs: int = SPRINGS_PER_MASS, periods: int = 8) -> float:
    """Frequency (Hz) of a mass on ``springs`` parallel cubic springs, released at rest at
    ``amplitude_m``, found by simulating it and timing its zero crossings."""
    stiffness = springs * stiffness_n_m3 / mass_kg
    guess_period = 2 * math.pi / (CUBIC_FREQUENCY_CONSTANT * amplitude_m * math.sqrt(stiffness))

    def motion(_t, state):
        x, v = state
        return [v, -stiffness * x**3]

    times = np.linspace(0.0, periods * guess_period, periods * 200 + 1)
    solution = solve_ivp(motion, (times[0], times[-1]), [amplitude_m, 0.0], t_eval=times,
                         method="DOP853", rtol=1e-10, atol=1e-12 * amplitude_m)
    x = solution.y[0]
    falling = np.flatnonzero((x[:-1] > 0) & (x[1:] <= 0))
    fraction = x[falling] / (x[falling] - x[falling + 1])  # linear interpolation within the step
    crossings = times[falling] + (times[falling + 1] - times[falling]) * fraction
    return float((crossings.size - 1) / (crossings[-1] - crossings[0]))


def stiffness_for_frequency(frequency_hz: float, mass_kg: float, amplitude_m: float,
                            springs: int = SPRINGS_PER_MASS) -> float:
    """Cubic stiffness k (N/m^3) of each spring at which the simulated wobble has the frequency."""
    for name, value in (("frequency_hz", frequency_hz), ("mass_kg", mass_kg), ("amplitude_m", amplitude_m)):
        if not (math.isfinite(value) and value > 0):
            raise InputError(name, f"must be positive, got {value!r}")
    omega = 2 * math.pi * frequency_hz
    stiffness = mass_kg / springs * (omega / (CUBIC_FREQUENCY_CONSTANT * amplitude_m)) ** 2
    # The simulated frequency grows as sqrt(k), so each correction below is a Newton step on
    # log k; the closed-form start is already within the integration's accuracy.
    for _ in range(5):
        simulated = simulated_wobble_frequency(stiffness, mass_kg, amplitude_m, springs)
        if abs(simulated - frequency_hz) <= 1e-7 * frequency_hz:
            break
        stiffness *= (frequency_hz / simulated) ** 2
    return stiffness


def near_critical_damping(frequency_hz: float, mass_kg: float, damping_ratio: float = 1.0,
                          springs: int = SPRINGS_PER_MASS) -> float:
    """Damping coefficient (N s/m) of each spring: ``damping_ratio`` of critical for the
    linear oscillator of the same frequency, 2 m omega, shared by the springs."""
    return damping_ratio * 2 * mass_kg * 2 * math.pi * frequency_hz / springs


def wobbling_spring(time_s, position_m, wobbling_mass_kg: float, amplitude_m: float | None = None,
                    damping_ratio: float = 1.0, slow_motion_cutoff_hz: float = SLOW_MOTION_CUTOFF_HZ,
                    springs: int = SPRINGS_PER_MASS) -> dict:
    """From a marker trajectory to the spring-damper of one wobbling mass.

    Returns ``frequency_hz``, ``amplitude_m`` (measured unless given), ``stiffness_n_m3`` and
    ``damping_ns_m`` (each of the ``springs`` springs) and ``damping_ratio``.
    """
    estimate = vibration_frequency(time_s, position_m, slow_motion_cutoff_hz)
    amplitude = estimate.amplitude_m if amplitude_m is None else amplitude_m
    frequency = estimate.frequency_hz
    return {"frequency_hz": frequency, "amplitude_m": amplitude,
            "stiffness_n_m3": stiffness_for_frequency(frequency, wobbling_mass_kg, amplitude, springs),
            "damping_ns_m": near_critical_damping(frequency, wobbling_mass_kg, damping_ratio, springs),
            "damping_ratio": damping_ratio}
