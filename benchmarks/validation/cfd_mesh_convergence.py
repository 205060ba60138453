"""Mesh convergence of the CFD evaluator: H1, H2 and wall time per preset, for several curves.

Runs each curve on the default bottle with each preset, serial, one run after
another, and writes ``benchmarks/results/cfd_mesh_convergence.csv`` (a row as
soon as its run ends, so an interrupted benchmark keeps what it has; ``--merge``
keeps the rows of (curve, preset, drive) not run now).  For every curve the
table gives H1, H2 against the finest preset run and, from the three finest
meshes, a Richardson estimate of the mesh-converged value (cell sizes in a
ratio that is not constant: the observed order p solves
(f2 - f1) / (f3 - f2) = (h1^p - h2^p) / (h2^p - h3^p); none when the three do
not converge monotonically or p falls outside [0.8, 4], the range of the schemes'
formal orders, where the meshes are not yet in the asymptotic range).

    .venv/bin/python benchmarks/validation/cfd_mesh_convergence.py [--curves modified-sine cycloidal modified-trapezoid]
        [--presets smoke study fine] [--geometry bottle|cylinder] [--drive acceleration|moving-mesh]
        [--merge | --report] [--work-dir DIR] [--out CSV]

Goal (README, "Mesh convergence"): ``study`` within 5 % of the finest mesh in H1
and H2, at <= 120 s wall per evaluation, serial.  ``load`` is the machine's
1-minute load average when the run started (2 cores: above 1.5 the wall time is
an upper bound).
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path

from scipy.optimize import brentq
from sloshopt.curves.standard import standard_curve
from sloshopt.evaluators.cfd import CFDEvaluator, CFDSettings
from sloshopt.foam import DEFAULT_BOTTLE, INSTALL_HINT, cylinder, have_interfoam
from sloshopt.foam.mesh import PRESETS

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/common.py
from common import RESULTS, read_csv, write_csv  # noqa: E402

# the columns filled from the other rows of a group (curve, drive, geometry): against the finest mesh, Richardson
COMPARISONS = ("h1_vs_finest_pct", "h2_vs_finest_pct", "h1_richardson_mm", "h2_richardson_mm", "h1_order", "h2_order")
FIELDS = (
    "curve",
    "preset",
    "drive",
    "geometry",
    "cells",
    "dx_mm",
    "H1_mm",
    "H2_mm",
    "status",
    "wall_time_s",
    "load",
    "volume_drift",
    *COMPARISONS,
)
ORDER = {name: k for k, name in enumerate(PRESETS)}


def richardson(h: list[float], f: list[float]) -> tuple[float, float]:
    """Mesh-converged estimate and observed order from three (cell size, value) pairs, h1 > h2 > h3;
    (NaN, order or NaN) if not monotone or the order is outside [0.8, 4]."""
    (h1, h2, h3), (f1, f2, f3) = h, f
    if not all(map(math.isfinite, f)) or (f2 - f1) * (f3 - f2) <= 0:
        return math.nan, math.nan
    ratio = (f2 - f1) / (f3 - f2)

    def gap(p):
        return (h1**p - h2**p) / (h2**p - h3**p) - ratio

    try:
        p = brentq(gap, 0.05, 8.0)
    except ValueError:  # no order in (0.05, 8)
        return math.nan, math.nan
    if not 0.8 <= p <= 4.0:
        return math.nan, p
    return f3 + (f3 - f2) * h3**p / (h2**p - h3**p), p


def _compare_and_write(rows: list, out: Path) -> None:
    """Sort rows (curve, drive, coarse to fine), fill the differences to the finest and the Richardson
    estimate per (curve, drive, geometry), write the CSV."""
    rows.sort(key=lambda r: (r["curve"], r["drive"] != "acceleration", r["drive"], ORDER.get(r["preset"], 9)))
    groups: dict = {}
    for r in rows:
        for k in COMPARISONS:
            r[k] = ""
        if r["status"] == "ok":
            groups.setdefault((r["curve"], r["drive"], r["geometry"]), []).append(r)
    for group in groups.values():
        finest = group[-1]
        for r in group[:-1]:
            for q in ("1", "2"):
                r[f"h{q}_vs_finest_pct"] = round(100 * (r[f"H{q}_mm"] / finest[f"H{q}_mm"] - 1), 2)
        if len(group) >= 3:
            last3 = group[-3:]
            for q in ("1", "2"):
                est, order = richardson([float(r["dx_mm"]) for r in last3], [r[f"H{q}_mm"] for r in last3])
                finest[f"h{q}_richardson_mm"] = "" if math.isnan(est) else round(est, 3)
                finest[f"h{q}_order"] = "" if math.isnan(order) else round(order, 2)
    write_csv(out, FIELDS, rows)


def _read(out: Path) -> list[dict]:
    rows = [{k: r.get(k) or "" for k in FIELDS} for r in read_csv(out)]
    for r in rows:
        for k in ("H1_mm", "H2_mm"):
            r[k] = float(r[k]) if r[k] else math.nan
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--curves", nargs="+", default=["modified-sine", "cycloidal", "modified-trapezoid"])
    ap.add_argument("--presets", nargs="+", default=["smoke", "study", "fine"], choices=list(PRESETS))
    ap.add_argument("--geometry", choices=("bottle", "cylinder"), default="bottle")
    ap.add_argument("--work-dir", default="/tmp/sloshopt-cfd-convergence")
    ap.add_argument("--out", default=str(RESULTS / "cfd_mesh_convergence.csv"))
    ap.add_argument("--wall-limit", type=float, default=7200.0)
    ap.add_argument(
        "--drive",
        choices=("acceleration", "moving-mesh"),
        default="acceleration",
        help="moving-mesh: cross-check of the body-acceleration input (rows keyed by preset and drive)",
    )
    ap.add_argument(
        "--report", action="store_true", help="run nothing: recompute the comparisons of --out, print and rewrite it"
    )
    ap.add_argument("--merge", action="store_true", help="keep the rows of --out not run now")
    args = ap.parse_args(argv)
    if not have_interfoam():
        print(f"interFoam not found: {INSTALL_HINT}", file=sys.stderr)
        return 2
    geometry = DEFAULT_BOTTLE if args.geometry == "bottle" else cylinder(height=0.075)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    if args.report:
        args.merge, args.presets = True, []
    todo = {(c, p, args.drive, args.geometry) for c in args.curves for p in args.presets}
    rows = (
        [r for r in _read(out) if (r["curve"], r["preset"], r["drive"], r["geometry"]) not in todo]
        if args.merge and out.exists()
        else []
    )
    _compare_and_write(rows, out)
    stamp = time.strftime("%Y%m%dT%H%M%S")
    for name in args.curves:
        for mesh in args.presets:
            settings = CFDSettings(
                mesh=mesh,
                geometry=geometry,
                wall_limit_s=args.wall_limit,
                drive=args.drive,
                work_dir=Path(args.work_dir) / f"{stamp}-{name}-{mesh}-{args.drive}",
            )
            load = os.getloadavg()[0]
            r = CFDEvaluator(settings).evaluate([standard_curve(name)])[0]
            drift = r.info.volume_drift
            rows.append(
                {
                    "curve": name,
                    "preset": mesh,
                    "drive": args.drive,
                    "geometry": args.geometry,
                    "cells": r.info.cells,
                    "dx_mm": round(1e3 * (math.nan if r.info.dx_m is None else r.info.dx_m), 4),
                    "H1_mm": round(1e3 * r.H1, 3),
                    "H2_mm": round(1e3 * r.H2, 3),
                    "status": r.status,
                    "wall_time_s": r.info.wall_time_s,
                    "load": round(load, 2),
                    "volume_drift": "" if drift is None or not math.isfinite(drift) else f"{drift:.2e}",
                }
            )
            _compare_and_write(rows, out)
            print(
                f"{name} {mesh}: {r.status} H1 {1e3 * r.H1:.3f} H2 {1e3 * r.H2:.3f} mm, "
                f"{r.info.wall_time_s} s {r.message}",
                flush=True,
            )
    print(" | ".join(FIELDS))
    for row in rows:
        print(" | ".join(str(row[f]) for f in FIELDS))
    print(f"\nwritten {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
