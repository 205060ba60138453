"""sloshopt: CFD-in-the-loop optimization of motion curves for bottling machines."""

from .curves.curve import (
    DEFAULT_POINTS,
    Curve,
    CurveCheck,
    CurveError,
    check_curve,
    grid,
    read_curve_csv,
    write_curve_csv,
)
from .curves.universal import universal_curve

__all__ = [
    "DEFAULT_POINTS",
    "Curve",
    "CurveCheck",
    "CurveError",
    "check_curve",
    "grid",
    "read_curve_csv",
    "universal_curve",
    "write_curve_csv",
]
__version__ = "0.1.0"
