"""A curve as the machine runs it: the motion over one cycle and a cam table.

The *motion table* samples one cycle 0 <= t <= t_c at the controller's rate:
time, the reference wheel angle theta_ref(t) of eq 20 (what the drive is
commanded; the wheel follows it through the lag of eq 19, which the export
does not apply), its velocity and its acceleration.  The *cam table* is the
same reference against the master position 0..360 deg of the cycle
(master = 360 t / t_c).  Both are plain CSV (one header row whose names carry
the units, preceded by ``#`` comment lines saying what each column is, unless
``comments=False``) or one JSON document holding both.

Values are those of the curve as optimized: between the curve's grid points
the reference is the quintic Hermite interpolation the evaluators use
(``sloshopt.motion``); the row at t = t_f holds the end of the move (its left
limit: a curve whose end acceleration is not 0 shows it there), rows after it
the dwell at theta_f.

``read_export`` turns a motion or cam table back into a Curve:
S = theta_ref / theta_f over T = t / t_f in [0, 1], resampled on the curve
grid by ``sloshopt.curves.read_curve_csv``.
"""

from __future__ import annotations

import json
import math
import re
import tempfile
from pathlib import Path

import numpy as np
import yaml

from ..curves.curve import DEFAULT_POINTS, Curve, CurveError, read_curve_csv
from ..physics.motion import MotionParams, reference_motion
from .config import validate_config

__all__ = [
    "UNITS",
    "TABLES",
    "cycle_samples",
    "motion_table",
    "cam_table",
    "format_csv",
    "format_json",
    "write_export",
    "read_export",
    "motion_from_config",
]

UNITS = ("deg", "rad")
TABLES = ("motion", "cam")
FORMAT_TAG = "sloshopt-export/1"
_SAMPLE_TOL = 1e-6
MIN_RATE = 2.0
"""Hz: the slowest sample rate the command line accepts."""
MAX_RATE = 1e5
"""Hz: the fastest sample rate (100 kHz, beyond any servo controller: 150 001 rows for t_c = 1.5 s)."""


def motion_from_config(config_path=None) -> tuple[MotionParams, dict]:
    """Machine parameters of a study config file (defaults of the schema when None), and the full config."""
    raw = {}
    if config_path is not None:
        path = Path(config_path)
        try:
            raw = yaml.safe_load(path.read_text()) or {}
        except OSError as exc:
            raise CurveError(f"{path}: cannot read config ({exc.strerror or exc})") from exc
        except UnicodeDecodeError as exc:
            raise CurveError(f"{path}: not a text config file (byte {exc.start} is not UTF-8)") from None
        except yaml.YAMLError as exc:
            raise CurveError(f"{path}: not valid YAML ({str(exc).splitlines()[0]})") from exc
    c = validate_config(raw)
    return MotionParams(R_w=c["R_w"], theta_f=c["theta_f"], t_f=c["t_f"], t_c=c["t_c"], tau=c["tau"]), c


def cycle_samples(rate: float, t_c: float) -> int:
    """Number of samples of one cycle, rate * t_c + 1; the cycle must be a whole number of periods."""
    if not (math.isfinite(rate) and 0 < rate <= MAX_RATE):
        raise CurveError(f"sample rate must be in (0, {MAX_RATE:g}] Hz, got {rate!r}")
    periods = rate * t_c
    if abs(periods - round(periods)) > _SAMPLE_TOL * max(1.0, periods) or round(periods) < 2:
        raise CurveError(
            f"rate {rate:g} Hz gives {periods:.6g} sample periods per cycle of t_c = {t_c:g} s; "
            f"choose a rate with rate * t_c a whole number >= 2"
        )
    return int(round(periods)) + 1


def _scale(units: str) -> float:
    if units not in UNITS:
        raise CurveError(f"units must be one of {', '.join(UNITS)}, got {units!r}")
    return 180.0 / math.pi if units == "deg" else 1.0


def motion_table(curve: Curve, motion: MotionParams, rate: float, units: str = "deg") -> dict:
    """theta_ref, its velocity and acceleration over one cycle at ``rate`` Hz.

    Returns a dict of arrays of shape ``(rate * t_c + 1,)``: ``time_s``,
    ``theta_ref_<u>``, ``velocity_<u>_per_s``, ``acceleration_<u>_per_s2``
    (u = ``units``), in that order.
    """
    k = _scale(units)
    n = cycle_samples(rate, motion.t_c)
    t = np.arange(n) / rate
    samples = np.ascontiguousarray(curve.samples, dtype=float)
    out = np.empty((3, n))
    end = (
        motion.theta_f * samples[0, -1],
        motion.theta_f / motion.t_f * samples[1, -1],
        motion.theta_f / motion.t_f**2 * samples[2, -1],
    )
    for i, ti in enumerate(t):
        if abs(ti - motion.t_f) <= 1e-9 * max(1.0, motion.t_f):
            out[:, i] = end  # the end of the move, its left limit
        elif ti < motion.t_f:
            out[:, i] = reference_motion(samples, float(ti), motion.theta_f, motion.t_f)
        else:
            out[:, i] = (motion.theta_f, 0.0, 0.0)
    return {
        "time_s": t,
        f"theta_ref_{units}": k * out[0],
        f"velocity_{units}_per_s": k * out[1],
        f"acceleration_{units}_per_s2": k * out[2],
    }


def cam_table(curve: Curve, motion: MotionParams, rate: float, units: str = "deg") -> dict:
    """The wheel's reference angle against the master position 0..360 deg of the cycle.

    Same samples as ``motion_table``: master_deg = 360 t / t_c.
    """
    m = motion_table(curve, motion, rate, units)
    return {"master_deg": 360.0 * m["time_s"] / motion.t_c, f"theta_ref_{units}": m[f"theta_ref_{units}"]}


def _descriptions(units: str, motion: MotionParams) -> dict:
    u = units
    return {
        "time_s": "time from the start of the cycle, s (move 0 <= t <= t_f, then dwell)",
        f"theta_ref_{u}": f"reference wheel angle theta_ref(t) = theta_f S(t / t_f) (eq 20, before the drive lag), {u}",
        f"velocity_{u}_per_s": f"d theta_ref / dt, {u}/s",
        f"acceleration_{u}_per_s2": f"d2 theta_ref / dt2, {u}/s^2 (row t = t_f: end of the move)",
        "master_deg": f"master (virtual axis) position over one cycle, deg: 360 t / t_c, t_c = {motion.t_c:g} s",
    }


def _meta_line(curve: Curve, motion: MotionParams, rate: float, units: str, kind: str, n: int) -> str:
    return (
        f"sloshopt {kind} table: curve {curve.name or 'unnamed'}; theta_f = {motion.theta_f!r} rad, "
        f"t_f = {motion.t_f!r} s, t_c = {motion.t_c!r} s; rate = {rate!r} Hz, {n} samples; units {units}"
    )


def format_csv(
    curve: Curve, motion: MotionParams, rate: float, units: str = "deg", table: str = "motion", comments: bool = True
) -> str:
    """The motion or cam table as CSV text."""
    if table not in TABLES:
        raise CurveError(f"table must be one of {', '.join(TABLES)}, got {table!r}")
    data = motion_table(curve, motion, rate, units) if table == "motion" else cam_table(curve, motion, rate, units)
    names = list(data)
    n = len(data[names[0]])
    lines = []
    if comments:
        lines.append("# " + _meta_line(curve, motion, rate, units, table, n))
        desc = _descriptions(units, motion)
        lines += [f"# {name}: {desc[name]}" for name in names]
    lines.append(",".join(names))
    cols = np.column_stack([data[k] for k in names])
    lines += [",".join(f"{v:.12g}" for v in row) for row in cols]
    return "\n".join(lines) + "\n"


def format_json(curve: Curve, motion: MotionParams, rate: float, units: str = "deg") -> str:
    """Both tables and what they are as one JSON document."""
    m = motion_table(curve, motion, rate, units)
    c = cam_table(curve, motion, rate, units)
    desc = _descriptions(units, motion)
    doc = {
        "format": FORMAT_TAG,
        "curve": curve.name,
        "units": units,
        "rate_hz": rate,
        "samples": len(m["time_s"]),
        "theta_f_rad": motion.theta_f,
        "t_f_s": motion.t_f,
        "t_c_s": motion.t_c,
        "note": f"theta_ref is the reference of eq 20; the drive lag (eq 19, tau = {motion.tau:g} s) is not applied",
        "columns": {k: desc[k] for k in [*m, *c] if k in desc},
        "motion": {k: [float(f"{v:.12g}") for v in a] for k, a in m.items()},
        "cam": {k: [float(f"{v:.12g}") for v in a] for k, a in c.items()},
    }
    return json.dumps(doc, indent=1) + "\n"


def write_export(
    curve: Curve,
    motion: MotionParams,
    path,
    fmt: str = "csv",
    rate: float = 1000.0,
    units: str = "deg",
    table: str = "motion",
    comments: bool = True,
) -> Path:
    """Write ``format_csv`` or ``format_json`` to ``path``."""
    text = (
        format_json(curve, motion, rate, units)
        if fmt == "json"
        else format_csv(curve, motion, rate, units, table, comments)
    )
    path = Path(path)
    path.write_text(text)
    return path


# -- reading back --------------------------------------------------------------------

_META = re.compile(r"theta_f = ([-+0-9.eE]+) rad, t_f = ([-+0-9.eE]+) s, t_c = ([-+0-9.eE]+) s")
_COLUMN = re.compile(r"^(theta_ref|velocity|acceleration)_(deg|rad)(_per_s2?)?$")


def _read_table(path: Path):
    """(columns dict, theta_f, t_f, t_c or None each) of an exported CSV or JSON file."""
    try:
        text = path.read_text()
    except OSError as exc:
        raise CurveError(f"{path}: cannot read ({exc.strerror or exc})") from exc
    if text.lstrip().startswith("{"):
        doc = json.loads(text)
        if doc.get("format") != FORMAT_TAG:
            raise CurveError(f"{path}: not a sloshopt export (format {doc.get('format')!r})")
        cols = {k: np.asarray(v, float) for k, v in doc["motion"].items()}
        return cols, doc["theta_f_rad"], doc["t_f_s"], doc["t_c_s"]
    theta_f = t_f = t_c = None
    rows = []
    header = None
    for line in text.splitlines():
        if not line.strip():
            continue
        if line.startswith("#"):
            m = _META.search(line)
            if m:
                theta_f, t_f, t_c = (float(g) for g in m.groups())
            continue
        if header is None:
            header = [h.strip() for h in line.split(",")]
            continue
        try:
            rows.append([float(v) for v in line.split(",")])
        except ValueError as exc:
            raise CurveError(f"{path}: non-numeric value ({exc})") from exc
    if header is None or not rows:
        raise CurveError(f"{path}: no table")
    data = np.array(rows)
    if data.shape[1] != len(header):
        raise CurveError(f"{path}: rows of {data.shape[1]} values under a header of {len(header)} names")
    return dict(zip(header, data.T)), theta_f, t_f, t_c


def read_export(path, n_points: int = DEFAULT_POINTS, motion: MotionParams | None = None) -> Curve:
    """The curve of an exported motion or cam table (CSV or JSON).

    theta_f, t_f, t_c come from the file's comment line (or JSON fields); a
    file without them (``comments=False``) needs ``motion``.  The move's rows
    give T = t / t_f, S = theta_ref / theta_f and, from a motion table,
    V = velocity t_f / theta_f and A = acceleration t_f^2 / theta_f; these are
    resampled onto ``n_points`` by ``read_curve_csv`` (degree-5 splines; the
    missing derivatives from the spline of the highest given column).
    """
    path = Path(path)
    cols, theta_f, t_f, t_c = _read_table(path)
    if None in (theta_f, t_f, t_c):
        if motion is None:
            raise CurveError(f"{path}: no theta_f, t_f, t_c in the file; give the machine parameters (motion=...)")
        theta_f, t_f, t_c = motion.theta_f, motion.t_f, motion.t_c
    angle = [k for k in cols if _COLUMN.match(k) and k.startswith("theta_ref_")]
    if not angle:
        raise CurveError(f"{path}: no theta_ref_deg or theta_ref_rad column")
    units = _COLUMN.match(angle[0]).group(2)
    k = _scale(units)
    if "time_s" in cols:
        t = cols["time_s"]
    elif "master_deg" in cols:
        t = cols["master_deg"] / 360.0 * t_c
    else:
        raise CurveError(f"{path}: needs a time_s or master_deg column")
    move = t <= t_f * (1 + 1e-9)
    T = t[move] / t_f
    S = cols[angle[0]][move] / k / theta_f
    given = {"T": T, "S": S}
    vel, acc = f"velocity_{units}_per_s", f"acceleration_{units}_per_s2"
    at_end = abs(T[-1] - 1.0) <= 1e-9
    if vel in cols:
        given["V"] = cols[vel][move] / k * t_f / theta_f
        if acc in cols and at_end:  # the end row is the move's left limit, so A is known up to T = 1
            given["A"] = cols[acc][move] / k * t_f**2 / theta_f
    if at_end:
        T[-1] = 1.0
    else:  # the move ends between two samples: close it with S = 1, V = 0 (A unknown there)
        given.pop("A", None)
        given = {q: np.append(v, {"T": 1.0, "S": 1.0, "V": 0.0}[q]) for q, v in given.items()}
    with tempfile.TemporaryDirectory() as tmp:
        csv_path = Path(tmp) / f"{path.stem}.csv"
        names = list(given)
        np.savetxt(
            csv_path,
            np.column_stack([given[q] for q in names]),
            delimiter=",",
            header=",".join(names),
            comments="",
            fmt="%.17g",
        )
        curve = read_curve_csv(csv_path, n_points)
    return Curve(curve.samples, name=path.stem, meta={"source": str(path), "units": units})
