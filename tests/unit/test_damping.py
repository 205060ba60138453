"""The viscous damping estimate of the first mode, and the damped-cosine fit that measures a free decay.

Against closed forms: for deep liquid the bottom's share vanishes and the wall's Stokes layer
gives zeta = (1 / (2 sqrt 2)) sqrt(nu / (omega R^2)) (xi^2 + 1) / (xi^2 - 1), xi = 1.8412 (the
Bessel integral of the mode's energy is R^2 / 2 (1 - 1 / xi^2) J1(xi)^2 there); boundary-layer
losses scale with sqrt(nu), the interior's with nu.  The fit recovers the frequency and damping
ratio of a synthetic decay exactly.
"""

import math

import numpy as np
import pytest
from sloshopt.physics.damping import viscous_damping
from sloshopt.physics.spectra import BESSEL_J1_PRIME_ZERO, cylinder_mode_frequency, fit_damped_cosine


def test_deep_liquid_wall_damping_is_the_closed_form():
    R, nu = 0.025, 1e-6
    d = viscous_damping(R, 10 * R, nu)
    xi2 = BESSEL_J1_PRIME_ZERO**2
    omega = 2 * math.pi * cylinder_mode_frequency(R, 10 * R)
    expected = math.sqrt(nu / (omega * R**2)) * (xi2 + 1) / (xi2 - 1) / (2 * math.sqrt(2))
    assert d.wall == pytest.approx(expected, rel=1e-6)
    assert d.bottom < 1e-6 * d.wall
    assert d.omega == pytest.approx(omega)


def test_boundary_layers_scale_with_the_root_of_viscosity_and_the_interior_with_viscosity():
    a, b = viscous_damping(0.025, 0.025, 1e-6), viscous_damping(0.025, 0.025, 4e-6)
    assert (b.wall / a.wall, b.bottom / a.bottom, b.interior / a.interior) == pytest.approx((2, 2, 4), rel=1e-9)


def test_the_default_bottles_body_damps_about_half_a_per_cent():
    d = viscous_damping(0.025, 0.025)
    assert 0.004 < d.zeta < 0.007 and d.wall > d.bottom > 0 and d.interior > 0


@pytest.mark.parametrize("zeta", [0.005, 0.02, 0.08])
def test_the_fit_recovers_a_synthetic_decay(zeta):
    f_d = 4.2
    omega_n = 2 * np.pi * f_d / math.sqrt(1 - zeta**2)
    t = np.sort(np.r_[0.3, np.random.default_rng(1).uniform(0.3, 2.5, 900)])  # uneven, like solver steps
    y = 1.3e-3 * np.exp(-zeta * omega_n * (t - 0.3)) * np.cos(2 * np.pi * f_d * (t - 0.3) + 0.7) + 2e-5
    fit = fit_damped_cosine(t, y, 0.3)
    assert fit.frequency_hz == pytest.approx(f_d, rel=1e-6)
    assert fit.zeta == pytest.approx(zeta, rel=1e-5)
    assert fit.amplitude == pytest.approx(1.3e-3, rel=1e-5) and fit.rms < 1e-9
