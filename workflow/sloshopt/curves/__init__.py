"""Cam curves: samples of S, V, A, J on a uniform T grid, the universal cam, the standard curves.

``curve`` (the Curve, CSV I/O, checks), ``universal`` (the six-breakpoint universal cam),
``standard`` (the 16 standard curves of the paper's Table I), ``specs`` (a curve named on
the command line or in a config: a standard name, ``universal:T1,...,T6`` or a CSV path).
"""

from .curve import DEFAULT_POINTS, Curve, CurveCheck, CurveError, check_curve, grid, read_curve_csv, write_curve_csv
from .specs import resolve_spec
from .standard import STANDARD_CURVES, standard_curve, standard_curves
from .universal import UNIVERSAL_PRESETS, universal_curve

__all__ = [
    "DEFAULT_POINTS",
    "STANDARD_CURVES",
    "UNIVERSAL_PRESETS",
    "Curve",
    "CurveCheck",
    "CurveError",
    "check_curve",
    "grid",
    "read_curve_csv",
    "resolve_spec",
    "standard_curve",
    "standard_curves",
    "universal_curve",
    "write_curve_csv",
]
