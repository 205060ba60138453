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

A container with vertical walls and any horizontal section has modes
phi(x, y) cosh(k (z + h)) with grad^2 phi + k^2 phi = 0 in the section and
d phi / dn = 0 on its wall, and the same omega^2 = g k tanh(k h) (``mode_omega``):
``section_wavenumber`` finds the k of the mode the motion along y drives most,
from the section given as a mask of square cells.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import signal, sparse, special
from scipy.sparse.linalg import eigsh

from .motion import MotionParams, bottle_accelerations, wheel_kinematics

__all__ = [
    "Modes",
    "mode_omega",
    "cylinder_modes",
    "section_wavenumber",
    "wall_rise",
    "CylinderModel",
    "LinearLevels",
    "linear_levels",
]

XI_1 = float(special.jnp_zeros(1, 1)[0])  # 1.8412: the first zero of J1', k_1 R of a cylinder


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
    return Modes(omega=mode_omega(xi / radius, depth, g), gain=2.0 * radius / ((xi**2 - 1.0) * g))


def mode_omega(k, depth: float, g: float = 9.81):
    """omega (rad/s) of a sloshing mode of wavenumber ``k`` (1/m) in liquid ``depth`` (m) deep between vertical
    walls: omega^2 = g k tanh(k depth)."""
    k = np.asarray(k, dtype=float)
    return np.sqrt(g * k * np.tanh(k * depth))


def section_wavenumber(inside: np.ndarray, cell: float, n_modes: int = 8) -> float:
    """Wavenumber k (1/m) of the sloshing mode a motion along y drives most, for a vertical-walled container
    of horizontal section ``inside`` ((ny, nx) bool, True for the square cells ``cell`` m wide in the liquid;
    rows along y).

    The section's Neumann Laplacian on the cells (five-point, cell-centred: the wall on the cells' faces) has
    eigenpairs (k^2, phi); the mode driven along y is the one of the ``n_modes`` lowest (the constant excepted)
    with the largest share (sum y phi)^2 / (sum y^2 sum phi^2) of the static response y.  A circle of radius R
    gives 1.8412 / R, a rectangle 2b long in y gives pi / 2b, to O(cell / R) for a staircased curved wall.
    """
    inside = np.asarray(inside, dtype=bool)
    n = int(inside.sum())
    if inside.ndim != 2 or n < 4 * n_modes:
        raise ValueError(
            f"the section must be a 2-D mask of at least {4 * n_modes} cells, got shape {inside.shape} with {n} inside"
        )
    index = np.full(inside.shape, -1)
    index[inside] = np.arange(n)
    pairs = []
    for di, dj in ((1, 0), (0, 1)):  # neighbours along y, along x
        both = inside[di:, dj:] & inside[: inside.shape[0] - di, : inside.shape[1] - dj]
        pairs.append((index[di:, dj:][both], index[: inside.shape[0] - di, : inside.shape[1] - dj][both]))
    i, j = (np.concatenate(v) for v in zip(*pairs))
    adjacency = sparse.coo_matrix((np.ones(2 * len(i)), (np.r_[i, j], np.r_[j, i])), shape=(n, n)).tocsr()
    laplacian = sparse.diags(np.asarray(adjacency.sum(axis=1)).ravel()) - adjacency
    values, vectors = eigsh(laplacian.tocsc(), k=n_modes, sigma=-1e-6, which="LM")
    y = np.nonzero(inside)[0] * cell
    y = y - y.mean()
    share = (y @ vectors) ** 2 / (np.sum(vectors**2, axis=0) * (y @ y))
    share[values < 1e-9] = 0.0  # the constant (and the constants of separate pieces): no wave
    return float(np.sqrt(values[np.argmax(share)]) / cell)


def _mode_response(a: np.ndarray, dt: float, omega: float, gain: float, zeta: float) -> np.ndarray:
    """Wall elevation (m) of one mode driven by acceleration samples ``a`` (..., m) at spacing ``dt`` (s).

    The oscillator is discretised exactly for inputs linear between samples
    (first-order hold) and run by ``scipy.signal.lfilter`` from rest.
    """
    num = [-gain * omega**2]
    den = [1.0, 2.0 * zeta * omega, omega**2]
    b, a_coef, _ = signal.cont2discrete((num, den), dt, method="foh")
    return signal.lfilter(np.ravel(b), a_coef, a, axis=-1)


def wall_rise(
    a_tangential: np.ndarray, a_centripetal: np.ndarray, dt: float, modes: Modes, zeta: float = 0.0
) -> np.ndarray:
    """Highest linear wall rise over the azimuth (m), same shape as the inputs (..., m).

    ``a_tangential``, ``a_centripetal``: the two lateral accelerations (m/s^2)
    sampled every ``dt`` s from rest; ``zeta``: damping ratio of every mode.
    """
    q_t = sum(_mode_response(a_tangential, dt, w, c, zeta) for w, c in zip(modes.omega, modes.gain))
    q_c = sum(_mode_response(a_centripetal, dt, w, c, zeta) for w, c in zip(modes.omega, modes.gain))
    return np.hypot(q_t, q_c)


@dataclass(frozen=True)
class CylinderModel:
    """The linear sloshing model of a bottle: liquid ``depth`` (m) deep in a cylinder of ``radius`` (m), its first
    ``n_modes`` modes, each damped by the ratio ``zeta``, under gravity ``g`` (m/s^2).

    ``frequency_scale`` multiplies every mode's frequency (1: the cylinder's own; a value fitted to
    CFD results, ``frequency_fit``, accounts for what the cylinder does not: shoulder, large amplitude).
    """

    radius: float
    depth: float
    zeta: float = 0.0
    g: float = 9.81
    n_modes: int = 3
    frequency_scale: float = 1.0

    def modes(self) -> Modes:
        """The model's modes, frequencies scaled by ``frequency_scale``."""
        modes = cylinder_modes(self.radius, self.depth, self.g, self.n_modes)
        return Modes(modes.omega * self.frequency_scale, modes.gain)


@dataclass(frozen=True)
class LinearLevels:
    """Linear wall rise of a batch of curves: ``t`` (m,), ``rise`` (B, m) in m, ``H1``/``H2`` (B,) in m."""

    t: np.ndarray
    rise: np.ndarray
    H1: np.ndarray
    H2: np.ndarray


def linear_levels(
    samples: np.ndarray, motion: MotionParams, model: CylinderModel, t_r: float, *, dt: float = 1e-3
) -> LinearLevels:
    """H1 (max over [0, t_c]) and H2 (max over [t_r, t_c]) of the linear wall rise of curves ``samples`` (B, 4, n)
    on the bottle ``model``, from wheel kinematics sampled every ``dt`` s (about)."""
    n_steps = int(round(motion.t_c / dt))
    kin = wheel_kinematics(samples, motion, motion.t_c, n_steps)
    a_t, a_c = bottle_accelerations(kin, motion.R_w)
    rise = wall_rise(a_t, a_c, motion.t_c / n_steps, model.modes(), model.zeta)
    late = kin.t >= t_r
    return LinearLevels(kin.t, rise, rise.max(axis=1), rise[:, late].max(axis=1))
