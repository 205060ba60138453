"""h_max(t) from the volume fraction: the highest liquid level, as rise above rest.

The level of a column of cells standing on a face of the bottom patch is
z_bottom + sum(alpha dz) (the paper's h(X, Y, t), the same for every Z of the
column).  A column's level stands for the surface at its centre, half a cell
from the wall in the wall columns, where a crest is highest: at each wall face
of the column grid the level is extrapolated linearly from the wall column and
its neighbour on the opposite side (``wall_extrapolation``, exact for a plane,
at most the wall column's top).  h_max(t) is the maximum over the columns and
the wall faces, minus the rest level, in metres.  Two independent ways to get it:

* ``monitor_series``: function objects during the run (``columnAverage`` of
  alpha over the columns of the bottom patch, a ``volFieldValue`` max of that
  average over each group of equal-length columns, and ``probes`` of it in the
  wall columns and their neighbours, every time step).  level = mean alpha x
  column length; cheap, every step.
* ``field_series``: pyvista's ``OpenFOAMReader`` over the written time
  directories, integrating alpha over each column of cell centres.  Needs the
  fields written (``write_interval``); used to cross-check the monitor.

On the same times the two agree to round-off of the written fields (both sum
the same cell values): ``AGREEMENT_TOL`` is the bound the tests hold them to.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .case import CaseSpec, read_case_spec

__all__ = [
    "LevelSeries",
    "MonitorMissing",
    "monitor_series",
    "field_series",
    "column_levels",
    "resample",
    "objectives",
    "wall_extrapolation",
    "wall_face_levels",
    "same_times",
    "AGREEMENT_TOL",
    "SAMPLE_INTERVAL",
    "TIME_RTOL",
]

AGREEMENT_TOL = 1e-5
"""m: largest |difference| allowed between the two methods at common times (the
fields are written with 8 significant digits, so they agree to ~1e-8 m)."""

SAMPLE_INTERVAL = 0.005
"""s: spacing of the fixed time grid the series is reported on (<= 10 ms)."""


class MonitorMissing(RuntimeError):
    """An expected function-object output file is missing or empty."""


@dataclass(frozen=True)
class LevelSeries:
    """h_max(t) (m, rise above rest) at times ``t`` (s); ``extra`` holds side series."""

    t: np.ndarray
    h: np.ndarray
    extra: dict

    def __post_init__(self):
        if self.t.shape != self.h.shape:
            raise ValueError("t and h must have the same shape")


def _read_dat(path: Path, complete_lines: bool = False) -> np.ndarray:
    """The rows of a function object's .dat file; ``complete_lines``: leave out a last line without
    its newline (a file the running solver is writing)."""
    if not path.is_file():
        raise MonitorMissing(f"monitor output {path} does not exist (function object not run or unknown)")
    text = path.read_text()
    if complete_lines:
        text = text[: text.rfind("\n") + 1]
    rows = []
    for line in text.splitlines():
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        try:
            rows.append([float(v) for v in line.split()])
        except ValueError:
            continue
    if not rows:
        raise MonitorMissing(f"monitor output {path} has no data rows")
    arr = np.array(rows)
    # A restarted function object may repeat times: keep the last value of each time.
    _, idx = np.unique(arr[::-1, 0], return_index=True)
    return arr[::-1][idx]


def _dat(case_dir: Path, name: str, file: str) -> Path:
    base = case_dir / "postProcessing" / name
    paths = sorted(base.glob(f"*/{file}"), key=lambda p: float(p.parent.name))
    if not paths:
        raise MonitorMissing(
            f"monitor output {base}/<time>/{file} does not exist (function object not run or unknown to this OpenFOAM)"
        )
    return paths[0] if len(paths) == 1 else paths[-1]


def wall_extrapolation(level_wall, level_opposite, top_wall):
    """Level at a wall face (m above the cut): linear from the wall column's level and that of
    its neighbour on the opposite side, one cell apart (the face is half a cell beyond the
    wall column's centre: exact for a plane), and at most the wall column's top (the wall
    there ends at that height).  Arrays of equal shapes, or broadcasting."""
    return np.minimum(1.5 * np.asarray(level_wall) - 0.5 * np.asarray(level_opposite), top_wall)


TIME_RTOL = 1e-7
"""Relative difference up to which two monitors' times are the same time step: each function object
writes the time at its own precision (probes keep 8 significant digits when the solver raises its
``timePrecision`` to 9 to tell a last, shortened step's name apart)."""


def same_times(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether two monitors' time columns (s, same length) name the same time steps (``TIME_RTOL``)."""
    return bool(np.all(np.abs(np.asarray(a) - np.asarray(b)) <= TIME_RTOL * np.maximum(np.abs(b), 1.0)))


def _column_centres(flat: np.ndarray, spec: CaseSpec) -> tuple[np.ndarray, np.ndarray]:
    """x, y (m) of the centres of the columns with flat indices ``flat`` (j nx + i) on the box grid."""
    R, dx, nx = spec.geometry["body_radius"], spec.dx, spec.n[0]
    return -R + (flat % nx + 0.5) * dx, -R + (flat // nx + 0.5) * dx


def _wall_faces(level: np.ndarray, spec: CaseSpec) -> np.ndarray:
    """Rise above rest (m) at each wall face, (..., faces), from the levels ``level`` (..., k) of the
    ``spec.wall_columns`` (m above the cut, in their order)."""
    cells = np.array([n for _, n in spec.wall_columns], dtype=float)
    pairs = np.array(spec.wall_pairs, dtype=int).reshape(-1, 2)
    wall = wall_extrapolation(level[..., pairs[:, 0]], level[..., pairs[:, 1]], cells[pairs[:, 0]] * spec.dx)
    return wall - spec.geometry["rest_level"]


def _wall_rise(level: np.ndarray, spec: CaseSpec) -> np.ndarray:
    """Rise above rest (m) at the highest wall face, from the wall columns' levels ``level`` (..., k); shape (...)."""
    return _wall_faces(level, spec).max(axis=-1)


def wall_face_levels(
    case_dir: str | Path, spec: CaseSpec | None = None, running: bool = False
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The rise at every wall face of the column grid at every time step, from the ``wallColumns`` probes.

    Returns ``t`` (m,) s, ``xy`` (faces, 2) m, the centre of each face in the horizontal plane,
    and ``rise`` (m, faces) m above the rest level (the extrapolation of ``wall_extrapolation``).
    ``running``: the solver may still be writing (a last line without its newline is left out).
    Raises MonitorMissing if the probes' output is missing.
    """
    case_dir = Path(case_dir)
    spec = spec or read_case_spec(case_dir)
    probes = _read_dat(_dat(case_dir, "wallColumns", spec.column_average_field), running)
    cells = np.array([n for _, n in spec.wall_columns], dtype=float)
    centres = np.column_stack(_column_centres(np.array([c for c, _ in spec.wall_columns]), spec))
    pairs = np.array(spec.wall_pairs, dtype=int).reshape(-1, 2)
    xy = 1.5 * centres[pairs[:, 0]] - 0.5 * centres[pairs[:, 1]]  # half a cell beyond the wall column's centre
    return probes[:, 0], xy, _wall_faces(probes[:, 1:] * cells * spec.dx, spec)


def monitor_series(case_dir: str | Path, spec: CaseSpec | None = None, running: bool = False) -> LevelSeries:
    """h_max at every time step from the run's function objects.

    Parameters
    ----------
    case_dir : a case written by ``case.write_case`` and run.
    spec : its CaseSpec (default: read from ``sloshopt-case.json``).
    running : the solver may still be writing, or was stopped while it wrote: a last line
        without its newline is left out and every monitor is cut to the times all of them have.

    Returns
    -------
    LevelSeries: ``t`` (m,) s, ``h`` (m,) m rise above rest; ``extra``:
    ``liquid_volume`` (m,) m^3, ``top_alpha`` (m,) max alpha on the mouth patch,
    ``group_levels`` (k, m) m, the rise per group of equal-length columns,
    ``wall_level`` (m,) m, the rise at the highest wall face.

    Raises
    ------
    MonitorMissing if a group or wall monitor's output is missing or empty, or their times differ.
    """
    case_dir = Path(case_dir)
    spec = spec or read_case_spec(case_dir)
    rest = spec.geometry["rest_level"]
    groups = [_read_dat(_dat(case_dir, f"group{i}", "volFieldValue.dat"), running) for i in range(len(spec.groups))]
    t_probes, _, rise = wall_face_levels(case_dir, spec, running)
    if running:
        n = min(min(len(g) for g in groups), len(t_probes))
        groups, t_probes, rise = [g[:n] for g in groups], t_probes[:n], rise[:n]
    t = groups[0][:, 0]
    for i, g in enumerate(groups[1:], start=1):
        if g.shape != groups[0].shape or not same_times(g[:, 0], t):
            raise MonitorMissing(f"monitor group{i} has different times from group0")
    if t_probes.size != t.size or not same_times(t_probes, t):
        raise MonitorMissing("monitor wallColumns has different times from group0")
    levels = np.array([g[:, 1] * n * spec.dx for g, (n, _) in zip(groups, spec.groups)]) - rest
    wall = rise.max(axis=1)
    extra = {"group_levels": levels, "wall_level": wall}
    for name, kind, key in (
        ("liquidVolume", "volFieldValue.dat", "liquid_volume"),
        ("topContact", "surfaceFieldValue.dat", "top_alpha"),
    ):
        try:
            arr = _read_dat(_dat(case_dir, name, kind), running)
            extra[key] = np.interp(t, arr[:, 0], arr[:, 1])
        except MonitorMissing as exc:
            warnings.warn(str(exc), stacklevel=2)
    return LevelSeries(t, np.maximum(levels.max(axis=0), wall), extra)


def _time_dirs(case_dir: Path) -> list[tuple[float, Path]]:
    out = []
    for p in case_dir.iterdir():
        try:
            value = float(p.name)
        except ValueError:
            continue
        if p.is_dir() and (p / "alpha.water").is_file():
            out.append((value, p))
    return sorted(out)


def _open_fields(case_dir: Path):
    """A pyvista reader of the internal mesh and the written times (s), ascending."""
    import pyvista as pv

    foam = case_dir / "case.foam"
    if not foam.exists():
        foam.touch()
    reader = pv.OpenFOAMReader(str(foam))
    reader.disable_all_patch_arrays()
    reader.enable_patch_array("internalMesh")
    reader.cell_to_point_creation = False
    times = [float(v) for v in reader.time_values]
    if not times:
        raise MonitorMissing(f"no written time directories in {case_dir}")
    return reader, times


def _column_of_cells(reader, times, spec: CaseSpec) -> np.ndarray:
    """Column index (j nx + i) of every cell, from the first written time: a moving-mesh
    case keeps its cell order but not its coordinates."""
    reader.set_active_time_value(times[0])
    c = reader.read()["internalMesh"].cell_centers().points
    R, dx = spec.geometry["body_radius"], spec.dx
    i = np.floor((c[:, 0] + R) / dx).astype(int)
    j = np.floor((c[:, 1] + R) / dx).astype(int)
    return j * spec.n[0] + i


def _alpha(reader, time: float, case_dir: Path) -> np.ndarray:
    reader.set_active_time_value(time)
    mesh = reader.read()["internalMesh"]
    if "alpha.water" not in mesh.cell_data:
        raise MonitorMissing(f"alpha.water not written at t = {time:g} in {case_dir}")
    return np.asarray(mesh.cell_data["alpha.water"], float)


def field_series(case_dir: str | Path, spec: CaseSpec | None = None) -> LevelSeries:
    """h_max at every written time from the alpha fields (pyvista OpenFOAMReader).

    ``extra``: ``liquid_volume`` (m^3), ``column_level`` (m, the highest column's rise) and
    ``wall_level`` (m, the rise at the highest wall face) from the same fields.
    """
    case_dir = Path(case_dir)
    spec = spec or read_case_spec(case_dir)
    reader, times = _open_fields(case_dir)
    col = _column_of_cells(reader, times, spec)
    n_columns, dx, rest = spec.n[0] * spec.n[1], spec.dx, spec.geometry["rest_level"]
    probed = [c for c, _ in spec.wall_columns]
    column, wall, vol = [], [], []
    for tv in times:
        alpha = _alpha(reader, tv, case_dir)
        level = np.bincount(col, weights=alpha, minlength=n_columns) * dx
        column.append(level.max() - rest)
        wall.append(float(_wall_rise(level[probed], spec)))
        vol.append(alpha.sum() * dx**3)
    column, wall = np.array(column), np.array(wall)
    return LevelSeries(
        np.array(times),
        np.maximum(column, wall),
        {"liquid_volume": np.array(vol), "column_level": column, "wall_level": wall},
    )


def resample(series: LevelSeries, t_end: float, interval: float = SAMPLE_INTERVAL) -> tuple[np.ndarray, np.ndarray]:
    """h_max on the fixed grid 0, interval, ..., t_end (linear between the steps).

    Each grid value is the max of the interpolated value and any step that falls
    within half an interval of it, so peaks between grid points are not lost.
    """
    if not 0 < interval <= 0.01:
        raise ValueError(f"interval must be in (0, 0.01] s, got {interval!r}")
    n = int(round(t_end / interval))
    grid = np.linspace(0.0, n * interval, n + 1)
    t = np.concatenate([[0.0], series.t]) if series.t[0] > 0 else series.t
    h = np.concatenate([[0.0], series.h]) if series.t[0] > 0 else series.h
    out = np.interp(grid, t, h)
    k = np.clip(np.round(t / interval).astype(int), 0, n)
    np.maximum.at(out, k, h)
    return grid, out


def objectives(series: LevelSeries, t_c: float, t_r: float) -> tuple[float, float]:
    """H1 = max h_max over [0, t_c], H2 = max over [t_r, t_c], from every step."""
    inside = series.t <= t_c + 1e-9
    late = inside & (series.t >= t_r - 1e-9)
    if not inside.any() or not late.any():
        return float("nan"), float("nan")
    return float(series.h[inside].max()), float(series.h[late].max())


def column_levels(case_dir: str | Path, time: float | None = None, spec: CaseSpec | None = None):
    """Level rise above rest (m) of every column at one written time (default: the last).

    Returns x, y (column centres, m) and rise, each (n_columns,).
    """
    case_dir = Path(case_dir)
    spec = spec or read_case_spec(case_dir)
    reader, times = _open_fields(case_dir)
    col = _column_of_cells(reader, times, spec)
    alpha = _alpha(reader, times[-1] if time is None else min(times, key=lambda v: abs(v - time)), case_dir)
    n_columns = spec.n[0] * spec.n[1]
    sums = np.bincount(col, weights=alpha, minlength=n_columns)
    idx = np.flatnonzero(np.bincount(col, minlength=n_columns) > 0)
    x, y = _column_centres(idx, spec)
    return x, y, sums[idx] * spec.dx - spec.geometry["rest_level"]
