"""The physics a curve drives: the wheel and bottle kinematics, and models of the slosh.

``motion`` (wheel angle and the bottle's accelerations from a curve), ``pendulum`` (the
dual-pendulum surrogate), ``modal`` (linear sloshing modes of an upright cylinder),
``spectra`` (measured and analytic sloshing frequencies).
"""

from .modal import CylinderModel, Modes, cylinder_modes, linear_levels
from .motion import MotionParams, bottle_accelerations, wheel_kinematics
from .pendulum import PendulumParams, simulate

__all__ = [
    "CylinderModel",
    "Modes",
    "MotionParams",
    "PendulumParams",
    "bottle_accelerations",
    "cylinder_modes",
    "linear_levels",
    "simulate",
    "wheel_kinematics",
]
