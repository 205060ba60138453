"""Mesh presets and the castellated layout of a bottle on a uniform box grid.

Debian's OpenFOAM v1912 runs interFoam reliably only on axis-aligned hex
grids, so the bottle is castellated: a blockMesh box of cubes of side
``cell_size`` spanning [-R, R]^2 x [0, height] (R the body radius, or a
surface's half-width), of which the cells whose centres lie inside the wall are
kept (the radius at the centre's height against its distance from the axis, or
the surface itself), and subsetMesh turns the exposed faces into the ``walls``
patch.  topoSet selects the kept cells as boxes of whole columns
(``Layout.column_boxes``), so what it keeps is this layout exactly (the tests
compare the cell count with subsetMesh's), and the column structure needed to
turn column averages into levels is known without reading the mesh.

Presets (cells across the body radius), measured for the modified sine on the
default bottle, one core, full 1.5 s cycle (``benchmarks/validation/cfd_mesh_convergence.py``,
results in ``benchmarks/results/cfd_mesh_convergence.csv``):

* ``smoke``: 10 across the radius (2.5 mm), 7 044 cells, ~15-20 s: CI, wiring and the
  screened study's loop; H1 19.41 mm, H2 5.92 mm;
* ``study``: 15 across (1.67 mm), 23 772 cells, ~110 s: H1 18.57 mm, H2 7.28 mm
  (+0.3 % / -1.8 % from ``fine``);
* ``fine``: 20 across (1.25 mm), 56 156 cells, ~535 s: H1 18.51 mm, H2 7.42 mm;
* ``reference``: 25 across (1.0 mm), 109 580 cells, ~23 min: only to see how far
  ``fine`` is converged: H1 18.72 mm, H2 7.66 mm.

H1 stays within 5 % on every mesh; H2 grows with resolution (the residual slosh
is damped numerically on coarse meshes): ``smoke`` is 20 % below ``fine``.

All use maxCo = maxAlphaCo = 0.5 and a maximum time step of 5 ms capped at
0.8 x the capillary-wave limit (3.3 / 1.8 / 1.2 ms), with implicit Euler time
stepping.  Measured alternatives (``benchmarks/validation/cfd_numerics.py``, with the case of before
the level at the wall, cAlpha 2 and GAMG; docs/cfd.md, "Mesh convergence"): a 3 x smaller
step raises H2 on ``study`` by 9.5 % at 2.4 x the cost; Crank-Nicolson raises it
by 22 % at the same cost, but it (and backward) makes the free residual wave of
the small-amplitude cylinder grow (H2 +60 % over linear theory), so neither is
used; free-slip walls change H2 by 1 %.  The H2 peak on ``study`` and finer
meshes is a crest in the wall columns about 0.25 s after the move, which
sharpens with resolution.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field, replace

import numpy as np

from ..physics.liquid import WATER, Liquid
from .geometry import BottleGeometry, GeometryError

__all__ = ["MeshPreset", "PRESETS", "preset", "Layout", "castellate", "cells_across", "MIN_CELLS_ACROSS"]


@dataclass(frozen=True)
class MeshPreset:
    """Resolution and time-step control of one mesh level."""

    name: str
    cells_per_radius: int
    max_co: float = 0.5
    max_alpha_co: float = 0.5
    max_delta_t: float = 5e-3  # s; capped further by the capillary limit in ``time_step_cap``
    step_divisor: float = 1.0  # the cap on each bottle divided by this (``with_step_divided``)

    def __post_init__(self):
        if not isinstance(self.cells_per_radius, int) or not 4 <= self.cells_per_radius <= 80:
            raise ValueError(f"mesh.cells_per_radius must be an integer in [4, 80], got {self.cells_per_radius!r}")
        for name, lo, hi in (("max_co", 0.01, 1.0), ("max_alpha_co", 0.01, 1.0), ("max_delta_t", 1e-6, 0.01)):
            v = getattr(self, name)
            if not isinstance(v, (int, float)) or not lo <= v <= hi:
                raise ValueError(f"mesh.{name} must be in [{lo:g}, {hi:g}], got {v!r}")
        if not isinstance(self.step_divisor, (int, float)) or not 1.0 <= self.step_divisor <= 100.0:
            raise ValueError(f"mesh.step_divisor must be in [1, 100], got {self.step_divisor!r}")

    def cell_size(self, geometry: BottleGeometry) -> float:
        return geometry.body_radius / self.cells_per_radius

    def time_step_cap(self, geometry: BottleGeometry, liquid: Liquid = WATER) -> float:
        """max_delta_t, capped at 0.8 x the capillary-wave limit sqrt(rho dx^3 / (2 pi sigma)) of ``liquid``
        against air (rho the mean of the two densities: 500 kg/m^3 for water, in proportion for another
        liquid; no cap without surface tension), divided by ``step_divisor`` (s)."""
        dx = self.cell_size(geometry)
        if liquid.surface_tension == 0:
            return float(self.max_delta_t) / self.step_divisor
        rho_mean = 500.0 * (liquid.density / WATER.density)
        capillary = 0.8 * np.sqrt(rho_mean * dx**3 / (2 * np.pi * liquid.surface_tension))
        return float(min(self.max_delta_t, capillary)) / self.step_divisor

    def with_step_divided(self, ratio: float) -> MeshPreset:
        """This mesh with its time-step cap on every bottle divided by ``ratio`` (>= 1), named
        ``<name>-step-<ratio>``: the same refinement for each bottle of an envelope."""
        if not ratio >= 1:
            raise ValueError(f"step ratio must be >= 1, got {ratio!r}")
        return replace(self, name=f"{self.name}-step-{ratio:g}", step_divisor=self.step_divisor * ratio)


PRESETS = {
    "smoke": MeshPreset("smoke", 10),
    "study": MeshPreset("study", 15),
    "fine": MeshPreset("fine", 20),
    "reference": MeshPreset("reference", 25),  # convergence checks only
}


def preset(name_or_preset) -> MeshPreset:
    """A preset by name (``smoke``, ``study``, ``fine``) or a ``MeshPreset`` as is."""
    if isinstance(name_or_preset, MeshPreset):
        return name_or_preset
    try:
        return PRESETS[name_or_preset]
    except (KeyError, TypeError):
        raise ValueError(f"mesh must be one of {', '.join(PRESETS)} or a MeshPreset, got {name_or_preset!r}") from None


@dataclass(frozen=True)
class Layout:
    """The castellated bottle on the box grid.

    ``n`` = (nx, ny, nz) box cells; ``keep`` (nz, ny, nx) bool, the cells kept;
    ``column_cells`` (ny, nx) the number of kept cells in each column (every
    column starts at the bottom patch and has no gap); ``groups`` lists
    (n_cells, n_columns) for each length of column, shortest first: the cellZones
    the level monitor takes its maxima over.
    """

    geometry: BottleGeometry
    dx: float
    n: tuple[int, int, int]
    keep: np.ndarray = field(repr=False)
    groups: tuple = field(repr=False)

    @property
    def cells(self) -> int:
        return int(self.keep.sum())

    @property
    def top(self) -> float:
        """Height of the mesh's top face (the mouth on the grid), m."""
        return self.n[2] * self.dx

    @property
    def column_cells(self) -> np.ndarray:
        return self.keep.sum(axis=0)

    @property
    def rest_index(self) -> int:
        """Number of cell layers below the rest level."""
        return int(round(self.geometry.rest_level / self.dx))

    def centres(self):
        """Cell-centre coordinates x (nx,), y (ny,), z (nz,)."""
        nx, ny, nz = self.n
        R = self.geometry.body_radius
        return (
            -R + (np.arange(nx) + 0.5) * self.dx,
            -R + (np.arange(ny) + 0.5) * self.dx,
            (np.arange(nz) + 0.5) * self.dx,
        )

    def liquid_volume(self) -> float:
        """Volume of the kept cells below the rest level (what setFields fills), m^3."""
        return float(self.keep[: self.rest_index].sum() * self.dx**3)

    def wall_pairs(self) -> np.ndarray:
        """(m, 2) flat column indices (j nx + i): for each wall face of the column grid (a kept
        column whose neighbour in +-x or +-y is not kept), the wall column and its kept neighbour
        on the opposite side, from which the level is extrapolated to the face."""
        kept = np.pad(self.column_cells > 0, 1)  # a ring of no columns: np.roll wraps onto it only
        index = np.arange(kept.size).reshape(kept.shape)
        pairs = []
        for axis in (0, 1):
            for step in (1, -1):
                wall = kept & ~np.roll(kept, -step, axis=axis) & np.roll(kept, step, axis=axis)
                pairs.append(np.column_stack([index[wall], np.roll(index, step, axis=axis)[wall]]))
        j, i = np.divmod(np.concatenate(pairs), kept.shape[1])
        return (j - 1) * self.n[0] + (i - 1)

    def pref_point(self) -> tuple[float, float, float]:
        """A cell centre in the top layer, the kept one nearest the axis: strictly inside a kept cell, in the air."""
        x, y, z = self.centres()
        j, i = np.nonzero(self.keep[-1])
        k = int(np.argmin(np.hypot(x[i], y[j])))
        return (float(x[i[k]]), float(y[j[k]]), float(z[-1]))

    def column_boxes(self, n_cells: int) -> list[tuple[float, float, float, float]]:
        """The columns ``n_cells`` long as boxes in the horizontal plane, (x0, y0, x1, y1) m each: one per run of
        such columns along x in a row of the grid (box edges on cell faces)."""
        mask = np.pad(self.column_cells == n_cells, ((0, 0), (1, 1)))
        edges = np.diff(mask.astype(np.int8), axis=1)  # +1 where a run starts, -1 after it ends
        R = self.geometry.body_radius
        starts, ends = np.nonzero(edges == 1), np.nonzero(edges == -1)
        return [
            (-R + i0 * self.dx, -R + j * self.dx, -R + i1 * self.dx, -R + (j + 1) * self.dx)
            for j, i0, i1 in zip(starts[0], starts[1], ends[1])
        ]


MIN_CELLS_ACROSS = 4
"""Fewest kept cells across the bottle's diameter at any height (a narrower neck is refused)."""


def _rest_on_grid(geometry: BottleGeometry, dx: float, mesh: MeshPreset) -> None:
    k = geometry.rest_level / dx
    if abs(k - round(k)) > 1e-6 or round(k) < 1:
        lo, hi = max(1, int(np.floor(k))) * dx, max(1, int(np.floor(k)) + 1) * dx
        raise GeometryError(
            f"{geometry.source}: rest_level = {geometry.rest_level:g} m must lie on a cell face of "
            f"mesh {mesh.name!r} (a multiple of the cell size {dx:.6g} m = body radius / "
            f"{mesh.cells_per_radius}), e.g. {lo:.6g} or {hi:.6g} m"
        )


def cells_across(keep: np.ndarray) -> np.ndarray:
    """Kept cells across the bottle in each layer (nz,): the most in any row or column of the grid (the row
    next to the axis for an axisymmetric bottle)."""
    return np.maximum(keep.sum(axis=2).max(axis=1), keep.sum(axis=1).max(axis=1))


def _check_cells_across(geometry: BottleGeometry, keep: np.ndarray, z: np.ndarray, dx: float, mesh: MeshPreset):
    """GeometryError if a layer keeps fewer than MIN_CELLS_ACROSS cells across the bottle."""
    across = cells_across(keep)
    k = int(np.argmin(across))
    if across[k] < MIN_CELLS_ACROSS:
        kind = "equal-area radius" if geometry.shape == "surface" else "radius"
        raise GeometryError(
            f"{geometry.source}: at z = {z[k]:.4g} m ({kind} {geometry.radius(z[k]):.4g} m) the "
            f"mesh {mesh.name!r} keeps {int(across[k])} cells across the bottle, at least "
            f"{MIN_CELLS_ACROSS} are needed: a radius >= {2 * dx:.4g} m there, or a finer mesh"
        )


@functools.lru_cache(maxsize=16)
def castellate(geometry: BottleGeometry, mesh: MeshPreset) -> Layout:
    """The kept cells of the bottle on the box grid of ``mesh``: those whose centres lie inside the wall
    (``BottleGeometry.wall_gap`` > 0).

    The box spans [0, nz dx] in z with nz = floor(height / dx): a mouth between
    cell faces is rounded down to the face below it (less than a cell).
    GeometryError (naming ``geometry.source``) when the rest level is not on a
    cell face, a neck keeps fewer than MIN_CELLS_ACROSS cells across, a column
    does not start at the cut or has a gap, or a cell centre lies on the wall.
    Cached (a surface bottle's test takes seconds): the layout's ``keep`` is read-only.
    """
    dx = mesh.cell_size(geometry)
    nr = mesh.cells_per_radius
    nz = int(np.floor(geometry.height / dx + 1e-6))
    _rest_on_grid(geometry, dx, mesh)
    if nz * dx <= geometry.rest_level + 0.5 * dx:
        raise GeometryError(
            f"{geometry.source}: the mouth (z = {geometry.height:g} m, on mesh {mesh.name!r} the "
            f"face at {nz * dx:.6g} m) leaves no cell of air above the rest level "
            f"{geometry.rest_level:g} m"
        )
    nx = ny = 2 * nr
    x = -geometry.body_radius + (np.arange(nx) + 0.5) * dx
    z = (np.arange(nz) + 0.5) * dx
    gap = geometry.wall_gap(x[None, None, :], x[None, :, None], z[:, None, None])  # (nz, ny, nx)
    keep = gap > 0
    # A centre within 1e-6 dx of the wall would make the choice a coin toss.
    if np.abs(gap).min() < 1e-6 * dx:
        raise GeometryError(
            f"{geometry.source}: a cell centre of mesh {mesh.name!r} lies on the bottle wall; change "
            f"a radius or height of the shape slightly"
        )
    _check_cells_across(geometry, keep, z, dx, mesh)
    ncol = keep.sum(axis=0)
    if np.any((ncol > 0) & ~keep[0]):
        raise GeometryError(
            f"{geometry.source}: every column of mesh {mesh.name!r} must start at the bottom cut; "
            f"the bottle must not be wider above z = 0 than just above the cut"
        )
    restart = keep[1:] & ~keep[:-1]  # a column kept again above a layer where it was not
    if restart.any():
        k = int(np.nonzero(restart.any(axis=(1, 2)))[0][0]) + 1
        raise GeometryError(
            f"{geometry.source}: the bottle widens again above a narrowing, at z = {k * dx:.4g} m "
            f"on mesh {mesh.name!r}: a column of cells would have a gap (a level is a column's "
            f"liquid from the cut up), so cut the bottle below the widening"
        )
    lengths, counts = np.unique(ncol[ncol > 0], return_counts=True)
    groups = tuple((int(n), int(c)) for n, c in zip(lengths, counts))
    keep.flags.writeable = False
    return Layout(geometry, dx, (nx, ny, nz), keep, groups)
