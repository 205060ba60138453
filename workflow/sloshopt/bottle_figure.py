"""A figure of the bottle as the CFD sees it: profile, castellated mesh cut, rest level.

``sloshopt plot --bottle PATH`` draws it so that a user can check that a
profile CSV came out right before spending CPU on it.  The cut is the r-z
half-section of the castellated mesh through the row of cells next to the axis
(cell centres at y = dx / 2, x > 0): exactly the cells ``foam.mesh.castellate``
keeps and topoSet selects, liquid below the rest level shaded.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.collections import PatchCollection
from matplotlib.patches import Rectangle

from .foam.geometry import BottleGeometry
from .foam.mesh import Layout, MeshPreset, castellate
from .plots import _figure, _save

__all__ = ["half_section", "plot_bottle"]

LIQUID, AIR, OUTLINE = "#6baed6", "#eeeeee", "#222222"


def half_section(layout: Layout) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The kept cells of the r-z half-section: left edges ``x0`` (m), bottom edges ``z0`` (m) and
    ``liquid`` (bool, below the rest level), each shape (k,); the cells are squares of side ``layout.dx``."""
    nx, ny, _ = layout.n
    x, _, z = layout.centres()
    row = layout.keep[:, ny // 2, nx // 2:]  # (nz, nx / 2): x > 0
    k, i = np.nonzero(row)
    x0 = x[nx // 2 + i] - 0.5 * layout.dx
    z0 = z[k] - 0.5 * layout.dx
    return x0, z0, k < layout.rest_index


def plot_bottle(geometry: BottleGeometry, mesh: MeshPreset, path, title: str = "") -> dict:
    """Draw the profile, the mesh cut and the rest level of ``geometry`` on ``mesh`` to PNG ``path``.

    Returns what was drawn: ``cells`` (kept cells in 3-D), ``dx`` (m), ``section_cells``,
    ``min_cells_across`` (fewest cells across a diameter at any height), ``top`` (m, mesh top).
    """
    layout = castellate(geometry, mesh)
    x0, z0, liquid = half_section(layout)
    dx = layout.dx
    z = np.linspace(0.0, geometry.height, 2001)
    r = geometry.radius(z)
    across = layout.keep[:, layout.n[1] // 2, :].sum(axis=1)

    height_in = np.clip(2.0 + 5.0 * geometry.height / geometry.body_radius / 3.0, 4.0, 9.0)
    fig = _figure(4.6, height_in)
    ax = fig.add_subplot()
    mm = 1e3
    cells = [Rectangle((mm * a, mm * b), mm * dx, mm * dx) for a, b in zip(x0, z0)]
    ax.add_collection(PatchCollection(cells, facecolors=np.where(liquid, LIQUID, AIR), edgecolors="#999999",
                                      linewidths=0.4))
    ax.plot(mm * r, mm * z, color=OUTLINE, lw=1.6, label="profile r(z)")
    if geometry.shape == "profile":
        pts = np.asarray(geometry.profile_points)
        ax.plot(mm * pts[:, 1], mm * pts[:, 0], "o", ms=2.5, color="#d62728", label="CSV rows")
    ax.axhline(mm * geometry.rest_level, color="#08519c", lw=1.2, ls="--",
               label=f"rest level {mm * geometry.rest_level:.4g} mm")
    ax.axhline(mm * layout.top, color="#555555", lw=1.0, ls=":", label=f"mesh top (mouth) {mm * layout.top:.4g} mm")
    ax.axvline(0.0, color="#555555", lw=0.8)
    ax.set_aspect("equal")
    ax.set_xlim(-0.05 * mm * geometry.body_radius, 1.45 * mm * geometry.body_radius)
    ax.set_ylim(-0.02 * mm * geometry.height, 1.04 * mm * geometry.height)
    ax.set_xlabel("r (mm), the axis at 0")
    ax.set_ylabel("z above the cut (mm)")
    ax.legend(loc="upper right", fontsize=7, framealpha=0.9)
    name = title or (Path(geometry.profile).name if geometry.profile else f"built-in {geometry.shape}")
    ax.set_title(f"{name}\nmesh {mesh.name}: {layout.cells:,} cells of {mm * dx:.3g} mm, "
                 f"≥ {int(across.min())} across", fontsize=8)
    _save(fig, path)
    return {"cells": layout.cells, "dx": dx, "section_cells": int(x0.size), "min_cells_across": int(across.min()),
            "top": layout.top}
