"""A figure of the bottle as the CFD sees it: its wall, the castellated mesh cut, the rest level.

``sloshopt plot --bottle PATH`` draws it so that a user can check that a
profile CSV or a surface file came out right before spending CPU on it.  An
axisymmetric bottle is drawn as the r-z half-section through the row of cells
next to the axis (cell centres at y = dx / 2, x > 0); a surface bottle as two
whole sections, x-z through that row and y-z through the column of cells at
x = dx / 2, each with the surface cut in the same plane.  The cells are exactly
those ``foam.mesh.castellate`` keeps and topoSet selects, liquid below the rest
level shaded.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.collections import LineCollection, PatchCollection
from matplotlib.patches import Rectangle

from ..foam.geometry import BottleGeometry
from ..foam.mesh import Layout, MeshPreset, castellate, cells_across
from .style import figure, save

__all__ = ["section", "half_section", "plot_bottle"]

LIQUID, AIR, OUTLINE = "#6baed6", "#eeeeee", "#222222"
MM = 1e3


def section(layout: Layout, along: str = "x") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The kept cells of the vertical section along ``along`` ("x": the row of cells with centres at
    y = dx / 2; "y": the column at x = dx / 2): left edges ``u0`` along that axis (m), bottom edges ``z0`` (m)
    and ``liquid`` (bool, below the rest level), each shape (k,); the cells are squares of side ``layout.dx``."""
    nx, ny, _ = layout.n
    x, y, z = layout.centres()
    if along == "x":
        cut, u = layout.keep[:, ny // 2, :], x
    elif along == "y":
        cut, u = layout.keep[:, :, nx // 2], y
    else:
        raise ValueError(f"along must be 'x' or 'y', got {along!r}")
    k, i = np.nonzero(cut)
    return u[i] - 0.5 * layout.dx, z[k] - 0.5 * layout.dx, k < layout.rest_index


def half_section(layout: Layout) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The r-z half-section of an axisymmetric bottle: ``section(layout, "x")`` for x > 0."""
    u0, z0, liquid = section(layout, "x")
    right = u0 > -1e-3 * layout.dx
    return u0[right], z0[right], liquid[right]


def _cells(ax, u0, z0, liquid, dx: float):
    cells = [Rectangle((MM * a, MM * b), MM * dx, MM * dx) for a, b in zip(u0, z0)]
    ax.add_collection(
        PatchCollection(cells, facecolors=np.where(liquid, LIQUID, AIR), edgecolors="#999999", linewidths=0.4)
    )


def _surface_cut(geometry: BottleGeometry, along: str, offset: float) -> np.ndarray:
    """Segments (k, 2, 2) in (u, z) m of the surface cut by the plane y = offset (along "x") or x = offset."""
    normal = (0.0, 1.0, 0.0) if along == "x" else (1.0, 0.0, 0.0)
    origin = (0.0, offset, 0.0) if along == "x" else (offset, 0.0, 0.0)
    cut = geometry.load_surface().poly.slice(normal=normal, origin=origin)
    axis = 0 if along == "x" else 1
    points, lines, segments, k = cut.points, cut.lines, [], 0
    while k < len(lines):
        ids = lines[k + 1 : k + 1 + lines[k]]
        segments += [(points[a], points[b]) for a, b in zip(ids[:-1], ids[1:])]
        k += lines[k] + 1
    seg = np.array(segments).reshape(-1, 2, 3)
    return seg[:, :, [axis, 2]]


def _levels(ax, geometry: BottleGeometry, layout: Layout):
    ax.axhline(
        MM * geometry.rest_level,
        color="#08519c",
        lw=1.2,
        ls="--",
        label=f"rest level {MM * geometry.rest_level:.4g} mm",
    )
    ax.axhline(MM * layout.top, color="#555555", lw=1.0, ls=":", label=f"mesh top (mouth) {MM * layout.top:.4g} mm")
    ax.axvline(0.0, color="#555555", lw=0.8)
    ax.set_aspect("equal")
    ax.set_ylim(-0.02 * MM * geometry.height, 1.04 * MM * geometry.height)
    ax.set_ylabel("z above the cut (mm)")


def plot_bottle(geometry: BottleGeometry, mesh: MeshPreset, path, title: str = "") -> dict:
    """Draw the wall, the mesh cut(s) and the rest level of ``geometry`` on ``mesh`` to PNG ``path``.

    Returns what was drawn: ``cells`` (kept cells in 3-D), ``dx`` (m), ``section_cells`` (cells drawn),
    ``min_cells_across`` (fewest cells across the bottle at any height), ``top`` (m, mesh top).
    """
    layout = castellate(geometry, mesh)
    dx, R = layout.dx, geometry.body_radius
    across = cells_across(layout.keep)
    views = ("x", "y") if geometry.shape == "surface" else ("r",)
    if len(views) == 1:
        fig = figure(4.6, np.clip(2.0 + 5.0 * geometry.height / R / 3.0, 4.0, 9.0))
    else:  # two panels 2.2 R wide each, at equal aspect
        fig = figure(7.6, np.clip(1.4 + 3.2 * 1.06 * geometry.height / (2.2 * R), 4.0, 9.0))
    axes = fig.subplots(1, len(views), squeeze=False)[0]
    drawn = 0
    for ax, view in zip(axes, views):
        if view == "r":
            u0, z0, liquid = half_section(layout)
            z = np.linspace(0.0, geometry.height, 2001)
            ax.plot(MM * geometry.radius(z), MM * z, color=OUTLINE, lw=1.6, label="profile r(z)")
            if geometry.shape == "profile":
                pts = np.asarray(geometry.profile_points)
                ax.plot(MM * pts[:, 1], MM * pts[:, 0], "o", ms=2.5, color="#d62728", label="CSV rows")
            ax.set_xlim(-0.05 * MM * R, 1.45 * MM * R)
            ax.set_xlabel("r (mm), the axis at 0")
        else:
            u0, z0, liquid = section(layout, view)
            ax.add_collection(
                LineCollection(MM * _surface_cut(geometry, view, 0.5 * dx), colors=OUTLINE, lw=1.6, label="surface")
            )
            ax.set_xlim(-1.1 * MM * R, 1.1 * MM * R)
            ax.set_xlabel(f"{view} (mm), {'away from the wheel' if view == 'x' else 'along the motion'}")
            ax.set_title(f"section at {'y' if view == 'x' else 'x'} = {MM * 0.5 * dx:.3g} mm", fontsize=8)
        _cells(ax, u0, z0, liquid, dx)
        drawn += u0.size
        _levels(ax, geometry, layout)
    axes[-1].legend(loc="upper right", fontsize=7, framealpha=0.9)
    name = title or (Path(geometry.source).name if geometry.source != "geometry" else f"built-in {geometry.shape}")
    fig.suptitle(
        f"{name}\nmesh {mesh.name}: {layout.cells:,} cells of {MM * dx:.3g} mm, ≥ {int(across.min())} across",
        fontsize=8,
    )
    save(fig, path)
    return {
        "cells": layout.cells,
        "dx": dx,
        "section_cells": int(drawn),
        "min_cells_across": int(across.min()),
        "top": layout.top,
    }
