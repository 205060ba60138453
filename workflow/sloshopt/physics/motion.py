"""Wheel motion from a cam curve (paper eqs 19-20) and the bottle's accelerations.

The reference angle is theta_ref(t) = theta_f S(t / t_f) for t < t_f, then a
dwell at theta_f up to the cycle time t_c (eq 20).  The wheel follows it
through the first-order lag 1 / (tau s + 1) (eq 19), integrated here as the
ODE tau theta' = theta_ref - theta; then theta' = (theta_ref - theta) / tau and
theta'' = (theta_ref' - theta') / tau are consistent with theta by
construction.  tau = 0 means no lag.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numba
import numpy as np

__all__ = ["MotionParams", "Kinematics", "reference_motion", "kinematics", "wheel_kinematics", "bottle_accelerations"]


@dataclass(frozen=True)
class MotionParams:
    """Machine parameters; defaults are the paper's Table II and eq 19."""

    R_w: float = 0.45  # m, radius of the bottle's circular path
    theta_f: float = 0.35  # rad, wheel angle of one move
    t_f: float = 0.45  # s, duration of the move
    t_c: float = 1.5  # s, cycle time (move + dwell)
    tau: float = 0.02  # s, time constant of the drive's first-order lag; 0: none

    def __post_init__(self):
        for name, low in (("R_w", 0.0), ("theta_f", 0.0), ("t_f", 0.0)):
            value = getattr(self, name)
            if not np.isfinite(value) or value <= low:
                raise ValueError(f"{name} must be > {low:g}, got {value!r}")
        if not np.isfinite(self.t_c) or self.t_c < self.t_f:
            raise ValueError(f"t_c must be >= t_f = {self.t_f:g} s, got {self.t_c!r}")
        if not np.isfinite(self.tau) or self.tau < 0:
            raise ValueError(f"tau must be >= 0, got {self.tau!r}")

    def as_dict(self) -> dict:
        return asdict(self)


@numba.njit(cache=True, inline="always")
def _hermite5(y0, d0, c0, y1, d1, c1, s, h):
    """Quintic Hermite value at s in [0, 1] of a cell of width h from the value,
    first and second derivative (y, d, c) at each end."""
    s2 = s * s
    s3 = s2 * s
    s4 = s2 * s2
    s5 = s4 * s
    h00 = 1 - 10 * s3 + 15 * s4 - 6 * s5
    h10 = s - 6 * s3 + 8 * s4 - 3 * s5
    h20 = 0.5 * (s2 - 3 * s3 + 3 * s4 - s5)
    h01 = 10 * s3 - 15 * s4 + 6 * s5
    h11 = -4 * s3 + 7 * s4 - 3 * s5
    h21 = 0.5 * (s3 - 2 * s4 + s5)
    return h00 * y0 + h10 * h * d0 + h20 * h * h * c0 + h01 * y1 + h11 * h * d1 + h21 * h * h * c1


@numba.njit(cache=True, inline="always")
def _hermite3(y0, d0, y1, d1, s, h):
    """Cubic Hermite value at s in [0, 1] of a cell of width h."""
    s2 = s * s
    s3 = s2 * s
    return (2 * s3 - 3 * s2 + 1) * y0 + (s3 - 2 * s2 + s) * h * d0 + (3 * s2 - 2 * s3) * y1 + (s3 - s2) * h * d1


@numba.njit(cache=True)
def reference_motion(samples, t, theta_f, t_f):
    """theta_ref, theta_ref', theta_ref'' at time t for one curve ``samples`` (4, n).

    S comes from quintic Hermite interpolation of (S, V, A), V from (V, A, J)
    and A from cubic Hermite of (A, J): accurate far below the grid spacing.
    """
    if t >= t_f:
        return theta_f, 0.0, 0.0
    n = samples.shape[1]
    dT = 1.0 / (n - 1)
    x = max(t / t_f, 0.0) / dT
    i = min(int(x), n - 2)
    s = x - i
    S, V, A, J = samples[0], samples[1], samples[2], samples[3]
    Sv = _hermite5(S[i], V[i], A[i], S[i + 1], V[i + 1], A[i + 1], s, dT)
    Vv = _hermite5(V[i], A[i], J[i], V[i + 1], A[i + 1], J[i + 1], s, dT)
    Av = _hermite3(A[i], J[i], A[i + 1], J[i + 1], s, dT)
    return theta_f * Sv, theta_f / t_f * Vv, theta_f / (t_f * t_f) * Av


@numba.njit(cache=True)
def kinematics(samples, theta_f, t_f, tau, h, n_steps, out):
    """Fill ``out`` (3, n_steps + 1) with theta, theta', theta'' at t = k h.

    With tau > 0 the lag tau theta' = theta_ref - theta is integrated by RK4
    (reference sampled at the grid points and midpoints) during the move, and
    solved exactly during the dwell; theta' and theta'' then follow from the
    lag law, consistent with theta.
    """
    r0, w0, a0 = reference_motion(samples, 0.0, theta_f, t_f)
    if tau == 0.0:
        for k in range(n_steps + 1):
            r, w, a = reference_motion(samples, k * h, theta_f, t_f)
            out[0, k], out[1, k], out[2, k] = r, w, a
        return
    y = r0
    u0, du0 = r0, w0
    decay = np.exp(-h / tau)
    for k in range(n_steps + 1):
        w = (u0 - y) / tau
        out[0, k], out[1, k], out[2, k] = y, w, (du0 - w) / tau
        if k == n_steps:
            break
        if k * h >= t_f:  # dwell: the lag relaxes exactly as exp(-t / tau)
            y = theta_f + (y - theta_f) * decay
            continue
        um = reference_motion(samples, (k + 0.5) * h, theta_f, t_f)[0]
        u1, du1, _ = reference_motion(samples, (k + 1) * h, theta_f, t_f)
        k1 = (u0 - y) / tau
        k2 = (um - (y + 0.5 * h * k1)) / tau
        k3 = (um - (y + 0.5 * h * k2)) / tau
        k4 = (u1 - (y + h * k3)) / tau
        y = y + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        u0, du0 = u1, du1


@numba.njit(cache=True, parallel=True)
def _kinematics_batch(samples, theta_f, t_f, tau, h, n_steps):
    B = samples.shape[0]
    out = np.empty((B, 3, n_steps + 1))
    for b in numba.prange(B):
        kinematics(samples[b], theta_f, t_f, tau, h, n_steps, out[b])
    return out


@dataclass(frozen=True)
class Kinematics:
    """Wheel angle and its derivatives on a uniform time grid.

    ``t`` has shape ``(m,)``; ``theta``, ``omega`` (theta'), ``alpha`` (theta'')
    have shape ``(B, m)``, in rad, rad/s and rad/s^2.
    """

    t: np.ndarray
    theta: np.ndarray
    omega: np.ndarray
    alpha: np.ndarray


def wheel_kinematics(samples: np.ndarray, params: MotionParams, t_end: float, n_steps: int) -> Kinematics:
    """theta, theta', theta'' of the lagged wheel on ``linspace(0, t_end, n_steps + 1)``.

    ``samples`` has shape ``(B, 4, n)``, or ``(4, n)`` for one curve (B = 1).
    """
    samples = np.ascontiguousarray(samples, dtype=float)
    if samples.ndim == 2:
        samples = samples[None]
    h = t_end / n_steps
    out = _kinematics_batch(samples, params.theta_f, params.t_f, params.tau, h, n_steps)
    return Kinematics(np.linspace(0.0, t_end, n_steps + 1), out[:, 0], out[:, 1], out[:, 2])


def bottle_accelerations(kin: Kinematics, R_w: float) -> tuple[np.ndarray, np.ndarray]:
    """Tangential R_w theta'' and centripetal R_w theta'^2 (m/s^2), each ``(B, m)``."""
    return R_w * kin.alpha, R_w * kin.omega**2
