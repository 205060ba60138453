"""Dimensionless cam curves S(T) carried as samples of S, V, A, J.

A curve lives on the uniform grid ``T = linspace(0, 1, n_points)``.  Its samples
are an array of shape ``(4, n_points)`` holding S, V = dS/dT, A = d2S/dT2 and
J = d3S/dT3.  Derivatives are carried exactly (from formulas or the product
rule of the genetic operators), never differenced.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

__all__ = [
    "DEFAULT_POINTS",
    "Curve",
    "CurveError",
    "CurveCheck",
    "grid",
    "check_curve",
    "read_curve_csv",
    "write_curve_csv",
]

DEFAULT_POINTS = 1025
"""Default number of grid points on T in [0, 1]: spacing 1/1024 puts the breakpoints
of the common universal cams (multiples of 1/16) on the grid."""

MIN_POINTS = 33
"""Fewest grid points the command line accepts: from 27 points on, H1 and H2 of every standard
curve are within 1e-3 rad of their values at DEFAULT_POINTS (both surrogate readings; 3 points
give H1 0.845 instead of 0.726 rad for the modified sine); 33 = 2**5 + 1 keeps the breakpoints
at multiples of 1/32 on the grid."""
MAX_POINTS = 2**20 + 1
"""Most grid points the command line accepts (spacing 2**-20; 32 MiB of samples)."""

END_TOLERANCE = 1e-6
"""Largest |S(0)|, |S(1) - 1|, |V| or |A| at an end still counted as exact."""


class CurveError(ValueError):
    """A curve (or the input it came from) is not a usable cam curve."""


def grid(n_points: int = DEFAULT_POINTS) -> np.ndarray:
    """Uniform grid on [0, 1] with ``n_points`` points, shape ``(n_points,)``."""
    if n_points < 3:
        raise CurveError(f"n_points must be >= 3, got {n_points}")
    return np.linspace(0.0, 1.0, n_points)


@dataclass(frozen=True)
class Curve:
    """A cam curve: ``samples[k]`` is S, V, A, J for k = 0..3 on ``grid(n)``."""

    samples: np.ndarray
    name: str = ""
    meta: dict = field(default_factory=dict, compare=False)

    def __post_init__(self):
        samples = np.asarray(self.samples, dtype=float)
        if samples.ndim != 2 or samples.shape[0] != 4 or samples.shape[1] < 3:
            raise CurveError(f"curve samples must have shape (4, n>=3), got {samples.shape}")
        object.__setattr__(self, "samples", samples)

    @classmethod
    def from_function(cls, fn, n_points: int = DEFAULT_POINTS, name: str = "", **meta) -> Curve:
        """Sample ``fn(T) -> (S, V, A, J)`` on the uniform grid."""
        T = grid(n_points)
        return cls(np.array([np.broadcast_to(np.asarray(c, float), T.shape) for c in fn(T)]), name, meta)

    @property
    def n_points(self) -> int:
        return self.samples.shape[1]

    @property
    def T(self) -> np.ndarray:
        return grid(self.n_points)

    S = property(lambda self: self.samples[0], doc="Displacement S(T), dimensionless.")
    V = property(lambda self: self.samples[1], doc="Velocity dS/dT.")
    A = property(lambda self: self.samples[2], doc="Acceleration d2S/dT2.")
    J = property(lambda self: self.samples[3], doc="Jerk d3S/dT3.")

    def maxima(self) -> dict[str, float]:
        """Characteristic values Vm = max|V|, Am = max A (peak acceleration), Am- = -min A (peak
        deceleration, as a magnitude), Jm = max|J| and AVm = max|A·V| (peak power)."""
        return {
            "Vm": float(np.max(np.abs(self.V))),
            "Am": float(np.max(self.A)),
            "Am-": float(-np.min(self.A)),
            "Jm": float(np.max(np.abs(self.J))),
            "AVm": float(np.max(np.abs(self.A * self.V))),
        }

    def check(self, tol: float = END_TOLERANCE) -> CurveCheck:
        return check_curve(self, tol)


@dataclass(frozen=True)
class CurveCheck:
    """What ``check_curve`` found.

    ``errors`` make the curve unusable (non-finite values, S or V wrong at an
    end); ``warnings`` are departures from dwell-rise-dwell (eq 4) that still
    give a usable motion (non-zero end acceleration).  ``min_V`` is the
    monotonicity measure of the constraint min V >= 0 (eq 24).
    """

    errors: tuple[str, ...]
    warnings: tuple[str, ...]
    min_V: float

    @property
    def ok(self) -> bool:
        return not self.errors

    @property
    def dwell_rise_dwell(self) -> bool:
        return not self.errors and not self.warnings


def check_curve(curve: Curve, tol: float = END_TOLERANCE) -> CurveCheck:
    """Check the end conditions of eq 4 and measure monotonicity; fixes nothing."""
    label = curve.name or "curve"
    if not np.all(np.isfinite(curve.samples)):
        bad = [q for q, row in zip("SVAJ", curve.samples) if not np.all(np.isfinite(row))]
        return CurveCheck((f"{label}: non-finite values in {', '.join(bad)}",), (), float("nan"))
    S, V, A = curve.S, curve.V, curve.A
    errors, warnings = [], []
    for what, value, target in (("S(0)", S[0], 0.0), ("S(1)", S[-1], 1.0), ("V(0)", V[0], 0.0), ("V(1)", V[-1], 0.0)):
        if abs(value - target) > tol:
            errors.append(f"{label}: {what} = {value:.6g}, must be {target:g} (within {tol:g})")
    for what, value in (("A(0)", A[0]), ("A(1)", A[-1])):
        if abs(value) > tol:
            warnings.append(f"{label}: {what} = {value:.6g}, not dwell-rise-dwell (eq 4 wants 0)")
    return CurveCheck(tuple(errors), tuple(warnings), float(np.min(V)))


CSV_COLUMNS = ("T", "S", "V", "A", "J")


def write_curve_csv(curve: Curve, path: str | Path) -> Path:
    """Write T, S, V, A, J columns with a header; full float precision."""
    path = Path(path)
    data = np.vstack([curve.T, curve.samples]).T
    header = ",".join(CSV_COLUMNS)
    tmp = path.with_name(path.name + ".tmp")
    np.savetxt(tmp, data, delimiter=",", header=header, comments="", fmt="%.17g")
    tmp.replace(path)
    return path


def read_curve_csv(path: str | Path, n_points: int = DEFAULT_POINTS) -> Curve:
    """Read a curve CSV (columns T, S and optionally V, A, J; header required).

    T must increase strictly from 0 to 1 (any spacing).  Each given column is
    resampled onto the uniform grid by an interpolating spline of degree 5; the
    missing derivatives are the exact derivatives of the spline of the highest
    given column, so a CSV with only T, S still yields accurate V, A, J.
    """
    from scipy.interpolate import make_interp_spline

    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise CurveError(f"{path}: cannot read ({exc.strerror or exc})") from exc
    except UnicodeDecodeError as exc:
        raise CurveError(f"{path}: not a text curve CSV (byte {exc.start} is not UTF-8)") from None
    if "\0" in text:
        raise CurveError(f"{path}: not a text curve CSV (it holds NUL bytes)")
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise CurveError(f"{path}: empty file")
    header = [h.strip() for h in lines[0].split(",")]
    if header[:2] != ["T", "S"] or any(h not in CSV_COLUMNS for h in header) or len(set(header)) != len(header):
        raise CurveError(f"{path}: header must be T,S followed by any of V,A,J; got {','.join(header)[:60]!r}")
    rows = [ln.split(",") for ln in lines[1:]]
    for k, row in enumerate(rows):
        if len(row) != len(header):
            raise CurveError(f"{path}: data row {k + 1} has {len(row)} values, the header {len(header)}")
    try:
        data = np.array([[float(v) for v in row] for row in rows]).reshape(len(rows), len(header))
    except ValueError as exc:
        raise CurveError(f"{path}: non-numeric value ({exc})") from exc
    if data.shape[0] < 6:
        raise CurveError(f"{path}: need at least 6 rows of {len(header)} values each, got {data.shape[0]}")
    if not np.all(np.isfinite(data)):
        row = int(np.argwhere(~np.isfinite(data))[0, 0]) + 2
        raise CurveError(f"{path}: non-finite value (NaN or inf) on line {row}")
    cols = dict(zip(header, data.T))
    T = cols["T"]
    if np.any(np.diff(T) <= 0) or abs(T[0]) > 1e-12 or abs(T[-1] - 1) > 1e-12:
        raise CurveError(f"{path}: column T must increase strictly from 0 to 1")
    Tg = grid(n_points)
    given = [q for q in "SVAJ" if q in cols]
    if given != list("SVAJ")[: len(given)]:
        raise CurveError(f"{path}: derivative columns must be given in order without gaps (S, V, A, J)")
    out = np.empty((4, n_points))
    # Interpolate every given column; derive the missing ones from the highest given.
    top = len(given) - 1
    for k, q in enumerate(given):
        out[k] = make_interp_spline(T, cols[q], k=5)(Tg)
    spline = make_interp_spline(T, cols[given[top]], k=5)
    for k in range(top + 1, 4):
        out[k] = spline.derivative(k - top)(Tg)
    return Curve(out, name=path.stem, meta={"source": str(path)})
