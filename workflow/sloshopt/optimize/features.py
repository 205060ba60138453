"""Low-dimensional features of a curve's motion, the inputs of the learning model.

Each feature is a cheap physical estimate of how much the curve makes the
liquid slosh in the study's bottle and machine (natural logs, so that ratios
become differences):

``linear_H1``, ``linear_H2``
    H1, H2 of the bottle's linear modal response (``modal.linear_levels``): the
    cylinder of the bottle's radius at the rest level, as deep as the liquid.
``pendulum_H1``, ``pendulum_H2``
    the dual pendulum (``pendulum.simulate``, physical reading) tuned to the
    cylinder's first mode: l = g / omega_1^2, c/m = 2 zeta omega_1.  Its tan
    nonlinearity sees large amplitudes that the linear model does not.
``fitted_pendulum_H1``, ``fitted_pendulum_H2``
    the same pendulum at the first mode fitted to the study's results
    (``frequency_scale`` x the cylinder's, ``frequency_fit``; equal to the
    previous two before a fit).  Added to the cylinder's features, not in their
    place: the model's per-feature length scales weigh them (replacing them
    cost the H2 model in the first screened generation, docs/method.md).
``peak_acceleration``
    the largest lateral acceleration of the bottle, |(R theta'', R theta'^2)|, m/s^2.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from ..physics.modal import CylinderModel, cylinder_modes, linear_levels
from ..physics.motion import MotionParams, bottle_accelerations, wheel_kinematics
from ..physics.pendulum import PendulumParams, simulate

__all__ = ["FEATURE_NAMES", "FeatureSettings", "feature_pendulum", "curve_features"]

FEATURE_NAMES = (
    "linear_H1",
    "linear_H2",
    "pendulum_H1",
    "pendulum_H2",
    "fitted_pendulum_H1",
    "fitted_pendulum_H2",
    "peak_acceleration",
)
_TINY = 1e-12  # floor under every feature before the log (a level of 1e-12 m is no slosh)


@dataclass(frozen=True)
class FeatureSettings:
    """What the features need: the machine, the bottle's liquid (m) and the residual window start t_r (s)."""

    motion: MotionParams
    radius: float  # m, bottle radius at the rest level
    depth: float  # m, liquid depth below the rest level
    t_r: float  # s
    zeta: float = 0.02  # damping ratio of the modes
    g: float = 9.81  # m/s^2
    frequency_scale: float = 1.0  # fitted first mode over the cylinder's (``frequency_fit``)

    def as_dict(self) -> dict:
        """Plain data; ``from_dict`` gives the settings back."""
        return {**asdict(self), "motion": self.motion.as_dict()}

    @classmethod
    def from_dict(cls, data: dict) -> FeatureSettings:
        return cls(**{**data, "motion": MotionParams(**data["motion"])})

    @property
    def cylinder_mode_hz(self) -> float:
        """The cylinder's first mode, Hz."""
        return float(cylinder_modes(self.radius, self.depth, self.g, 1).frequency[0])

    @property
    def first_mode_hz(self) -> float:
        """The fitted first mode (the cylinder's before a fit), Hz."""
        return self.frequency_scale * self.cylinder_mode_hz


def feature_pendulum(fs: FeatureSettings, frequency_hz: float | None = None) -> PendulumParams:
    """The pendulum of the features: l = g / omega_1^2 and c/m = 2 zeta omega_1 at ``frequency_hz``
    (default ``fs.first_mode_hz``)."""
    omega1 = 2.0 * np.pi * (fs.first_mode_hz if frequency_hz is None else frequency_hz)
    return PendulumParams(l=fs.g / omega1**2, g=fs.g, c_m=2.0 * fs.zeta * omega1, reading="physical")


def curve_features(samples: np.ndarray, fs: FeatureSettings) -> np.ndarray:
    """Features (B, len(FEATURE_NAMES)) of curves ``samples`` (B, 4, n), natural logs of the quantities.

    A row is NaN where the pendulum left its finite range (such a curve is not predicted).
    """
    samples = np.asarray(samples, float)
    lin = linear_levels(samples, fs.motion, CylinderModel(fs.radius, fs.depth, fs.zeta, fs.g), fs.t_r)
    pend = simulate(samples, fs.motion, feature_pendulum(fs, fs.cylinder_mode_hz), fs.t_r)
    fitted = pend if fs.frequency_scale == 1.0 else simulate(samples, fs.motion, feature_pendulum(fs), fs.t_r)
    kin = wheel_kinematics(samples, fs.motion, fs.motion.t_f + 5 * fs.motion.tau, 600)
    a_t, a_c = bottle_accelerations(kin, fs.motion.R_w)
    peak = np.hypot(a_t, a_c).max(axis=1)
    raw = np.column_stack([lin.H1, lin.H2, pend.H[:, 0], pend.H[:, 1], fitted.H[:, 0], fitted.H[:, 1], peak])
    return np.where(np.isfinite(raw).all(axis=1, keepdims=True), np.log(np.maximum(raw, _TINY)), np.nan)
