"""A bottle given as a surface, checked in CFD against linear theory on each mesh: a box.

A box bottle, half-widths ``--a`` across the motion (x) and ``--b`` along it (y), 60 mm
tall, water to 25 mm, under the modified sine at theta_f = 0.01 rad (linear).  The rise at
the middle of the end wall ahead (y = +b, the mean of the two wall faces at x = +-dx/2, from
``foam.levels.wall_face_levels``) oscillates after the move in the modes cos(n pi (y + b) / 2b)
of a rectangular tank (the frame's turning excites modes odd in x, zero there); its
frequency, fitted by ``spectra.fitted_frequency`` over [t_r, t_c], is compared with the
first mode of linear potential flow with capillarity, omega^2 = (g k + sigma k^3 / rho)
tanh(k h), k = pi / 2b (``spectra.tank_mode_frequency``).  One row per mesh goes to
``benchmarks/results/box_tank_frequency.csv`` as each run ends (a (a, b, mesh) already there
is not run again).

    .venv/bin/python benchmarks/validation/box_tank_frequency.py [--a 0.025] [--b 0.015] [--meshes smoke study fine]
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/common.py
from common import RESULTS, append_csv, read_csv  # noqa: E402
from sloshopt.curves.standard import standard_curve  # noqa: E402
from sloshopt.evaluators.cfd import CFDEvaluator, CFDSettings  # noqa: E402
from sloshopt.foam import INSTALL_HINT, have_interfoam  # noqa: E402
from sloshopt.foam.geometry import read_surface  # noqa: E402
from sloshopt.foam.levels import wall_face_levels  # noqa: E402
from sloshopt.foam.mesh import PRESETS  # noqa: E402
from sloshopt.physics.motion import MotionParams  # noqa: E402
from sloshopt.physics.spectra import cylinder_mode_frequency, fitted_frequency, tank_mode_frequency  # noqa: E402

OUT = RESULTS / "box_tank_frequency.csv"
FIELDS = (
    "a_m",
    "b_m",
    "mesh",
    "cells",
    "cells_along_motion",
    "status",
    "f_measured_hz",
    "f_tank_hz",
    "deviation_pct",
    "f_tank_no_capillarity_hz",
    "f_across_hz",
    "f_equal_area_cylinder_hz",
    "H1_mm",
    "H2_mm",
    "wall_time_s",
    "load",
)
DEPTH, HEIGHT, SIGMA = 0.025, 0.060, 0.0728  # m, m, N/m


def run(a: float, b: float, mesh: str, work: Path) -> dict:
    import pyvista as pv

    path = work / "box.stl"
    pv.Box(bounds=(-a, a, -b, b, 0.0, HEIGHT)).triangulate().save(str(path))
    geometry = read_surface(path, DEPTH)
    load = os.getloadavg()[0]
    start = time.time()
    settings = CFDSettings(mesh=mesh, geometry=geometry, work_dir=work / "run", motion=MotionParams(theta_f=0.01))
    r = CFDEvaluator(settings).evaluate([standard_curve("modified-sine")])[0]
    wall = time.time() - start
    t, xy, rise = wall_face_levels(r.info.case_dir)
    middle = np.isclose(xy[:, 1], xy[:, 1].max()) & (np.abs(xy[:, 0]) < geometry.body_radius / 10)
    f = fitted_frequency(t, rise[:, middle].mean(axis=1), 0.6)
    tank = tank_mode_frequency(2 * b, DEPTH, sigma=SIGMA)
    return {
        "a_m": a,
        "b_m": b,
        "mesh": mesh,
        "cells": r.info.cells,
        "cells_along_motion": int(round(2 * b / r.info.dx_m)),
        "status": r.status,
        "f_measured_hz": round(f, 5),
        "f_tank_hz": round(tank, 5),
        "deviation_pct": round(100 * (f / tank - 1), 3),
        "f_tank_no_capillarity_hz": round(tank_mode_frequency(2 * b, DEPTH), 5),
        "f_across_hz": round(tank_mode_frequency(2 * a, DEPTH, sigma=SIGMA), 5),
        "f_equal_area_cylinder_hz": round(cylinder_mode_frequency(float(geometry.radius(DEPTH)), DEPTH), 5),
        "H1_mm": round(1e3 * r.H1, 4),
        "H2_mm": round(1e3 * r.H2, 4),
        "wall_time_s": round(wall, 1),
        "load": round(load, 2),
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--a", type=float, default=0.025, help="half-width across the motion (x), m")
    ap.add_argument("--b", type=float, default=0.015, help="half-width along the motion (y), m")
    ap.add_argument("--meshes", nargs="+", default=["smoke", "study", "fine"], choices=list(PRESETS))
    args = ap.parse_args(argv)
    if not have_interfoam():
        print(f"box_tank_frequency: interFoam is not installed; {INSTALL_HINT}", file=sys.stderr)
        return 2
    done = {(float(r["a_m"]), float(r["b_m"]), r["mesh"]) for r in read_csv(OUT)} if OUT.exists() else set()
    for mesh in args.meshes:
        if (args.a, args.b, mesh) in done:
            print(f"{mesh}: already in {OUT.name}")
            continue
        with tempfile.TemporaryDirectory(prefix="box-tank-") as work:
            row = run(args.a, args.b, mesh, Path(work))
        append_csv(OUT, FIELDS, [row])
        print(
            f"{mesh}: {row['cells_along_motion']} cells along the motion, {row['f_measured_hz']:.4f} Hz against "
            f"{row['f_tank_hz']:.4f} Hz ({row['deviation_pct']:+.2f} %), {row['wall_time_s']:.0f} s"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
