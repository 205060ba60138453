"""The dual-pendulum sloshing model (paper eqs 14-16), the surrogate evaluator.

Two projection pendulums of length l ride on the bottle; phi_x is driven by
the tangential acceleration R theta'' and phi_y by the centripetal R theta'^2
(eq 15), with viscous damping c/m.  The tilt of the combined pendulum is
phi = arctan sqrt(tan^2 phi_x + tan^2 phi_y) (eq 14).

Two readings of the printed model (see docs/method.md, "The dual-pendulum surrogate"):

``physical``
    Units as printed: theta' and theta'' are time derivatives of the wheel.
``paper``
    The curve's derivatives with respect to the dimensionless T are used as
    if they were time derivatives, which is the same as replacing R by
    R t_f^2.  Only under this reading do the paper's Section IV magnitudes
    (0.06 to 0.17 rad) come out.

Integration: fixed-step RK4 (default h = 3 ms) on the kinematics of
``sloshopt.motion``, with each local maximum of phi refined by the parabola
through its neighbours.
"""

from __future__ import annotations

import threading
from dataclasses import asdict, dataclass

import numba
import numpy as np

from .motion import MotionParams, kinematics

__all__ = ["PendulumParams", "READINGS", "NUMBA_LOCK", "Simulation", "simulate"]

NUMBA_LOCK = threading.Lock()
"""Held around numba kernels run from threads of one process (jobs may share one): numba's default
threading layer is not re-entrant."""

READINGS = ("physical", "paper")


@dataclass(frozen=True)
class PendulumParams:
    """Pendulum parameters (paper Table II) and integration settings."""

    l: float = 0.0082  # m, pendulum length
    g: float = 9.81  # m/s^2
    c_m: float = 0.05  # 1/s, viscous resistance per mass c/m
    reading: str = "physical"
    step: float = 3e-3  # s, RK4 step (max phi within ~3e-6 rad of a DOP853 solve)

    def __post_init__(self):
        if self.reading not in READINGS:
            raise ValueError(f"reading must be one of {', '.join(READINGS)}, got {self.reading!r}")
        for name in ("l", "g", "step"):
            if not np.isfinite(getattr(self, name)) or getattr(self, name) <= 0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)!r}")
        if not np.isfinite(self.c_m) or self.c_m < 0:
            raise ValueError(f"c_m must be >= 0, got {self.c_m!r}")

    def as_dict(self) -> dict:
        return asdict(self)


def effective_radius(motion: MotionParams, pendulum: PendulumParams) -> float:
    """Radius that multiplies theta'' and theta'^2 in eq 15 under the chosen reading (m)."""
    return motion.R_w * (motion.t_f**2 if pendulum.reading == "paper" else 1.0)


@numba.njit(cache=True, inline="always")
def _accel(sx, cx, sy, cy, wx, wy, omega, alpha, kr, kg, cm):
    """Angular accelerations of the two projection pendulums (eq 15)."""
    return -kr * alpha * cx - kg * sx - cm * wx, -kr * omega * omega * cy - kg * sy - cm * wy


@numba.njit(cache=True, inline="always")
def _peak(a, b, c):
    """Height of the parabola through three equally spaced values with b the largest."""
    curv = a - 2.0 * b + c
    return b - (a - c) ** 2 / (8.0 * curv) if curv < 0.0 else b


@numba.njit(cache=True)
def _simulate_one(samples, theta_f, t_f, tau, radius, l, g, cm, n_steps, h, k_r, kin, q):
    """Integrate one curve by RK4; fill ``q`` (n_steps + 1) with tan^2 phi; return (H1, H2).

    phi = arctan sqrt(q) is monotone in q, so local maxima are found on q and
    only they are converted and refined.  The sines and cosines of a step's
    first stage give q of the state it starts from.
    """
    kinematics(samples, theta_f, t_f, tau, 0.5 * h, 2 * n_steps, kin)
    kr, kg = radius / l, g / l
    px = wx = py = wy = 0.0
    hh = 0.5 * h
    for k in range(n_steps + 1):
        sx, cx, sy, cy = np.sin(px), np.cos(px), np.sin(py), np.cos(py)
        q[k] = (sx / cx) ** 2 + (sy / cy) ** 2
        if k == n_steps:
            break
        j = 2 * k
        ax1, ay1 = _accel(sx, cx, sy, cy, wx, wy, kin[1, j], kin[2, j], kr, kg, cm)
        p2x, w2x, p2y, w2y = px + hh * wx, wx + hh * ax1, py + hh * wy, wy + hh * ay1
        ax2, ay2 = _accel(
            np.sin(p2x), np.cos(p2x), np.sin(p2y), np.cos(p2y), w2x, w2y, kin[1, j + 1], kin[2, j + 1], kr, kg, cm
        )
        p3x, w3x, p3y, w3y = px + hh * w2x, wx + hh * ax2, py + hh * w2y, wy + hh * ay2
        ax3, ay3 = _accel(
            np.sin(p3x), np.cos(p3x), np.sin(p3y), np.cos(p3y), w3x, w3y, kin[1, j + 1], kin[2, j + 1], kr, kg, cm
        )
        p4x, w4x, p4y, w4y = px + h * w3x, wx + h * ax3, py + h * w3y, wy + h * ay3
        ax4, ay4 = _accel(
            np.sin(p4x), np.cos(p4x), np.sin(p4y), np.cos(p4y), w4x, w4y, kin[1, j + 2], kin[2, j + 2], kr, kg, cm
        )
        px += h / 6.0 * (wx + 2 * w2x + 2 * w3x + w4x)
        py += h / 6.0 * (wy + 2 * w2y + 2 * w3y + w4y)
        wx += h / 6.0 * (ax1 + 2 * ax2 + 2 * ax3 + ax4)
        wy += h / 6.0 * (ay1 + 2 * ay2 + 2 * ay3 + ay4)
    H1 = max(q[0], q[n_steps])
    H2 = max(q[min(k_r, n_steps)], q[n_steps])
    H1, H2 = np.arctan(np.sqrt(H1)), np.arctan(np.sqrt(H2))
    for k in range(1, n_steps):
        if q[k] >= q[k - 1] and q[k] >= q[k + 1]:
            top = _peak(np.arctan(np.sqrt(q[k - 1])), np.arctan(np.sqrt(q[k])), np.arctan(np.sqrt(q[k + 1])))
            H1 = max(H1, top)
            if k > k_r:
                H2 = max(H2, top)
    return H1, H2


@numba.njit(cache=True, parallel=True)
def _simulate_batch(samples, theta_f, t_f, tau, radius, l, g, cm, n_steps, h, k_r):
    B = samples.shape[0]
    H = np.empty((B, 2))
    q = np.empty((B, n_steps + 1))
    for b in numba.prange(B):
        kin = np.empty((3, 2 * n_steps + 1))
        H[b, 0], H[b, 1] = _simulate_one(samples[b], theta_f, t_f, tau, radius, l, g, cm, n_steps, h, k_r, kin, q[b])
    return H, q


@dataclass(frozen=True)
class Simulation:
    """Output of ``simulate``: times ``t`` (m,), tilt ``phi`` (B, m) in rad,
    objectives ``H`` (B, 2) = (H1, H2) in rad, ``finite`` (B,) flags."""

    t: np.ndarray
    phi: np.ndarray
    H: np.ndarray
    finite: np.ndarray


def simulate(samples: np.ndarray, motion: MotionParams, pendulum: PendulumParams, t_r: float) -> Simulation:
    """Run the dual pendulum for a batch of curves ``samples`` (B, 4, n) over [0, t_c].

    H1 is max phi over [0, t_c] and H2 max phi over [t_r, t_c] (rad).
    """
    if not 0.0 <= t_r <= motion.t_c:
        raise ValueError(f"t_r must be in [0, t_c = {motion.t_c:g}] s, got {t_r!r}")
    samples = np.ascontiguousarray(samples, dtype=float)
    if samples.ndim == 2:
        samples = samples[None]
    n_steps = max(int(np.ceil(motion.t_c / pendulum.step)), 2)
    h = motion.t_c / n_steps
    k_r = int(np.ceil(t_r / h - 1e-9))
    H, q = _simulate_batch(
        samples,
        motion.theta_f,
        motion.t_f,
        motion.tau,
        effective_radius(motion, pendulum),
        pendulum.l,
        pendulum.g,
        pendulum.c_m,
        n_steps,
        h,
        k_r,
    )
    phi = np.arctan(np.sqrt(q))
    finite = np.all(np.isfinite(q), axis=1) & np.all(np.isfinite(H), axis=1)
    return Simulation(np.linspace(0.0, motion.t_c, n_steps + 1), phi, H, finite)
