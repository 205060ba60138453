"""Wall time of a CFD evaluation with the C library's allocator and with tcmalloc preloaded.

interFoam builds and frees temporary fields many times in every time step, so the
allocator is part of the cost of a step.  This benchmark runs each curve on the
default bottle, serial, through the evaluator with the C library's malloc and with
gperftools' tcmalloc preloaded (``LD_PRELOAD``, Debian: ``libtcmalloc-minimal4``),
in pairs one right after the other with the order alternating from pair to pair, so
that the slow drift of this machine's speed falls on both sides.  It records H1, H2
(they must be identical: the allocator changes no arithmetic) and the wall times in
``benchmarks/results/foam_allocator.csv``, a row
as soon as a run ends.

    .venv/bin/python benchmarks/speed/foam_allocator.py [--curves modified-sine modified-trapezoid ...]
        [--mesh study] [--out CSV] [--work-dir DIR]

``load`` is the 1-minute load average when the run started (2 cores: a run alone
shows about 1.0 after the first minute; above 1.5 another process shared the cores).
"""

from __future__ import annotations

import argparse
import ctypes.util
import os
import sys
import time
from pathlib import Path

from sloshopt.curves.standard import standard_curve
from sloshopt.evaluators.cfd import CFDEvaluator, CFDSettings
from sloshopt.foam import INSTALL_HINT, have_interfoam

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/common.py
from common import RESULTS, append_csv, write_csv  # noqa: E402

FIELDS = ("curve", "mesh", "allocator", "pair", "status", "H1_mm", "H2_mm", "wall_time_s", "solver_s", "load")
CURVES = ("modified-sine", "modified-trapezoid", "gutman-f5", "cycloidal", "poly5")
TCMALLOC = ctypes.util.find_library("tcmalloc_minimal")


def evaluate(curve: str, mesh: str, allocator: str, work_dir: Path) -> dict:
    """One evaluation with ``allocator`` ('system' or 'tcmalloc') as the tools' malloc (the evaluator's
    tools inherit this process's environment)."""
    if allocator == "system":
        os.environ.pop("LD_PRELOAD", None)
    else:
        os.environ["LD_PRELOAD"] = TCMALLOC
    settings = CFDSettings(mesh=mesh, wall_limit_s=3600, work_dir=work_dir)
    load = os.getloadavg()[0]
    r = CFDEvaluator(settings).evaluate([standard_curve(curve)])[0]
    return {
        "curve": curve,
        "mesh": mesh,
        "allocator": allocator,
        "status": r.status,
        "H1_mm": round(1e3 * r.H1, 4),
        "H2_mm": round(1e3 * r.H2, 4),
        "wall_time_s": r.info.wall_time_s,
        "solver_s": (r.info.steps or {}).get("log.interFoam"),
        "load": round(load, 2),
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--curves", nargs="+", default=list(CURVES))
    ap.add_argument("--mesh", default="study")
    ap.add_argument("--out", default=str(RESULTS / "foam_allocator.csv"))
    ap.add_argument("--work-dir", default="/tmp/sloshopt-foam-allocator")
    args = ap.parse_args(argv)
    if not have_interfoam():
        print(f"interFoam not found: {INSTALL_HINT}", file=sys.stderr)
        return 2
    if TCMALLOC is None:
        print("tcmalloc is not installed (Debian: apt-get install libtcmalloc-minimal4)", file=sys.stderr)
        return 2
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    write_csv(out, FIELDS, [])
    stamp = time.strftime("%Y%m%dT%H%M%S")
    for pair, curve in enumerate(args.curves):
        order = ("system", "tcmalloc") if pair % 2 == 0 else ("tcmalloc", "system")
        runs = {}
        for allocator in order:
            row = evaluate(curve, args.mesh, allocator, Path(args.work_dir) / f"{stamp}-{curve}-{allocator}")
            runs[allocator] = row
            append_csv(out, FIELDS, [{**row, "pair": pair}])
        a, b = runs["system"], runs["tcmalloc"]
        same = (a["H1_mm"], a["H2_mm"]) == (b["H1_mm"], b["H2_mm"])
        print(
            f"{curve} on {args.mesh}: H1 {b['H1_mm']} H2 {b['H2_mm']} mm ({'identical' if same else 'DIFFERENT'}); "
            f"wall {a['wall_time_s']} s -> {b['wall_time_s']} s "
            f"({b['wall_time_s'] / a['wall_time_s']:.3f} x)",
            flush=True,
        )
    print(f"written {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
