"""What the drive can do: limits on a curve's peak acceleration, jerk and power (config ``drive``).

The limits are in the curve's dimensionless units (T = t / t_f, S = theta / theta_f):
peak |A| = max |d²S/dT²| (the torque a given inertia needs), peak |J| = max |d³S/dT³|
(the rate of change of torque) and peak |A·V| (the power, A the torque and V the speed).
On the wheel they are theta_f / t_f² · A (rad/s²), theta_f / t_f³ · J (rad/s³) and
theta_f² / t_f³ · A·V (rad²/s³: power per unit of inertia).  The modified sine has
peak |A| 5.528, |J| 69.47 and |A·V| 5.458.  A config may give each limit in the wheel's units
instead (``WHEEL_LIMITS``); ``DriveLimits.from_config`` turns it into the dimensionless one.

A curve over a limit is drawn again while breeding and gets no evaluation (its verdict
is ``invalid``): the limits are hard, since a drive cannot follow such a curve at all.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

__all__ = ["LIMITS", "WHEEL_LIMITS", "WHEEL_UNITS", "DriveLimits", "drive_peaks", "wheel_peaks", "wheel_scales"]

LIMITS = {"max_abs_A": "peak |A|", "max_abs_J": "peak |J|", "max_AV": "peak |A·V|"}
"""The config fields of the limits and the peak each bounds."""

WHEEL_LIMITS = {"max_abs_A": "max_wheel_acceleration", "max_abs_J": "max_wheel_jerk", "max_AV": "max_wheel_power"}
"""The config field of each limit in the wheel's units, keyed by the dimensionless field it stands for."""

WHEEL_UNITS = {"max_wheel_acceleration": "rad/s²", "max_wheel_jerk": "rad/s³", "max_wheel_power": "rad²/s³"}
"""The unit of each limit in the wheel's units."""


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


def wheel_scales(theta_f: float, t_f: float) -> dict[str, float]:
    """What one dimensionless unit of each limit is on the wheel of index angle ``theta_f`` (rad) and index
    time ``t_f`` (s): theta_f / t_f² rad/s² (A), theta_f / t_f³ rad/s³ (J), theta_f² / t_f³ rad²/s³ (A·V)."""
    return {"max_abs_A": theta_f / t_f**2, "max_abs_J": theta_f / t_f**3, "max_AV": theta_f**2 / t_f**3}


def wheel_peaks(peaks: dict, theta_f: float, t_f: float) -> dict:
    """The dimensionless ``drive_peaks`` on the wheel: rad/s² (A), rad/s³ (J), rad²/s³ (A·V)."""
    scale = wheel_scales(theta_f, t_f)
    scale.update(A_plus=scale["max_abs_A"], A_minus=scale["max_abs_A"])
    return {k: v * scale[k] for k, v in peaks.items() if k in scale}


def _check_limit(field: str, value) -> None:
    """ValueError naming ``drive.<field>`` unless ``value`` is None or a finite number > 0."""
    if value is not None and not (np.isfinite(value) and value > 0):
        raise ValueError(f"drive.{field}: got {value!r}, allowed: a number > 0")


@dataclass(frozen=True)
class DriveLimits:
    """Upper bounds on the peaks of ``drive_peaks`` (dimensionless; None: no limit)."""

    max_abs_A: float | None = None
    max_abs_J: float | None = None
    max_AV: float | None = None

    def __post_init__(self):
        for name in LIMITS:
            _check_limit(name, getattr(self, name))

    @classmethod
    def from_dict(cls, data: dict | None) -> DriveLimits:
        return cls(**(data or {}))

    @classmethod
    def from_config(cls, data: dict | None, theta_f: float, t_f: float) -> DriveLimits:
        """The limits of a config's ``drive`` section, each given dimensionless or in the wheel's units
        (``WHEEL_LIMITS``), the latter converted at index angle ``theta_f`` (rad) and index time ``t_f`` (s).
        ValueError naming the field for a limit not > 0, and naming both fields for a limit given both ways."""
        data = dict(data or {})
        scale = wheel_scales(theta_f, t_f)
        for name, wheel in WHEEL_LIMITS.items():
            if wheel not in data:
                continue
            if name in data:
                raise ValueError(
                    f"drive.{name} and drive.{wheel} are both given, allowed: one of them "
                    "(the same limit, dimensionless or in the wheel's units)"
                )
            value = data.pop(wheel)
            _check_limit(wheel, value)
            data[name] = value / scale[name]
        return cls(**data)

    def on_wheel(self, theta_f: float, t_f: float) -> dict:
        """The limits set, in the wheel's units at ``theta_f`` (rad) and ``t_f`` (s), keyed by their wheel
        fields (``WHEEL_LIMITS``, units ``WHEEL_UNITS``)."""
        scale = wheel_scales(theta_f, t_f)
        return {WHEEL_LIMITS[k]: v * scale[k] for k, v in self.as_dict().items()}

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
