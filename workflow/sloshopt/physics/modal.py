"""Linear sloshing of an upright cylinder under lateral acceleration (potential flow).

The liquid of depth h in a cylinder of radius R has antisymmetric modes
eta_n(r, theta) = J1(k_n r) cos(theta) with k_n = xi_n / R, xi_n the zeros of
J1', and frequencies omega_n^2 = g k_n tanh(k_n h).  A lateral acceleration
a(t) of the container (in the direction theta = 0) drives the wall elevation
q_n(t) of mode n as

    q_n'' + 2 zeta omega_n q_n' + omega_n^2 q_n = -omega_n^2 (2 R / ((xi_n^2 - 1) g)) a(t),

from the expansion r = sum_n 2 R J1(k_n r) / ((xi_n^2 - 1) J1(xi_n)) on
[0, R].  The static gains 2 / (xi_n^2 - 1) add up to 1: a steady a gives the
tilted plane, wall rise R a / g.  The bottle's two lateral accelerations
(tangential R_w theta'', centripetal R_w theta'^2) drive the cos(theta) and
sin(theta) families, so the highest wall rise over the azimuth is
sqrt(Q_t^2 + Q_c^2) with Q = sum_n q_n.

This is the bottle's linear model: exact at small amplitude for a cylinder
(the CFD tests check interFoam against it), and a cheap feature of the
learning model for any bottle (radius at the rest level, depth of the liquid).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import signal, special

from .motion import MotionParams, bottle_accelerations, wheel_kinematics

__all__ = ["Modes", "cylinder_modes", "wall_rise", "LinearLevels", "linear_levels"]


@dataclass(frozen=True)
class Modes:
    """Antisymmetric sloshing modes: ``omega`` (rad/s) and static wall ``gain`` (m per m/s^2), shape (n,)."""

    omega: np.ndarray
    gain: np.ndarray

    @property
    def frequency(self) -> np.ndarray:
        """Mode frequencies, Hz, shape (n,)."""
        return self.omega / (2 * np.pi)


def cylinder_modes(radius: float, depth: float, g: float = 9.81, n_modes: int = 3) -> Modes:
    """The first ``n_modes`` antisymmetric modes of liquid of ``depth`` (m) in a cylinder of ``radius`` (m)."""
    if not (np.isfinite(radius) and radius > 0 and np.isfinite(depth) and depth > 0):
        raise ValueError(f"radius and depth must be finite and > 0 m, got {radius!r}, {depth!r}")
    xi = special.jnp_zeros(1, n_modes)
    k = xi / radius
    omega = np.sqrt(g * k * np.tanh(k * depth))
    return Modes(omega=omega, gain=2.0 * radius / ((xi**2 - 1.0) * g))


def _mode_response(a: np.ndarray, dt: float, omega: float, gain: float, zeta: float) -> np.ndarray:
    """Wall elevation (m) of one mode driven by acceleration samples ``a`` (..., m) at spacing ``dt`` (s).

    The oscillator is discretised exactly for inputs linear between samples
    (first-order hold) and run by ``scipy.signal.lfilter`` from rest.
    """
    num = [-gain * omega**2]
    den = [1.0, 2.0 * zeta * omega, omega**2]
    b, a_coef, _ = signal.cont2discrete((num, den), dt, method="foh")
    return signal.lfilter(np.ravel(b), a_coef, a, axis=-1)


def wall_rise(a_tangential: np.ndarray, a_centripetal: np.ndarray, dt: float, modes: Modes, zeta: float = 0.0) -> np.ndarray:
    """Highest linear wall rise over the azimuth (m), same shape as the inputs (..., m).

    ``a_tangential``, ``a_centripetal``: the two lateral accelerations (m/s^2)
    sampled every ``dt`` s from rest; ``zeta``: damping ratio of every mode.
    """
    q_t = sum(_mode_response(a_tangential, dt, w, c, zeta) for w, c in zip(modes.omega, modes.gain))
    q_c = sum(_mode_response(a_centripetal, dt, w, c, zeta) for w, c in zip(modes.omega, modes.gain))
    return np.hypot(q_t, q_c)


@dataclass(frozen=True)
class LinearLevels:
    """Linear wall rise of a batch of curves: ``t`` (m,), ``rise`` (B, m) in m, ``H1``/``H2`` (B,) in m."""

    t: np.ndarray
    rise: np.ndarray
    H1: np.ndarray
    H2: np.ndarray


def linear_levels(samples: np.ndarray, motion: MotionParams, radius: float, depth: float, t_r: float,
                  zeta: float = 0.0, g: float = 9.81, n_modes: int = 3, dt: float = 1e-3,
                  frequency_scale: float = 1.0) -> LinearLevels:
    """H1 (max over [0, t_c]) and H2 (max over [t_r, t_c]) of the linear wall rise of curves ``samples`` (B, 4, n).

    ``frequency_scale`` multiplies every mode's frequency (1: the cylinder's own; a value fitted to
    CFD results, ``frequency_fit``, accounts for what the cylinder does not: shoulder, large amplitude).
    """
    n_steps = int(round(motion.t_c / dt))
    kin = wheel_kinematics(samples, motion, motion.t_c, n_steps)
    a_t, a_c = bottle_accelerations(kin, motion.R_w)
    modes = cylinder_modes(radius, depth, g, n_modes)
    modes = Modes(modes.omega * frequency_scale, modes.gain)
    rise = wall_rise(a_t, a_c, motion.t_c / n_steps, modes, zeta)
    late = kin.t >= t_r
    return LinearLevels(kin.t, rise, rise.max(axis=1), rise[:, late].max(axis=1))
