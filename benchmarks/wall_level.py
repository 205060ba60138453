"""Does sampling levels at column centres explain the mesh dependence of H2?

    .venv/bin/python benchmarks/wall_level.py [--curve SPEC] [--meshes study fine]
        [--variant euler] [--t-end 0.8] [--work-dir /tmp/sloshopt-wall-level]

H1 and H2 take the highest column level, and a column's level stands for the
surface at the column's centre: half a cell from the wall in the wall columns.
Where a crest rises steeply towards the wall, the wall itself is higher.  Each
mesh's case (default bottle; ``--curve``: a standard curve's name, universal:...,
or a curve CSV, as ``sloshopt evaluate`` takes) runs serially up to ``--t-end``
with the fields written every 5 ms (``--variant``: the numerics of a
``benchmarks/cfd_numerics.py`` variant; ``euler`` is the shipped case); for every written time from t_r = 0.6 s on,
the level of every column comes from the alpha field, and the level at each
wall face is extrapolated linearly from the wall column and its neighbour on
the opposite side (h_wall = 1.5 h_c - 0.5 h_opposite, exact for a plane).  The
largest of each over the times is added to ``benchmarks/results/wall_level.csv``.
A case that has run (``done`` in its directory) is not run again.
"""

from __future__ import annotations

import argparse
import csv
import shutil
import sys
from pathlib import Path

import numpy as np
from cfd_numerics import apply_variant, variant_mesh

from sloshopt.foam import DEFAULT_BOTTLE, INSTALL_HINT, acceleration, have_interfoam
from sloshopt.foam import levels as lv
from sloshopt.foam.case import RunControl, read_case_spec, write_case
from sloshopt.foam.mesh import PRESETS
from sloshopt.foam.run import run_case
from sloshopt.motion import MotionParams
from sloshopt.specs import resolve_spec

HERE = Path(__file__).resolve().parent
T_R = 0.6  # s, the residual window's start, as in the studies


def wall_levels(h: np.ndarray, kept: np.ndarray) -> np.ndarray:
    """Levels extrapolated to every wall face of the column grid ``h`` (ny, nx); ``kept`` marks real columns."""
    h, kept = np.pad(h, 1), np.pad(kept, 1)  # a ring of no columns, so that np.roll does not wrap onto real ones
    out = []
    for axis in (0, 1):
        for step in (1, -1):
            wall = kept & ~np.roll(kept, -step, axis=axis) & np.roll(kept, step, axis=axis)
            out.append((1.5 * h - 0.5 * np.roll(h, step, axis=axis))[wall])
    return np.concatenate(out)


def residual_maxima(case: Path) -> tuple[float, float]:
    """Largest column level and largest wall-extrapolated level over the written times >= T_R, m."""
    spec = read_case_spec(case)
    reader, times = lv._open_fields(case)
    col = lv._column_of_cells(reader, times, spec)
    nx, ny = spec.n[0], spec.n[1]
    kept = (np.bincount(col, minlength=nx * ny) > 0).reshape(ny, nx)
    best_column = best_wall = -np.inf
    for t in (t for t in times if t >= T_R - 1e-9):
        sums = np.bincount(col, weights=lv._alpha(reader, t, case), minlength=nx * ny)
        h = np.where(kept, sums.reshape(ny, nx) * spec.dx - spec.geometry["rest_level"], 0.0)
        best_column = max(best_column, float(h[kept].max()))
        best_wall = max(best_wall, float(wall_levels(h, kept).max()))
    return best_column, best_wall


def run(curve: str, mesh: str, variant: str, t_end: float, case: Path) -> None:
    if (case / "done").exists():
        return
    shutil.rmtree(case, ignore_errors=True)
    motion = MotionParams()
    table = acceleration.from_curve(resolve_spec(curve).samples, motion, t_end=motion.t_c, dt=1e-3)
    preset = variant_mesh(variant, PRESETS[mesh].cells_per_radius)
    write_case(case, DEFAULT_BOTTLE, preset, table, RunControl(end_time=t_end, write_interval=0.005))
    apply_variant(case, variant)
    outcome = run_case(case, threads=1, wall_limit_s=7200, end_time=t_end)
    if outcome.status != "ok":
        raise SystemExit(f"{case}: interFoam {outcome.status}")
    (case / "done").write_text("ok\n")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--curve", default="modified-sine")
    ap.add_argument("--meshes", nargs="+", default=["study", "fine"], choices=list(PRESETS))
    ap.add_argument("--variant", default="euler", help="a variant of benchmarks/cfd_numerics.py")
    ap.add_argument("--t-end", type=float, default=0.8, help="s; the modified sine's H2 crest is at 0.70 s")
    ap.add_argument("--work-dir", type=Path, default=Path("/tmp/sloshopt-wall-level"))
    ap.add_argument("--out", type=Path, default=HERE / "results" / "wall_level.csv")
    args = ap.parse_args(argv)
    if not have_interfoam():
        print(f"interFoam not found: {INSTALL_HINT}", file=sys.stderr)
        return 2
    rows = []
    for mesh in args.meshes:
        case = args.work_dir / f"{Path(args.curve).stem}-{mesh}-{args.variant}"
        run(args.curve, mesh, args.variant, args.t_end, case)
        column, wall = residual_maxima(case)
        rows.append({"curve": Path(args.curve).stem, "mesh": mesh, "variant": args.variant, "t_window_s": f"{T_R:g}-{args.t_end:g}",
                     "H2_column_mm": round(1e3 * column, 3), "H2_wall_mm": round(1e3 * wall, 3)})
        print(", ".join(f"{k} {v}" for k, v in rows[-1].items()), flush=True)
    new = not args.out.exists()
    with args.out.open("a", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        if new:
            w.writeheader()
        w.writerows(rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
