"""Turning a curve SPEC from the command line or a config into a Curve.

A SPEC is a standard curve name (``modified-sine``), a universal cam vector
(``universal:T1,T2,T3,T4,T5,T6``) or the path of a curve CSV.
"""

from __future__ import annotations

from pathlib import Path

from .curve import DEFAULT_POINTS, Curve, CurveError, read_curve_csv
from .standard import STANDARD_CURVES, standard_curve
from .universal import universal_curve

__all__ = ["resolve_spec"]

UNIVERSAL_PREFIX = "universal:"


def resolve_spec(spec: str, n_points: int = DEFAULT_POINTS) -> Curve:
    """The curve a SPEC names; raises CurveError saying what is wrong."""
    if spec.startswith(UNIVERSAL_PREFIX):
        body = spec[len(UNIVERSAL_PREFIX) :]
        try:
            values = [float(v) for v in body.split(",")]
        except ValueError:
            raise CurveError(
                f"malformed universal vector {body!r}: expected 6 comma-separated numbers T1..T6"
            ) from None
        return universal_curve(values, n_points)
    if spec in STANDARD_CURVES:
        return standard_curve(spec, n_points)
    path = Path(spec)
    if path.suffix.lower() == ".csv" or path.exists():
        if not path.is_file():
            raise CurveError(f"{spec}: no such curve file")
        return read_curve_csv(path, n_points)
    return standard_curve(spec, n_points)  # raises, listing the known names
