"""The ``tabulatedAccelerationSource`` table: body acceleration of the bottle.

Frame (one of two consistent forms; the last paragraph says why they must not be mixed): the
bottle axis is the z axis through the origin, x points away from the wheel
axis, y along the motion.  The frame turns with the wheel, theta(t) about z.
The bottle axis moves on a circle of radius R_w, so its acceleration in this
frame is

    a = (-R_w theta'^2, R_w theta'', 0)       (centripetal, tangential)

and the frame's own rotation adds Omega = (0, 0, theta') and
dOmega/dt = (0, 0, theta'') about the origin (centrifugal and Euler terms of
the liquid's offset from the axis, and Coriolis).  OpenFOAM applies
g - a (through gh) and -(2 Omega x U + Omega x (Omega x x) + dOmega/dt x x).
The other consistent form (wheel axis at the origin, a = 0) must not be
combined with this one: that double-counts the wheel's centripetal and
tangential terms.

The table is interpolated by splines and is fatal outside its range, so it is
sampled densely (1 ms by default) and covers [-margin, t_end + margin].
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..physics.motion import MotionParams, bottle_accelerations, wheel_kinematics

__all__ = [
    "AccelerationTable",
    "WheelAngleTable",
    "from_curve",
    "lateral",
    "pulse",
    "at_rest",
    "write_table",
    "wheel_angle",
    "write_motion_table",
]


@dataclass(frozen=True)
class AccelerationTable:
    """Rows of the table: ``t`` (m,), ``a``, ``omega``, ``domega`` (m, 3) in SI units."""

    t: np.ndarray
    a: np.ndarray
    omega: np.ndarray
    domega: np.ndarray

    def __post_init__(self):
        m = self.t.shape[0]
        for name in ("a", "omega", "domega"):
            if getattr(self, name).shape != (m, 3):
                raise ValueError(f"{name} must have shape ({m}, 3), got {getattr(self, name).shape}")
        if m < 4 or np.any(np.diff(self.t) <= 0):
            raise ValueError("t must increase strictly with at least 4 rows")
        if not all(np.all(np.isfinite(getattr(self, n))) for n in ("t", "a", "omega", "domega")):
            raise ValueError("acceleration table has non-finite values")

    @property
    def span(self) -> tuple[float, float]:
        return float(self.t[0]), float(self.t[-1])


def _grid(t_end: float, dt: float, margin: float):
    n_steps = int(np.ceil((t_end + margin) / dt - 1e-9))
    return n_steps, n_steps * dt


def from_curve(
    samples: np.ndarray, motion: MotionParams, t_end: float | None = None, dt: float = 1e-3, margin: float = 0.05
) -> AccelerationTable:
    """Table of the lagged wheel motion of one curve.

    Parameters
    ----------
    samples : (4, n) array, S, V, A, J of the cam curve on the uniform T grid.
    motion : machine parameters (R_w in m, theta_f in rad, t_f, t_c, tau in s).
    t_end : s, end of the run (default t_c).
    dt : s, row spacing.
    margin : s, extra rows before 0 (at rest) and after t_end.

    Returns
    -------
    AccelerationTable with a = (-R_w theta'^2, R_w theta'', 0) m/s^2,
    Omega = (0, 0, theta') rad/s, dOmega/dt = (0, 0, theta'') rad/s^2.
    """
    t_end = motion.t_c if t_end is None else t_end
    n_steps, t_last = _grid(t_end, dt, margin)
    kin = wheel_kinematics(np.asarray(samples, float), motion, t_last, n_steps)
    w, al = kin.omega[0], kin.alpha[0]
    tangential, centripetal = (x[0] for x in bottle_accelerations(kin, motion.R_w))
    zeros = np.zeros_like(w)
    a = np.column_stack([-centripetal, tangential, zeros])
    omega = np.column_stack([zeros, zeros, w])
    domega = np.column_stack([zeros, zeros, al])
    return _with_lead(kin.t, a, omega, domega, dt, margin)


def _with_lead(t, a, omega, domega, dt, margin):
    """Prepend rows at rest for t in [-margin, 0)."""
    n_lead = max(int(np.ceil(margin / dt - 1e-9)), 2)
    t_lead = -dt * np.arange(n_lead, 0, -1)
    z = np.zeros((n_lead, 3))
    return AccelerationTable(
        np.concatenate([t_lead, t]), np.vstack([z, a]), np.vstack([z, omega]), np.vstack([z, domega])
    )


def lateral(
    accel: float, t_end: float, ramp: float, dt: float = 1e-3, margin: float = 0.05, axis: int = 0
) -> AccelerationTable:
    """Constant frame acceleration ``accel`` (m/s^2) along ``axis``, ramped in over ``ramp`` s
    by a raised cosine (smooth: zero slope at both ends), no rotation."""
    n_steps, t_last = _grid(t_end, dt, margin)
    t = np.linspace(0.0, t_last, n_steps + 1)
    s = np.clip(t / ramp, 0.0, 1.0) if ramp > 0 else np.ones_like(t)
    a = np.zeros((t.size, 3))
    a[:, axis] = accel * 0.5 * (1.0 - np.cos(np.pi * s))
    z = np.zeros_like(a)
    return _with_lead(t, a, z, z.copy(), dt, margin)


def pulse(
    accel: float, duration: float, t_end: float, dt: float = 1e-3, margin: float = 0.05, axis: int = 0
) -> AccelerationTable:
    """One smooth pulse of frame acceleration along ``axis``: ``accel`` sin²(pi t / duration) (m/s^2) for
    t < ``duration`` (s), then none (the liquid then rings down freely), no rotation."""
    n_steps, t_last = _grid(t_end, dt, margin)
    t = np.linspace(0.0, t_last, n_steps + 1)
    a = np.zeros((t.size, 3))
    a[:, axis] = np.where((t > 0) & (t < duration), accel * np.sin(np.pi * t / duration) ** 2, 0.0)
    z = np.zeros_like(a)
    return _with_lead(t, a, z, z.copy(), dt, margin)


def at_rest(t_end: float, dt: float = 0.01, margin: float = 0.05) -> AccelerationTable:
    """All-zero table (the bottle at rest)."""
    return lateral(0.0, t_end, 0.0, dt, margin)


def write_table(table: AccelerationTable, path: str | Path) -> Path:
    """Write rows ``(t ((ax ay az) (Ox Oy Oz) (dOx dOy dOz)))`` as an OpenFOAM list."""
    path = Path(path)
    fmt = "%.9g"

    def vec(v):
        return "(" + " ".join(fmt % x for x in v) + ")"

    lines = [
        f"// sloshopt: t [s], ((a [m/s^2]) (Omega [rad/s]) (dOmega/dt [rad/s^2])); {table.t.size} rows",
        str(table.t.size),
        "(",
    ]
    for i in range(table.t.size):
        lines.append(f"({fmt % table.t[i]} ({vec(table.a[i])} {vec(table.omega[i])} {vec(table.domega[i])}))")
    lines.append(")")
    path.write_text("\n".join(lines) + "\n")
    return path


@dataclass(frozen=True)
class WheelAngleTable:
    """Wheel angle ``theta`` (rad) at times ``t`` (s): the moving-mesh alternative.

    Used only to cross-check the body-acceleration input: the mesh turns
    rigidly with the wheel about the wheel axis at (-R_w, 0, 0)
    (``tabulated6DoFMotion``) and no acceleration source is applied.
    """

    t: np.ndarray
    theta: np.ndarray
    R_w: float


def wheel_angle(
    samples: np.ndarray, motion: MotionParams, t_end: float | None = None, dt: float = 1e-3, margin: float = 0.05
) -> WheelAngleTable:
    t_end = motion.t_c if t_end is None else t_end
    n_steps, t_last = _grid(t_end, dt, margin)
    kin = wheel_kinematics(np.asarray(samples, float), motion, t_last, n_steps)
    n_lead = max(int(np.ceil(margin / dt - 1e-9)), 2)
    t = np.concatenate([-dt * np.arange(n_lead, 0, -1), kin.t])
    theta = np.concatenate([np.full(n_lead, kin.theta[0, 0]), kin.theta[0]])
    return WheelAngleTable(t, theta, motion.R_w)


def write_motion_table(table: WheelAngleTable, path: str | Path) -> Path:
    """Rows ``(t ((0 0 0) (0 0 theta_deg)))`` for ``tabulated6DoFMotion`` (rotation in degrees)."""
    path = Path(path)
    lines = [f"// sloshopt: t [s], ((translation [m]) (rotation [deg])); {table.t.size} rows", str(table.t.size), "("]
    for tv, th in zip(table.t, np.degrees(table.theta)):
        lines.append(f"({tv:.9g} ((0 0 0) (0 0 {th:.12g})))")
    lines.append(")")
    path.write_text("\n".join(lines) + "\n")
    return path
