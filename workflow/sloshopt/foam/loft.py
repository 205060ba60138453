"""Closed bottle surfaces lofted through horizontal superellipse sections.

A section at height z is |x / a|^p + |y / b|^p = 1: p = 2 an ellipse (a circle
when a = b), larger p a rounded rectangle (a square bottle).  The loft joins
the sections by triangles and closes the bottom (z = 0, the cut) and the top
(the mouth) with flat caps, outward-facing: a surface ``foam.surface`` reads
as a bottle.  Used for the example surfaces in ``cases/surfaces`` and by the
tests; a user's bottle comes from CAD.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["loft", "write_surface"]


def _section(a: float, b: float, p: float, phi: np.ndarray) -> np.ndarray:
    """Points (n, 2) of the superellipse of half-axes a, b (m), exponent p, at polar angles phi (n,)."""
    c, s = np.cos(phi), np.sin(phi)
    r = 1.0 / (np.abs(c / a) ** p + np.abs(s / b) ** p) ** (1.0 / p)
    return np.column_stack([r * c, r * s])


def loft(z, a, b, p, n_phi: int = 360) -> tuple[np.ndarray, np.ndarray]:
    """The closed surface through sections at heights ``z`` (k,) m, from 0 (the cut) up, with half-axes
    ``a`` along x and ``b`` along y (k,) m and exponents ``p`` (k,) (scalars broadcast).

    Returns ``points`` (k n_phi + 2, 3) m and ``triangles`` (2 n_phi k, 3) vertex indices, ordered
    counter-clockwise seen from outside.
    """
    z = np.asarray(z, dtype=float)
    a, b, p = (np.broadcast_to(np.asarray(v, dtype=float), z.shape) for v in (a, b, p))
    if z.ndim != 1 or z.size < 2 or z[0] != 0.0 or np.any(np.diff(z) <= 0):
        raise ValueError("z must be at least 2 heights, from 0 strictly increasing")
    phi = np.linspace(0.0, 2 * np.pi, n_phi, endpoint=False)
    rings = [np.column_stack([_section(ak, bk, pk, phi), np.full(n_phi, zk)]) for zk, ak, bk, pk in zip(z, a, b, p)]
    points = np.vstack(rings + [[(0.0, 0.0, 0.0)], [(0.0, 0.0, z[-1])]])
    bottom, top = len(points) - 2, len(points) - 1
    j = np.arange(n_phi)
    j1 = (j + 1) % n_phi
    tris = []
    for k in range(z.size - 1):  # the wall: two triangles per quad, outward (phi grows counter-clockwise)
        lo, hi = k * n_phi, (k + 1) * n_phi
        tris += [np.column_stack([lo + j, lo + j1, hi + j1]), np.column_stack([lo + j, hi + j1, hi + j])]
    tris.append(np.column_stack([np.full(n_phi, bottom), j1, j]))  # facing down
    last = (z.size - 1) * n_phi
    tris.append(np.column_stack([np.full(n_phi, top), last + j, last + j1]))  # facing up
    return points, np.vstack(tris)


def write_surface(path: str | Path, points: np.ndarray, triangles: np.ndarray) -> Path:
    """Write a triangulated surface (metres) to ``path``; the suffix picks the format (``.stl`` binary)."""
    import meshio

    path = Path(path)
    mesh = meshio.Mesh(np.asarray(points, dtype=float), [("triangle", np.asarray(triangles, dtype=int))])
    meshio.write(path, mesh, binary=True) if path.suffix.lower() == ".stl" else meshio.write(path, mesh)
    return path
