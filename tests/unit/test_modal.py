"""The linear sloshing model of an upright cylinder (``sloshopt.physics.modal``) against closed-form
results, and the CFD evaluator against it at small amplitude.

Analytic checks (exact up to the stated discretisation):

* mode frequencies: omega^2 = g k tanh(k h), k = xi / R with the tabulated zeros of J1'
  1.8412, 5.3314, 8.5363 (4 decimals: rel 1e-4);
* static gains 2 / (xi^2 - 1): their sum tends to 1 (the tilted plane, wall rise R a / g)
  with the tail 2 / (pi^2 N) after N modes, since xi_n -> (n + 1/4) pi;
* a step of acceleration gives q = -c a (1 - cos omega t) undamped and the standard damped
  step response with zeta; the first-order hold ramps the step in over one sample, so the
  error is ~ omega dt / 2 (held to 0.6 omega dt);
* resonant forcing a sin(omega t) gives q = -(c a / 2)(sin omega t - omega t cos omega t);
* the residual wave after a move is the Duhamel integral c omega |int a(s) e^(i omega s) ds|.

The CFD check (``cfd``, one smoke run of ~25 s): the evaluator on ``foam.geometry.cylinder()``
(R = h = 25 mm, water and air) under the modified sine at theta_f = 0.01 rad (35 x below the
paper's 0.35; wall rise ~0.45 mm, 0.2 of a smoke cell) against the linear model with water's
surface tension.  The case's 90 degree contact angle (zeroGradient alpha) keeps the J1' mode
shapes; capillarity stiffens each mode, omega^2 = (g k + sigma k^3 / rho) tanh(k h), and lowers
its static gain by 1 / (1 + B), B = sigma k^2 / (rho g) (0.040, 0.34, 0.86 for the first three
modes), with the forcing unchanged.  Ten modes.  Measured on smoke (a, theory; deviation):

* residual frequency of h_max (twice mode 1, h_max being the highest level over the
  azimuth): 8.494 Hz against 8.510 Hz, -0.2 % (without capillarity 8.343 Hz, +1.8 %):
  held to 1 %, tight enough to tell the capillary shift (2 %) apart;
* H1 0.4380 mm against 0.4480 mm, -2.2 %; H2 0.2643 mm against 0.2754 mm, -4.0 %, with
  h_max taken at the wall faces (extrapolated from the wall columns; with the levels at the
  column centres it was -4.7 % and -4.2 %).  The rest is the smoke mesh: the deficit was
  the same fraction at theta_f = 0.005 and 0.02 rad, so it is linear, not amplitude
  resolution, and it is not the decay of the residual wave (that fits zeta ~ 0.01 and costs
  H1 only ~1 %).  Held to -8 % ... +2 % (the CFD may lose energy, not gain it).
"""

from __future__ import annotations

import numpy as np
import pytest
from sloshopt.curves.standard import standard_curve
from sloshopt.physics.modal import (
    CylinderModel,
    Modes,
    cylinder_modes,
    linear_levels,
    mode_omega,
    section_wavenumber,
    wall_rise,
)
from sloshopt.physics.motion import MotionParams, bottle_accelerations, wheel_kinematics
from sloshopt.physics.spectra import cylinder_mode_frequency, tank_mode_frequency

G = 9.81
R = H = 0.025
J1P_ZEROS = np.array([1.8412, 5.3314, 8.5363])  # tabulated (Abramowitz & Stegun 9.5)


def test_frequencies_are_the_J1_prime_zeros():
    modes = cylinder_modes(R, H, G, n_modes=3)
    k = J1P_ZEROS / R
    np.testing.assert_allclose(modes.omega, np.sqrt(G * k * np.tanh(k * H)), rtol=1e-4)
    assert modes.frequency[0] == pytest.approx(cylinder_mode_frequency(R, H, G), rel=1e-4)
    # Deep liquid: tanh -> 1, omega^2 = g k.
    assert cylinder_modes(R, 10.0, G).omega[0] ** 2 == pytest.approx(G * J1P_ZEROS[0] / R, rel=1e-4)


@pytest.mark.parametrize("n", [10, 50, 200])
def test_static_gains_sum_to_one(n):
    share = cylinder_modes(R, H, G, n_modes=n).gain * G / R  # static wall rise per R a / g, each mode
    tail = 1.0 - share.sum()
    # Measured: 0.976, 0.995, 0.999 of the asymptotic tail.
    assert 0.97 < tail / (2.0 / (np.pi**2 * n)) <= 1.0


def test_constant_acceleration_gives_the_tilted_plane():
    # Critically damped modes settle on the static response: wall rise R a / g (less the tail).
    a, dt, n = 0.8, 1e-3, 50
    modes = cylinder_modes(R, H, G, n_modes=n)
    steady = np.full(3000, a)
    rise_t = wall_rise(steady, np.zeros_like(steady), dt, modes, zeta=1.0)
    assert rise_t[-1] == pytest.approx(a * modes.gain.sum(), rel=1e-9)
    assert rise_t[-1] == pytest.approx(R * a / G, rel=2.0 / (np.pi**2 * n))
    # Either lateral direction tilts the surface alike; both at once by sqrt(2).
    rise_c = wall_rise(np.zeros_like(steady), steady, dt, modes, zeta=1.0)
    np.testing.assert_allclose(rise_c, rise_t, rtol=1e-12)
    assert wall_rise(steady, steady, dt, modes, zeta=1.0)[-1] == pytest.approx(np.sqrt(2) * rise_t[-1], rel=1e-12)


@pytest.mark.parametrize("zeta", [0.0, 0.05])
def test_step_of_acceleration_is_the_oscillator_step_response(zeta):
    omega, gain, a, dt = 26.0, 0.002, 1.5, 1e-4
    t = np.arange(0.0, 2.0, dt)
    rise = wall_rise(np.full(t.size, a), np.zeros(t.size), dt, Modes(np.array([omega]), np.array([gain])), zeta)
    wd = omega * np.sqrt(1 - zeta**2)
    q = -gain * a * (1 - np.exp(-zeta * omega * t) * (np.cos(wd * t) + zeta / np.sqrt(1 - zeta**2) * np.sin(wd * t)))
    assert np.max(np.abs(rise - np.abs(q))) < 0.6 * omega * dt * gain * a


def test_resonant_forcing_grows_linearly():
    omega, gain, a, dt = 26.0, 0.002, 1.5, 1e-4
    t = np.arange(0.0, 2.0, dt)
    rise = wall_rise(a * np.sin(omega * t), np.zeros(t.size), dt, Modes(np.array([omega]), np.array([gain])))
    q = -0.5 * gain * a * (np.sin(omega * t) - omega * t * np.cos(omega * t))
    assert np.max(np.abs(rise - np.abs(q))) < 1e-5 * 0.5 * gain * a * omega * t[-1]


def test_residual_wave_is_the_duhamel_integral():
    # After the move (and the drive lag, e^-7.5 by t_r) mode 1 oscillates freely with the
    # amplitude c omega |int_0^t_r a(s) e^(i omega s) ds|, per lateral direction.
    motion, t_r, dt = MotionParams(theta_f=0.01), 0.6, 1e-3
    curve = standard_curve("modified-sine")
    levels = linear_levels(curve.samples[None], motion, CylinderModel(R, H, n_modes=1), t_r, dt=dt)
    (omega,), (gain,) = cylinder_modes(R, H, G, n_modes=1).omega, cylinder_modes(R, H, G, n_modes=1).gain
    kin = wheel_kinematics(curve.samples[None], motion, motion.t_c, int(round(motion.t_c / dt)))
    early, late = kin.t <= t_r, kin.t >= t_r
    q = []
    for a in bottle_accelerations(kin, motion.R_w):
        amp = gain * omega * np.trapezoid(a[0, early] * np.exp(1j * omega * kin.t[early]), kin.t[early])
        q.append(np.imag(amp * np.exp(-1j * omega * kin.t[late])))  # = -c w int a(s) sin w(t - s) ds
    assert levels.H2[0] == pytest.approx(np.hypot(*q).max(), rel=1e-3)
    # And it is linear in the wheel angle (the centripetal part, ~ theta_f^2, is 1e-4 of it).
    double = linear_levels(curve.samples[None], MotionParams(theta_f=0.02), CylinderModel(R, H, n_modes=1), t_r, dt=dt)
    assert double.H2[0] == pytest.approx(2 * levels.H2[0], rel=1e-3)


def _cells(half_x: float, half_y: float, n: int):
    """Cell centres (rows along y) of an n x n grid over [-W, W]^2, W the larger half-width; and its cell."""
    w = max(half_x, half_y)
    cell = 2 * w / n
    c = (np.arange(n) + 0.5) * cell - w
    x, y = np.meshgrid(c, c)
    return x, y, cell


def test_section_of_a_circle_has_the_cylinder_mode():
    x, y, cell = _cells(R, R, 160)
    k = section_wavenumber(x**2 + y**2 < R**2, cell)
    assert k == pytest.approx(1.8411837813406593 / R, rel=3e-3)  # staircase wall: O(cell / R) = 1e-2 at most


@pytest.mark.parametrize("half_x, half_y", [(0.025, 0.015), (0.015, 0.025)])
def test_section_of_a_rectangle_has_the_tank_mode_along_the_motion(half_x, half_y):
    # cos(pi (y + b) / 2b) along y, whichever side is longer; the mode across (pi / 2a) is not driven along y.
    x, y, cell = _cells(half_x, half_y, 200)
    k = section_wavenumber((np.abs(x) < half_x) & (np.abs(y) < half_y), cell)
    assert k == pytest.approx(np.pi / (2 * half_y), rel=1e-4)
    omega = mode_omega(k, H, G)
    assert omega / (2 * np.pi) == pytest.approx(tank_mode_frequency(2 * half_y, H, G), rel=1e-4)


def test_section_too_small_is_refused():
    with pytest.raises(ValueError, match="at least 32 cells"):
        section_wavenumber(np.ones((4, 4), bool), 1e-3)
