"""See the slosh: off-screen pictures and a ParaView time series of the free surface.

The free surface is the alpha.water = 0.5 iso-surface of the volume fraction
interpolated to the mesh points, read with pyvista's ``OpenFOAMReader`` from
the written time directories of a finished case.  A case has them when it was
run with ``FIELD_SETTINGS``: ``keep_time_dirs`` and fields every 10 ms.  The
picture of a peak is then at most 5 ms from it (h_max changes there by at most
3.6 % of the slosh amplitude at its 117 ms period; 0.1 mm for the modified sine),
and the run costs what a plain one does on ``smoke`` and 110 MB of fields; every
5 ms took 21 % more CPU and twice the disk, every 20 ms halves the disk but is
up to 10 ms from a peak (``benchmarks/speed/render_cost.py``).

The pictures are drawn off-screen (EGL or OSMesa through VTK); without a
working OpenGL stack the functions raise ``OffscreenUnavailable`` with one
line saying what to install.  Coordinates are the case's: x away from the
wheel axis, y along the motion, z up from the bottom cut, in metres; heights
on the pictures are rises above the rest level in mm.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from ..evaluators.base import Result
from ..foam.case import read_case_spec
from ..foam.geometry import BottleGeometry
from .offscreen import check_offscreen

__all__ = [
    "FIELD_SETTINGS",
    "ISO",
    "free_surface",
    "surface_series",
    "read_series_times",
    "instant_of",
    "render_instants",
    "frame_strip",
    "render_evaluation",
]

WRITE_INTERVAL = 0.01
"""s: field output of a rendered run (see the module docstring for the choice)."""

FIELD_SETTINGS = {"keep_time_dirs": True, "write_interval": WRITE_INTERVAL}
"""``CFDSettings`` fields of a run that is to be rendered: ``dataclasses.replace(settings, **FIELD_SETTINGS)``."""

ISO = 0.5
"""The volume fraction of the free surface."""

PANEL = (620, 560)
"""pixels (width, height) of one panel of ``render_instants``."""

FRAME = (440, 470)
"""pixels (width, height) of one frame of ``frame_strip``."""


class _Case:
    """The written fields of a finished case: mesh points with alpha, by time."""

    def __init__(self, case_dir: str | Path):
        import pyvista as pv

        self.dir = Path(case_dir)
        self.spec = read_case_spec(self.dir)
        if (self.dir / "constant" / "dynamicMeshDict").exists():
            raise ValueError(f"{self.dir}: rendering needs the fixed mesh of drive 'acceleration'")
        foam = self.dir / "case.foam"
        if not foam.exists():
            foam.touch()
        self.reader = pv.OpenFOAMReader(str(foam))
        self.reader.disable_all_patch_arrays()
        self.reader.enable_patch_array("internalMesh")
        self.reader.disable_all_cell_arrays()
        self.reader.enable_cell_array("alpha.water")
        self.reader.cell_to_point_creation = True
        self.times = np.array([float(v) for v in self.reader.time_values])
        if self.times.size < 2:
            raise ValueError(
                f"{self.dir}: no written fields to render; run it with render.FIELD_SETTINGS "
                "(keep_time_dirs and write_interval)"
            )
        self.geometry = BottleGeometry.from_dict(self.spec.geometry)

    def nearest(self, t: float, result: Result | None = None) -> float:
        """The written time (s) nearest ``t``; of two equally near, the one where ``result``'s h_max is higher."""
        gap = np.abs(self.times - t)
        near = np.flatnonzero(gap <= gap.min() + 1e-9)
        if result is not None and near.size > 1:
            return float(max(self.times[near], key=lambda v: _h_at(result, v)))
        return float(self.times[near[0]])

    def surface(self, t: float):
        """The alpha = 0.5 surface at the written time nearest ``t`` (PolyData, ``rise_mm`` on its points)."""
        self.reader.set_active_time_value(self.nearest(t))
        mesh = self.reader.read()["internalMesh"]
        surf = mesh.contour([ISO], scalars="alpha.water")
        surf.clear_data()
        surf.point_data["rise_mm"] = ((surf.points[:, 2] - self.geometry.rest_level) * 1e3).astype(np.float32)
        return surf


def free_surface(case_dir: str | Path, t: float):
    """The alpha = 0.5 surface (pyvista PolyData, m) at the written time nearest ``t`` (s)."""
    return _Case(case_dir).surface(t)


def surface_series(case_dir: str | Path, out_path: str | Path) -> Path:
    """The free surface at every written time of ``case_dir`` as a ParaView time series.

    ``out_path`` (``.pvd``) indexes one compressed ``.vtp`` per time in the folder
    of the same name without the suffix; each surface carries ``rise_mm``
    (rise above rest).  Returns ``out_path``.
    """
    out_path = Path(out_path)
    if out_path.suffix != ".pvd":
        raise ValueError(f"out_path must end in .pvd, got {out_path}")
    case = _Case(case_dir)
    folder = out_path.with_suffix("")
    folder.mkdir(parents=True, exist_ok=True)
    for old in folder.glob("*.vtp"):
        old.unlink()
    entries = []
    for k, t in enumerate(case.times):
        surf = case.surface(t)
        surf.points = surf.points.astype(np.float32)
        name = f"{folder.name}/{k:04d}.vtp"
        surf.save(out_path.parent / name, binary=True, recompute_normals=False)
        entries.append(f'    <DataSet timestep="{t:.6g}" part="0" file={quoteattr(name)}/>')
    text = (
        '<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">\n'
        "  <Collection>\n" + "\n".join(entries) + "\n  </Collection>\n</VTKFile>\n"
    )
    out_path.write_text(text)
    return out_path


def read_series_times(pvd_path: str | Path) -> np.ndarray:
    """The times (s) of a series written by ``surface_series``, shape (n,)."""
    import pyvista as pv

    return np.array(pv.PVDReader(str(pvd_path)).time_values, float)


def instant_of(result: Result, which: str, t_r: float = 0.6) -> float:
    """Time (s) of ``result``'s H1 (max of h_max over [0, t_c]) or H2 (over [t_r, t_c])."""
    t, h = np.asarray(result.t), np.asarray(result.series)
    if not t.size:
        raise ValueError("the result has no h_max series")
    if which == "H1":
        return float(t[np.argmax(h)])
    if which == "H2":
        late = np.flatnonzero(t >= t_r - 1e-9)
        return float(t[late[np.argmax(h[late])]])
    raise ValueError(f"which must be H1 or H2, got {which!r}")


def _outline(geometry: BottleGeometry):
    """The bottle's side wall (m: a surface of revolution, or a surface bottle's own triangles without its caps),
    its rings at the cut, the rest level and the mouth, and an arrow along +y."""
    import pyvista as pv

    H = geometry.height
    if geometry.shape == "surface":
        poly = geometry.load_surface().poly
        wall = poly.extract_cells(np.abs(poly.cell_data["Normals"][:, 2]) < 0.999).extract_surface(
            algorithm="dataset_surface"
        )
        rings = [poly.slice(normal="z", origin=(0.0, 0.0, h)) for h in (1e-6 * H, geometry.rest_level, H * (1 - 1e-6))]
    else:
        z = np.linspace(0.0, H, 61)
        phi = np.linspace(0.0, 2 * math.pi, 73)
        r = geometry.radius(z)
        wall = pv.StructuredGrid(
            r[:, None] * np.cos(phi), r[:, None] * np.sin(phi), np.repeat(z[:, None], phi.size, axis=1)
        ).extract_surface(algorithm="dataset_surface")
        rings = [
            pv.Circle(radius=float(geometry.radius(h)), resolution=120)
            .translate((0, 0, h))
            .extract_feature_edges(
                boundary_edges=True, feature_edges=False, manifold_edges=False, non_manifold_edges=False
            )
            for h in (0.0, geometry.rest_level, H)
        ]
    R = geometry.body_radius
    arrow = pv.Arrow(
        start=(1.3 * R, -0.6 * R, 0.0),
        direction=(0, 1, 0),
        scale=1.2 * R,
        tip_length=0.3,
        tip_radius=0.07,
        shaft_radius=0.025,
    )
    return wall, rings, arrow


def _gap(points, geometry: BottleGeometry) -> np.ndarray:
    """How far inside the smooth wall ``points`` (n, 3) m lie (m, ``BottleGeometry.wall_gap``)."""
    return geometry.wall_gap(points[:, 0], points[:, 1], points[:, 2])


def _inside(surf, geometry: BottleGeometry):
    """``surf`` clipped to the smooth bottle wall (the castellated cells reach half a cell past it)."""
    surf.point_data["wall_gap"] = _gap(surf.points, geometry)
    out = surf.clip_scalar(scalars="wall_gap", value=0.0, invert=False)
    out.point_data.remove("wall_gap")
    return out


def _wetted_wall(surf, wall, geometry: BottleGeometry, n_phi: int = 72):
    """The side ``wall`` below the free surface ``surf``'s edge, azimuth by azimuth: the liquid's side (m)."""
    p = surf.points
    phi_p = np.arctan2(p[:, 1], p[:, 0])
    edge = _gap(p, geometry) < 0.1 * geometry.body_radius
    bins = np.linspace(-math.pi, math.pi, n_phi + 1)
    k = np.clip(np.digitize(phi_p[edge], bins) - 1, 0, n_phi - 1)
    count = np.bincount(k, minlength=n_phi)
    top = np.bincount(k, weights=p[edge, 2], minlength=n_phi) / np.maximum(count, 1)
    centres = 0.5 * (bins[:-1] + bins[1:])
    have = count > 0
    h = (
        np.interp(centres, centres[have], top[have], period=2 * math.pi)
        if have.any()
        else np.full(n_phi, geometry.rest_level)
    )
    wet = wall.copy()
    q = wet.points
    wet.point_data["below_edge"] = np.interp(np.arctan2(q[:, 1], q[:, 0]), centres, h, period=2 * math.pi) - q[:, 2]
    return wet.clip_scalar(scalars="below_edge", value=0.0, invert=False)


def _panel(plotter, geometry: BottleGeometry, surf, caption: str, clim: float, scalar_bar: bool, labels: bool = True):
    """One picture: the free surface ``surf`` coloured by rise (+-``clim`` mm), in the bottle, captioned;
    ``labels``: name the rest-level ring and the travel arrow."""
    surf = _inside(surf, geometry)
    wall, rings, arrow = _outline(geometry)
    plotter.add_mesh(wall, color="#a9c1d6", opacity=0.14, smooth_shading=True)
    plotter.add_mesh(_wetted_wall(surf, wall, geometry), color="#3d7fc1", opacity=0.22, smooth_shading=True)
    plotter.add_silhouette(wall, color="#4a5a68", line_width=1.5)
    bottom, rest, mouth = rings
    for ring in (bottom, mouth):
        plotter.add_mesh(ring, color="#4a5a68", line_width=1.5)
    plotter.add_mesh(rest, color="#222222", line_width=2.0)
    plotter.add_mesh(arrow, color="#555555")
    if labels:
        R, z0 = geometry.body_radius, geometry.rest_level
        points = [(1.3 * R, 0.7 * R, 0.0), (0.0, float(geometry.radius(z0)), z0)]
        plotter.add_point_labels(
            points,
            ["travel", "rest level"],
            font_size=13,
            text_color="#333333",
            shape=None,
            show_points=False,
            always_visible=True,
        )
    bar = dict(
        title="rise (mm)",
        n_labels=5,
        fmt="%.0f",
        vertical=True,
        position_x=0.82,
        position_y=0.2,
        height=0.55,
        width=0.06,
        title_font_size=14,
        label_font_size=13,
        color="black",
    )
    plotter.add_mesh(
        surf,
        scalars="rise_mm",
        cmap="RdYlBu_r",
        clim=(-clim, clim),
        smooth_shading=True,
        show_scalar_bar=scalar_bar,
        scalar_bar_args=bar,
    )
    plotter.add_text(caption, position="upper_left", font_size=12, color="black")
    _camera(plotter, geometry)


def _camera(plotter, geometry: BottleGeometry):
    """The same view in every panel: from outside the wheel (+x), travel (+y) to the right, a little from above."""
    H = geometry.height
    focus = (0.0, 0.0, 0.47 * H)
    plotter.camera.focal_point = focus
    plotter.camera.position = (3.0 * H, -1.0 * H, focus[2] + 1.4 * H)
    plotter.camera.up = (0.0, 0.0, 1.0)
    plotter.camera.view_angle = 30.0
    plotter.camera.zoom(1.2)


def _plotter(rows: int, cols: int, panel: tuple[int, int]):
    check_offscreen()
    import pyvista as pv

    p = pv.Plotter(off_screen=True, shape=(rows, cols), window_size=(panel[0] * cols, panel[1] * rows), border=False)
    p.set_background("white")
    return p


def _mm(x: float) -> str:
    return f"{x * 1e3:.1f} mm"


def _h_at(result: Result, t: float) -> float:
    return float(np.interp(t, result.t, result.series))


def render_instants(
    runs: Sequence[tuple[str, str | Path, Result]],
    out_png: str | Path,
    instants: Sequence[float] | None = None,
    t_r: float = 0.6,
) -> Path:
    """Each run at its H1 and H2 instants (or at the common ``instants``, s), one row per run.

    ``runs``: (label, case_dir, result) with fields written (``FIELD_SETTINGS``)
    and result the evaluation's ``Result`` (m).  Same camera and colour scale in
    every panel; each captioned with the instant and the value.  Returns ``out_png``.
    """
    if not runs:
        raise ValueError("runs is empty")
    cases = [_Case(case_dir) for _, case_dir, _ in runs]
    cols = 2 if instants is None else len(instants)
    panels = []
    for (label, _, result), case in zip(runs, cases):
        row = []
        if instants is None:
            for which, value in (("H1", result.H1), ("H2", result.H2)):
                t = instant_of(result, which, t_r)
                shown = case.nearest(t, result)
                row.append(
                    (
                        shown,
                        f"{label}: {which} = {_mm(value)} at t = {t:.3f} s\n"
                        f"shown: t = {shown:.3f} s, h_max = {_mm(_h_at(result, shown))}",
                    )
                )
        else:
            for t in instants:
                shown = case.nearest(t)
                row.append((shown, f"{label}\nt = {shown:.3f} s: h_max = {_mm(_h_at(result, shown))}"))
        panels.append(row)
    clim = max([5.0] + [1e3 * abs(r.H1) for _, _, r in runs if math.isfinite(r.H1)])  # mm, same in every panel
    p = _plotter(len(runs), cols, PANEL)
    for i, (row, case) in enumerate(zip(panels, cases)):
        for j, (t, caption) in enumerate(row):
            p.subplot(i, j)
            _panel(p, case.geometry, case.surface(t), caption, clim, scalar_bar=(j == cols - 1))
    return _save(p, out_png)


def frame_strip(
    case_dir: str | Path,
    out_png: str | Path,
    n_frames: int = 12,
    result: Result | None = None,
    cols: int = 6,
    t_end: float | None = None,
) -> Path:
    """``n_frames`` pictures of the surface evenly over [0, t_end] (default: the run's end), ``cols`` per row.

    Captioned with the written time and, with ``result``, h_max there.  Returns ``out_png``.
    """
    if n_frames < 1:
        raise ValueError(f"n_frames must be >= 1, got {n_frames}")
    case = _Case(case_dir)
    t_end = float(case.times[-1]) if t_end is None else t_end
    times = [case.nearest(t) for t in np.linspace(0.0, t_end, n_frames)]
    rows = math.ceil(n_frames / cols)
    cols = min(cols, n_frames)
    surfaces = [case.surface(t) for t in times]
    if result is not None and math.isfinite(result.H1):
        clim = max(5.0, 1e3 * abs(result.H1))  # mm, as in render_instants
    else:
        clim = max([5.0] + [float(np.abs(s.point_data["rise_mm"]).max()) for s in surfaces if s.n_points])
    p = _plotter(rows, cols, FRAME)
    for k, (t, surf) in enumerate(zip(times, surfaces)):
        p.subplot(k // cols, k % cols)
        caption = f"t = {t:.2f} s" + (f"\nh_max = {_mm(_h_at(result, t))}" if result is not None else "")
        _panel(p, case.geometry, surf, caption, clim, scalar_bar=(k == n_frames - 1), labels=(k == 0))
    return _save(p, out_png)


def _save(plotter, out_png: str | Path) -> Path:
    out_png = Path(out_png)
    out_png.parent.mkdir(parents=True, exist_ok=True)
    plotter.screenshot(str(out_png))
    plotter.close()
    return out_png


def render_evaluation(label: str, result: Result, out_dir: str | Path, stem: str, t_r: float = 0.6) -> list[Path]:
    """What ``sloshopt evaluate --render`` writes beside the result in ``out_dir``.

    ``<stem>.render.png`` (H1 and H2 instants), ``<stem>.frames.png`` (12 frames
    over the cycle), ``<stem>.surface.pvd`` with its folder (the series).
    """
    out_dir = Path(out_dir)
    case_dir = result.info.case_dir
    return [
        render_instants([(label, case_dir, result)], out_dir / f"{stem}.render.png", t_r=t_r),
        frame_strip(case_dir, out_dir / f"{stem}.frames.png", result=result),
        surface_series(case_dir, out_dir / f"{stem}.surface.pvd"),
    ]
