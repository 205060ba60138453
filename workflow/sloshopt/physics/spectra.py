"""Frequencies (and the decay) of sloshing signals, measured and analytic."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "dominant_frequency",
    "DampedCosine",
    "fit_damped_cosine",
    "fitted_frequency",
    "cylinder_mode_frequency",
    "tank_mode_frequency",
    "BESSEL_J1_PRIME_ZERO",
]

BESSEL_J1_PRIME_ZERO = 1.8412
"""First zero of J1': the first antisymmetric sloshing mode of an upright cylinder."""


def dominant_frequency(t: np.ndarray, value: np.ndarray, t_from: float = 0.0) -> float:
    """Frequency (Hz) of the highest spectral peak of value(t) for t >= t_from.

    Mean removed, Hann window, zero-padded 16x; ``t`` uniform, shape (m,).
    """
    late = np.asarray(t) >= t_from
    tt, v = np.asarray(t, float)[late], np.asarray(value, float)[late]
    v = v - v.mean()
    n = 16 * v.size
    spectrum = np.abs(np.fft.rfft(v * np.hanning(v.size), n))
    freqs = np.fft.rfftfreq(n, float(np.median(np.diff(tt))))
    return float(freqs[1:][np.argmax(spectrum[1:])])


def cylinder_mode_frequency(radius: float, depth: float, g: float = 9.81) -> float:
    """First sloshing mode (Hz) of liquid of ``depth`` (m) in an upright cylinder of ``radius`` (m).

    f = sqrt(g k tanh(k depth)) / (2 pi), k = 1.8412 / radius (linear potential flow).
    """
    k = BESSEL_J1_PRIME_ZERO / radius
    return float(np.sqrt(g * k * np.tanh(k * depth)) / (2 * np.pi))


@dataclass(frozen=True)
class DampedCosine:
    """value(t) ~ amplitude exp(-gamma (t - t_0)) cos(2 pi frequency_hz (t - t_0) + phase) + offset, fitted from t_0:
    ``zeta`` = gamma / omega_n is the damping ratio (omega_n = sqrt((2 pi f)^2 + gamma^2)); ``rms``: of the residual."""

    frequency_hz: float
    gamma: float
    amplitude: float
    rms: float

    @property
    def zeta(self) -> float:
        return float(self.gamma / np.hypot(2 * np.pi * self.frequency_hz, self.gamma))


def fit_damped_cosine(t: np.ndarray, value: np.ndarray, t_from: float = 0.0) -> DampedCosine:
    """The damped cosine fitted by least squares (scipy ``curve_fit``) to value(t) for t >= t_from, started at
    ``dominant_frequency`` and from four phases (the best fit is kept); ``t`` need not be uniform, shape (m,)."""
    from scipy.optimize import curve_fit

    late = np.asarray(t, float) >= t_from
    tt, v = np.asarray(t, float)[late], np.asarray(value, float)[late]
    grid = np.linspace(tt[0], tt[-1], max(tt.size, 64))
    f0 = dominant_frequency(grid, np.interp(grid, tt, v))
    t0 = tt[0]

    def model(x, a, f, gamma, phi, c):
        return a * np.exp(-gamma * (x - t0)) * np.cos(2 * np.pi * f * (x - t0) + phi) + c

    guess = [0.5 * np.ptp(v), f0, 0.0, 0.0, float(v.mean())]
    best = min(
        (
            curve_fit(model, tt, v, p0=guess[:3] + [phi] + guess[4:], maxfev=20000)[0]
            for phi in (0.0, 0.5 * np.pi, np.pi, 1.5 * np.pi)
        ),
        key=lambda p: float(np.sum((model(tt, *p) - v) ** 2)),
    )
    rms = float(np.sqrt(np.mean((model(tt, *best) - v) ** 2)))
    return DampedCosine(float(abs(best[1])), float(best[2]), float(abs(best[0])), rms)


def fitted_frequency(t: np.ndarray, value: np.ndarray, t_from: float = 0.0) -> float:
    """Frequency (Hz) of the damped cosine fitted to value(t) for t >= t_from (``fit_damped_cosine``):
    finer than the spectral peak of a short record (whose bins are 1 / (16 T) wide)."""
    return fit_damped_cosine(t, value, t_from).frequency_hz


def tank_mode_frequency(
    length: float, depth: float, g: float = 9.81, sigma: float = 0.0, rho: float = 998.2, mode: int = 1
) -> float:
    """Sloshing mode ``mode`` (Hz) of liquid of ``depth`` (m) in a rectangular tank ``length`` (m) long in the
    direction of the motion: omega^2 = (g k + sigma k^3 / rho) tanh(k depth), k = mode pi / length (linear
    potential flow; ``sigma`` (N/m) and ``rho`` (kg/m^3) add capillary waves with a 90 degree contact angle)."""
    k = mode * np.pi / length
    return float(np.sqrt((g * k + sigma * k**3 / rho) * np.tanh(k * depth)) / (2 * np.pi))
