"""A bottle that is not axisymmetric: a closed triangulated surface read from a file.

meshio reads the file (binary or ASCII STL, OBJ, PLY, OFF, VTK, VTU: the
formats of ``SURFACE_SUFFIXES``; triangles and polygons), pyvista (VTK) cleans
it, orients it outward and answers the geometric questions the mesher asks:
which cell centres lie inside (ray casting) and how far from the wall
(distance to the nearest triangle).

Coordinates, as for every bottle: metres, z up the bottle from the cut through
the liquid (z = 0: the surface's lowest point, a flat cap) to the mouth (its
highest point), x away from the wheel's axis and y along the motion (the frame
of ``foam.acceleration``).  The mesh box is centred on the z axis and spans
+-W in x and y, W the largest |x| or |y| of the surface (``half_width``).
"""

from __future__ import annotations

import functools
import hashlib
import logging
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .bottle_files import GeometryError, read_bottle_file

__all__ = ["Surface", "read_surface_file", "SURFACE_SUFFIXES", "equal_area_radii", "wall_gap"]

SURFACE_SUFFIXES = (".stl", ".obj", ".ply", ".off", ".vtk", ".vtu")
logger = logging.getLogger(__name__)

_DIGITS = 7  # half-width and height are rounded to 0.1 um (float32 STL vertices carry ~1e-9 m of noise)


@dataclass(frozen=True)
class Surface:
    """A checked bottle surface: ``poly`` (pyvista PolyData of triangles, outward), ``half_width`` W and
    ``height`` (m), ``sha256`` of the file's bytes."""

    path: str
    poly: object
    half_width: float
    height: float
    sha256: str


def read_surface_file(path: str | Path) -> Surface:
    """The surface in ``path``, checked; GeometryError naming the file and the problem otherwise.

    Cached by the file's bytes (a changed file is read again).
    """
    where = str(path)
    if Path(path).suffix.lower() not in SURFACE_SUFFIXES:
        raise GeometryError(f"{where}: a bottle surface must be one of {', '.join(SURFACE_SUFFIXES)}")
    return _checked(where, hashlib.sha256(read_bottle_file(path, "surface")).hexdigest())


def _read_mesh(meshio, where: str):
    """``meshio.read(where)``; a file it cannot read is a one-line GeometryError (its traceback logged at DEBUG)."""
    try:
        with warnings.catch_warnings():  # meshio's format sniffing warns on bytes that are not its format
            warnings.simplefilter("ignore")
            return meshio.read(where)
    except Exception as exc:  # meshio raises its own ReadError, or whatever its format reader hits
        logger.debug("meshio could not read %s", where, exc_info=True)
        reason = (str(exc).splitlines() or [type(exc).__name__])[0][:120]
        raise GeometryError(f"{where}: not a surface meshio can read ({reason})") from None


@functools.lru_cache(maxsize=8)
def _checked(where: str, sha256: str) -> Surface:
    try:
        import meshio
        import pyvista as pv
    except ImportError:
        raise GeometryError(
            f"{where}: a bottle surface needs meshio and pyvista: pip install 'sloshopt[fields]'"
        ) from None

    mesh = _read_mesh(meshio, where)
    faces = [
        np.column_stack([np.full(len(b.data), b.data.shape[1]), b.data]).ravel()
        for b in mesh.cells
        if b.type in ("triangle", "quad", "polygon") and len(b.data)
    ]
    if not faces:
        raise GeometryError(f"{where}: the file holds no triangles or polygons")
    points = np.asarray(mesh.points, dtype=float)
    if points.ndim != 2 or points.shape[1] != 3 or not np.all(np.isfinite(points)):
        raise GeometryError(f"{where}: the surface's points must be finite (x, y, z) in metres")
    # Vertices within 0.1 um are one (float32 files repeat a vertex with ~1e-9 m of noise).
    poly = pv.PolyData(points, np.concatenate(faces)).triangulate().clean(tolerance=1e-7, absolute=True)
    shared = poly.extract_feature_edges(
        boundary_edges=False, non_manifold_edges=True, feature_edges=False, manifold_edges=False
    ).n_cells
    if shared:
        raise GeometryError(f"{where}: the surface is not manifold ({shared} edges shared by more than two triangles)")
    open_edges = poly.n_open_edges
    if open_edges:
        raise GeometryError(
            f"{where}: the surface is not closed ({open_edges} open edges); the bottle must be "
            f"closed, with a flat cap at the cut (z = 0) and at the mouth"
        )
    poly = poly.compute_normals(
        cell_normals=True, point_normals=False, consistent_normals=True, auto_orient_normals=True, split_vertices=False
    )
    lo, hi = np.asarray(poly.bounds).reshape(3, 2).T
    if abs(lo[2]) > 10.0**-_DIGITS:
        raise GeometryError(
            f"{where}: the lowest point is at z = {lo[2]:.6g} m; the cut through the liquid must be "
            f"at z = 0 (move the surface so that its flat bottom cap lies there)"
        )
    half_width = round(float(np.max(np.abs([lo[:2], hi[:2]]))), _DIGITS)
    height = round(float(hi[2]), _DIGITS)
    if not 0.002 <= half_width <= 0.5:
        raise GeometryError(
            f"{where}: the largest |x| or |y| of the surface is {half_width:.6g} m; it must be in "
            f"[0.002, 0.5] m (coordinates are metres: a file in mm needs scaling by 0.001)"
        )
    if not 0.0 < height <= 2.0:
        raise GeometryError(f"{where}: the mouth must be at most 2 m above the cut, got {height:.6g} m")
    if poly.volume <= 0.0:
        raise GeometryError(f"{where}: the surface encloses no volume")
    return Surface(where, poly, half_width, height, sha256)


def equal_area_radii(surface: Surface, z) -> np.ndarray:
    """sqrt(A(z) / pi) (m), A the area of the horizontal section at heights ``z`` (n,) m (just above z:
    the section of the wall, not of a cap lying at z); 0 outside the surface."""
    tri = surface.poly.points[surface.poly.regular_faces]  # (m, 3, 3), outward
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    tangent = np.column_stack([-normal[:, 1], normal[:, 0]])  # e_z x n: along the section, counter-clockwise
    out = []
    for level in np.atleast_1d(np.asarray(z, dtype=float)):
        above = tri[:, :, 2] > level
        count = above.sum(axis=1)
        cut = (count == 1) | (count == 2)
        t, up = tri[cut], above[cut]
        lone = np.where(count[cut] == 1, np.argmax(up, axis=1), np.argmin(up, axis=1))  # the vertex alone on its side
        rows = np.arange(len(t))
        v0 = t[rows, lone]
        ends = []
        for shift in (1, 2):
            v1 = t[rows, (lone + shift) % 3]
            s = ((level - v0[:, 2]) / (v1[:, 2] - v0[:, 2]))[:, None]
            ends.append((v0 + s * (v1 - v0))[:, :2])
        p, q = ends
        flip = np.einsum("ij,ij->i", q - p, tangent[cut]) < 0
        p, q = np.where(flip[:, None], q, p), np.where(flip[:, None], p, q)
        area = 0.5 * np.sum(p[:, 0] * q[:, 1] - p[:, 1] * q[:, 0])  # Green: the oriented section's area
        out.append(np.sqrt(max(area, 0.0) / np.pi))
    return np.array(out)


def wall_gap(surface: Surface, points) -> np.ndarray:
    """Distance (m) from each of ``points`` (n, 3) m to the surface, positive inside the bottle, negative
    outside: inside by ray casting (VTK's enclosed-points test, robust at edges and corners), distance to the
    nearest triangle."""
    import pyvista as pv

    cloud = pv.PolyData(np.asarray(points, dtype=float).reshape(-1, 3))
    inside = cloud.select_interior_points(
        surface.poly, method="cell_locator", check_surface=False, locator_tolerance=1e-9
    )["selected_points"]
    distance = np.abs(cloud.compute_implicit_distance(surface.poly)["implicit_distance"])
    return np.where(inside, distance, -distance)
