"""Cost of a rendered CFD evaluation: seconds and megabytes added by ``--render``.

For each mesh, the modified sine is evaluated rendered (``render.FIELD_SETTINGS``:
fields every ``write_interval``, kept) and, on the ``--plain`` meshes, also plainly
(fields only at the end, case trimmed), one run at a time, serial; then the rendered run's pictures
(``render_instants``, ``frame_strip``) and free-surface series (``surface_series``)
are made.  Wall and CPU seconds (this process and its children: interFoam and
the tools) are recorded, since the machine may be shared; sizes are what stays
on disk.  Writes ``benchmarks/results/render_cost.csv``, one row per run.

    .venv/bin/python benchmarks/speed/render_cost.py [--meshes smoke study] [--plain smoke]
        [--write-intervals 0.01] [--work-dir DIR] [--out CSV]

``--write-intervals 0.005 0.01 0.02`` measures the choice of the interval (on smoke).
The committed CSV: ``--meshes smoke --write-intervals 0.005 0.01 0.02``, then
``--meshes study --plain`` (one study run; its plain reference is the README's
94 s), on a machine shared with four other interFoam runs: compare CPU seconds.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import resource
import shutil
import sys
import time
from pathlib import Path

from sloshopt.curves.standard import standard_curve
from sloshopt.evaluators.cfd import CFDEvaluator, CFDSettings
from sloshopt.figures import offscreen, render
from sloshopt.foam import INSTALL_HINT, have_interfoam

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/common.py
from common import RESULTS, write_csv  # noqa: E402

FIELDS = (
    "mesh",
    "mode",
    "write_interval_s",
    "cells",
    "H1_mm",
    "H2_mm",
    "evaluation_wall_s",
    "evaluation_cpu_s",
    "pictures_wall_s",
    "series_wall_s",
    "case_MB",
    "series_MB",
    "pictures_MB",
    "series_times",
)


def _cpu() -> float:
    """CPU seconds (user + system) of this process and its finished children."""
    return sum(
        getattr(resource.getrusage(who), f)
        for who in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN)
        for f in ("ru_utime", "ru_stime")
    )


def _mb(*paths: Path) -> float:
    total = 0
    for p in paths:
        total += p.stat().st_size if p.is_file() else sum(q.stat().st_size for q in p.rglob("*") if q.is_file())
    return round(total / 1e6, 3)


def _evaluate(mesh: str, work: Path, write_interval: float | None):
    settings = CFDSettings(mesh=mesh, work_dir=work)
    if write_interval is not None:
        settings = dataclasses.replace(settings, **{**render.FIELD_SETTINGS, "write_interval": write_interval})
    t0, c0 = time.perf_counter(), _cpu()
    result = CFDEvaluator(settings).evaluate_one(standard_curve("modified-sine"), case_dir=work / "case")
    return result, time.perf_counter() - t0, _cpu() - c0


def run_one(mesh: str, work: Path, write_interval: float | None) -> dict:
    """One evaluation (plain when ``write_interval`` is None, else rendered); the CSV row."""
    if work.exists():
        shutil.rmtree(work)
    work.mkdir(parents=True)
    result, wall, cpu = _evaluate(mesh, work, write_interval)
    if result.status != "ok":
        raise SystemExit(f"{mesh}: {result.status}: {result.message}")
    row = {
        "mesh": mesh,
        "mode": "plain" if write_interval is None else "rendered",
        "write_interval_s": write_interval or "",
        "cells": result.info.cells,
        "H1_mm": round(result.H1 * 1e3, 3),
        "H2_mm": round(result.H2 * 1e3, 3),
        "evaluation_wall_s": round(wall, 2),
        "evaluation_cpu_s": round(cpu, 2),
        "case_MB": _mb(work / "case"),
    }
    if write_interval is not None:
        offscreen.check_offscreen()
        t0 = time.perf_counter()
        pair = render.render_instants([("modified sine", work / "case", result)], work / "render.png")
        strip = render.frame_strip(work / "case", work / "frames.png", result=result)
        t1 = time.perf_counter()
        pvd = render.surface_series(work / "case", work / "surface.pvd")
        t2 = time.perf_counter()
        row.update(
            pictures_wall_s=round(t1 - t0, 2),
            series_wall_s=round(t2 - t1, 2),
            series_MB=_mb(pvd, pvd.with_suffix("")),
            pictures_MB=_mb(pair, strip),
            series_times=render.read_series_times(pvd).size,
        )
    return row


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--meshes", nargs="+", default=["smoke", "study"])
    ap.add_argument("--plain", nargs="*", default=["smoke"], help="meshes also evaluated without rendering")
    ap.add_argument("--write-intervals", nargs="+", type=float, default=[render.FIELD_SETTINGS["write_interval"]])
    ap.add_argument("--work-dir", default="/tmp/sloshopt-render-cost")
    ap.add_argument("--out", default=str(RESULTS / "render_cost.csv"))
    args = ap.parse_args(argv)
    if not have_interfoam():
        print(f"interFoam is not installed; {INSTALL_HINT}", file=sys.stderr)
        return 2
    rows = []
    for mesh in args.meshes:
        for wi in [None, *args.write_intervals] if mesh in args.plain else args.write_intervals:
            work = Path(args.work_dir) / f"{mesh}-{'plain' if wi is None else f'{wi * 1e3:g}ms'}"
            rows.append(run_one(mesh, work, wi))
            print(", ".join(f"{k} {v}" for k, v in rows[-1].items()), flush=True)
            write_csv(args.out, FIELDS, rows)
    print(f"written {os.path.relpath(args.out)}; pictures and series under {args.work_dir}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
