"""What the drive can do: limits on a curve's peak acceleration, jerk and power (config ``drive``).

The limits are in the curve's dimensionless units (T = t / t_f, S = theta / theta_f):
peak |A| = max |d²S/dT²| (the torque a given inertia needs), peak |J| = max |d³S/dT³|
(the rate of change of torque) and peak |A·V| (the power, A the torque and V the speed).
On the wheel they are theta_f / t_f² · A (rad/s²), theta_f / t_f³ · J (rad/s³) and
theta_f² / t_f³ · A·V (rad²/s³: power per unit of inertia).  The modified sine has
peak |A| 5.528, |J| 69.47 and |A·V| 5.458.

A curve over a limit is drawn again while breeding and gets no evaluation (its verdict
is ``invalid``): the limits are hard, since a drive cannot follow such a curve at all.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

__all__ = ["LIMITS", "DriveLimits", "drive_peaks", "wheel_peaks"]

LIMITS = {"max_abs_A": "peak |A|", "max_abs_J": "peak |J|", "max_AV": "peak |A·V|"}
"""The config fields of the limits and the peak each bounds."""


def drive_peaks(samples: np.ndarray) -> dict[str, np.ndarray]:
    """Peaks ``(B,)`` of curves ``samples`` ``(B, 4, n)`` (or one ``(4, n)``): ``max_abs_A``, ``max_abs_J``,
    ``max_AV`` keyed as their limits, and the signed ``A_plus`` = max A, ``A_minus`` = min A."""
    s = np.asarray(samples, float).reshape(-1, *np.shape(samples)[-2:])
    V, A, J = s[:, 1], s[:, 2], s[:, 3]
    return {
        "max_abs_A": np.abs(A).max(axis=-1),
        "max_abs_J": np.abs(J).max(axis=-1),
        "max_AV": np.abs(A * V).max(axis=-1),
        "A_plus": A.max(axis=-1),
        "A_minus": A.min(axis=-1),
    }


def wheel_peaks(peaks: dict, theta_f: float, t_f: float) -> dict:
    """The dimensionless ``drive_peaks`` on the wheel: rad/s² (A), rad/s³ (J), rad²/s³ (A·V)."""
    scale = {
        "max_abs_A": theta_f / t_f**2,
        "A_plus": theta_f / t_f**2,
        "A_minus": theta_f / t_f**2,
        "max_abs_J": theta_f / t_f**3,
        "max_AV": theta_f**2 / t_f**3,
    }
    return {k: v * scale[k] for k, v in peaks.items() if k in scale}


@dataclass(frozen=True)
class DriveLimits:
    """Upper bounds on the peaks of ``drive_peaks`` (dimensionless; None: no limit)."""

    max_abs_A: float | None = None
    max_abs_J: float | None = None
    max_AV: float | None = None

    def __post_init__(self):
        for name in LIMITS:
            value = getattr(self, name)
            if value is not None and not (np.isfinite(value) and value > 0):
                raise ValueError(f"drive.{name}: got {value!r}, allowed: a number > 0")

    @classmethod
    def from_dict(cls, data: dict | None) -> DriveLimits:
        return cls(**(data or {}))

    def as_dict(self) -> dict:
        return {k: v for k, v in asdict(self).items() if v is not None}

    @property
    def active(self) -> bool:
        return any(getattr(self, name) is not None for name in LIMITS)

    def violations(self, samples: np.ndarray) -> np.ndarray:
        """The constraint value ``(B,)``, feasible where <= 0: the largest relative excess
        peak / limit - 1 over the limits set (0 for every curve when none is set)."""
        peaks = drive_peaks(samples)
        excess = [peaks[name] / getattr(self, name) - 1.0 for name in LIMITS if getattr(self, name) is not None]
        return np.max(excess, axis=0) if excess else np.zeros(len(peaks["max_abs_A"]))

    def broken(self, samples: np.ndarray) -> list[str]:
        """What one curve ``samples`` ``(4, n)`` breaks, one phrase a limit ("peak |A| 9.77 > drive.max_abs_A 8.29")."""
        peaks = drive_peaks(samples)
        return [
            f"{label} {peaks[name][0]:.4g} > drive.{name} {getattr(self, name):.4g}"
            for name, label in LIMITS.items()
            if getattr(self, name) is not None and peaks[name][0] > getattr(self, name)
        ]
