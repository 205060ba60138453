"""Frequencies of sloshing signals (``sloshopt.physics.spectra``): the fit against synthetic signals of known
frequency, the tank modes against the deep- and shallow-water limits of the dispersion relation."""

from __future__ import annotations

import numpy as np
import pytest
from sloshopt.physics.spectra import fitted_frequency, tank_mode_frequency


@pytest.mark.parametrize("f, gamma", [(5.2769, 0.6), (3.8393, 0.0), (10.55, 1.5)])
def test_fitted_frequency_recovers_a_damped_cosine_with_a_small_overtone(f, gamma):
    # 0.9 s of record on irregular steps, as an interFoam run writes them: the spectral bins are 0.07 Hz wide.
    rng = np.random.default_rng(7)
    t = 0.6 + np.cumsum(rng.uniform(1e-3, 3e-3, 450))
    t = t[t <= 1.5]
    v = 1e-4 * np.exp(-gamma * (t - 0.6)) * np.cos(2 * np.pi * f * t + 0.4) + 2e-6 * np.cos(2 * np.pi * 2.9 * f * t)
    fit = fitted_frequency(t, v + 3e-5, 0.6)
    assert fit == pytest.approx(f, rel=2e-3)
    assert abs(fit - f) < 0.25 / (16 * (t[-1] - t[0]))  # a quarter of dominant_frequency's bin


def test_tank_modes_in_deep_and_shallow_water():
    L, g = 0.03, 9.81
    k = np.pi / L
    # Deep water: omega^2 = g k; shallow: omega = k sqrt(g h).
    assert tank_mode_frequency(L, 10.0) == pytest.approx(np.sqrt(g * k) / (2 * np.pi), rel=1e-12)
    assert tank_mode_frequency(L, 1e-5) == pytest.approx(k * np.sqrt(g * 1e-5) / (2 * np.pi), rel=1e-6)
    # The third mode of deep water: sqrt(3) times the first; capillarity adds sigma k^3 / rho to g k.
    assert tank_mode_frequency(L, 10.0, mode=3) == pytest.approx(np.sqrt(3) * tank_mode_frequency(L, 10.0), rel=1e-12)
    capillary = tank_mode_frequency(L, 10.0, sigma=0.0728, rho=998.2)
    assert capillary == pytest.approx(np.sqrt(g * k + 0.0728 * k**3 / 998.2) / (2 * np.pi), rel=1e-12)
