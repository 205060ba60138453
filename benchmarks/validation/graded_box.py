"""Does a box graded towards the wall keep the `study` mesh's H2 with fewer cells?

The idea it tests: H2 is a crest at the wall, so cells of the `study` size in a band
along the wall and coarser ones in the middle might keep H2 at a fraction of the
cost.  Each variant writes the evaluator's `study` case for a standard curve, then
replaces the blockMesh box's uniform cells in x and y by three graded runs: a band of
``band`` study cells (1.667 mm) at each wall and ``middle`` cells over the rest
(still an axis-aligned hex grid, which v1912 runs; z stays uniform, so the rest level
stays on a cell face).  The shipped monitors assume uniform cells, so H1 and H2 are
taken from the alpha fields written every 5 ms: column levels (sum of alpha dz) and,
at every wall face, the level extrapolated linearly from the wall column and its
neighbour with their actual widths, capped at the column's top (the evaluator's rule
on uniform cells).  The uniform variant also gives the monitors' values, the check of
this extraction.  A row per run is appended to ``--out``.

    .venv/bin/python benchmarks/validation/graded_box.py [--curve modified-sine] [--variants uniform band5 band6]
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/common.py
from common import RESULTS, append_csv  # noqa: E402

# name: (study cells in each wall band, cells across the middle); None: the study box as shipped
VARIANTS = {"uniform": None, "band5": (5, 16), "band6": (6, 12)}
FIELDS = (
    "curve",
    "variant",
    "band_mm",
    "middle_cell_mm",
    "cells",
    "status",
    "steps",
    "solver_s",
    "H1_mm",
    "H2_mm",
    "H1_monitors_mm",
    "H2_monitors_mm",
    "load",
)


def grade_box(case_dir: Path, study_cells: int, band: int, middle: int) -> None:
    """Rewrite the case's blockMeshDict: in x and y, ``band`` of its ``study_cells`` uniform cells at each wall
    and ``middle`` cells across the rest."""
    fraction = band / study_cells
    runs = f"(({fraction:.8g} {band} 1) ({1 - 2 * fraction:.8g} {middle} 1) ({fraction:.8g} {band} 1))"
    path = case_dir / "system/blockMeshDict"
    text, n = re.subn(
        r"\((\d+) (\d+) (\d+)\) simpleGrading \(1 1 1\)",
        lambda m: f"({2 * band + middle} {2 * band + middle} {m.group(3)}) simpleGrading ({runs} {runs} 1)",
        path.read_text(),
    )
    if n != 1:
        raise ValueError(f"{path}: no uniform block to grade")
    path.write_text(text)


def cell_widths(centres: np.ndarray, start: float) -> np.ndarray:
    """Widths of cells given their sorted centres and the first face."""
    faces = [start]
    for c in centres:
        faces.append(2 * c - faces[-1])
    return np.diff(faces)


def field_levels(case_dir: Path, radius: float, rest_level: float, t_r: float) -> tuple[float, float]:
    """H1, H2 (m) from the written alpha fields of a castellated case on any tensor-product grid."""
    from sloshopt.foam import levels

    reader, times = levels._open_fields(case_dir)
    reader.set_active_time_value(times[0])
    mesh = reader.read()["internalMesh"]
    c = mesh.cell_centers().points
    volume = mesh.compute_cell_sizes(length=False, area=False)["Volume"]
    xs, ix = np.unique(np.round(c[:, 0], 9), return_inverse=True)
    ys, iy = np.unique(np.round(c[:, 1], 9), return_inverse=True)
    dz = np.diff(np.unique(np.round(c[:, 2], 9)))[0]
    nx, ny = xs.size, ys.size
    col = iy * nx + ix
    n_cells = np.bincount(col, minlength=nx * ny)
    area = np.bincount(col, weights=volume / dz, minlength=nx * ny) / np.maximum(n_cells, 1)
    wx, wy = cell_widths(xs, -radius), cell_widths(ys, -radius)
    kept = (n_cells > 0).reshape(ny, nx)
    wall, inner, weight = [], [], []
    for j, i in zip(*np.nonzero(kept)):
        for dj, di in ((0, 1), (0, -1), (1, 0), (-1, 0)):
            jn, i_n, jo, io = j + dj, i + di, j - dj, i - di
            open_side = not (0 <= jn < ny and 0 <= i_n < nx) or not kept[jn, i_n]
            if open_side and 0 <= jo < ny and 0 <= io < nx and kept[jo, io]:
                w_wall, w_in = (wx[i], wx[io]) if di else (wy[j], wy[jo])
                wall.append(j * nx + i)
                inner.append(jo * nx + io)
                weight.append(w_wall / (w_wall + w_in))  # half the wall cell over the centre distance
    wall, inner, weight = np.array(wall), np.array(inner), np.array(weight)
    h = []
    for tv in times:
        level = np.bincount(col, weights=levels._alpha(reader, tv, case_dir) * volume, minlength=nx * ny) / np.maximum(
            area, 1e-30
        )
        face = np.minimum(level[wall] + (level[wall] - level[inner]) * weight, n_cells[wall] * dz)
        h.append(max(level.max(), face.max()) - rest_level)
    h, t = np.array(h), np.array(times)
    return float(h.max()), float(h[t >= t_r - 1e-9].max())


def run(curve: str, variant: str, work_dir: Path) -> dict:
    from sloshopt.curves.standard import standard_curve
    from sloshopt.foam import DEFAULT_BOTTLE, acceleration, levels
    from sloshopt.foam.case import RunControl, write_case
    from sloshopt.foam.mesh import preset
    from sloshopt.foam.run import run_case
    from sloshopt.physics.motion import MotionParams

    case_dir = work_dir / f"{curve}-{variant}"
    shutil.rmtree(case_dir, ignore_errors=True)
    motion, study, t_r = MotionParams(), preset("study"), 0.6
    table = acceleration.from_curve(standard_curve(curve).samples, motion, t_end=motion.t_c, dt=1e-3)
    spec = write_case(case_dir, DEFAULT_BOTTLE, study, table, RunControl(end_time=motion.t_c, write_interval=0.005))
    R, n_study = DEFAULT_BOTTLE.body_radius, 2 * study.cells_per_radius
    dx = 2 * R / n_study
    band_mm = middle_mm = 1e3 * dx
    if VARIANTS[variant]:
        band, middle = VARIANTS[variant]
        grade_box(case_dir, n_study, band, middle)
        band_mm, middle_mm = 1e3 * band * dx, 1e3 * (2 * R - 2 * band * dx) / middle
    load = os.getloadavg()[0]
    outcome = run_case(case_dir, threads=1, wall_limit_s=7200, end_time=motion.t_c, progress=None)
    log = (case_dir / "log.interFoam").read_text()
    row = {
        "curve": curve,
        "variant": variant,
        "band_mm": f"{band_mm:.4g}",
        "middle_cell_mm": f"{middle_mm:.4g}",
        "cells": int(re.search(r"Subset (\d+) of", (case_dir / "log.subsetMesh").read_text()).group(1)),
        "status": outcome.status,
        "steps": len(re.findall(r"^deltaT = ", log, re.MULTILINE)),
        "solver_s": re.findall(r"^ExecutionTime = (\S+)", log, re.MULTILINE)[-1],
        "load": round(load, 2),
        "H1_mm": "",
        "H2_mm": "",
        "H1_monitors_mm": "",
        "H2_monitors_mm": "",
    }
    if outcome.status == "ok":
        H1, H2 = field_levels(case_dir, R, DEFAULT_BOTTLE.rest_level, t_r)
        row.update(H1_mm=f"{1e3 * H1:.3f}", H2_mm=f"{1e3 * H2:.3f}")
        if variant == "uniform":
            m1, m2 = levels.objectives(levels.monitor_series(case_dir, spec), motion.t_c, t_r)
            row.update(H1_monitors_mm=f"{1e3 * m1:.3f}", H2_monitors_mm=f"{1e3 * m2:.3f}")
    return row


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--curve", default="modified-sine")
    ap.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    ap.add_argument("--work-dir", type=Path, default=Path("/tmp/sloshopt-graded-box"))
    ap.add_argument("--out", type=Path, default=RESULTS / "graded_box.csv")
    args = ap.parse_args(argv)
    from sloshopt.foam import INSTALL_HINT, have_interfoam

    if not have_interfoam():
        print(f"graded_box: interFoam not found; {INSTALL_HINT}", file=sys.stderr)
        return 2
    for variant in args.variants:
        t0 = time.time()
        row = run(args.curve, variant, args.work_dir)
        append_csv(args.out, FIELDS, [row])
        print(" ".join(f"{k}={v}" for k, v in row.items()), f"wall={time.time() - t0:.0f}s", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
