"""How far H2 goes down from a study's curve when interFoam itself steers a local search.

The question behind it: is the paper's H2 margin out of reach of mixtures of the
standard curves at this amplitude, or only out of reach of the genetic search and its
model?  From a start curve x (a study's Pareto curve) the search moves in the span of
the standard curves, c(w) = x + sum_k w_k (s_k - x), which keeps S(0) = 0, S(1) = 1
and V = A = 0 at the ends, and lets COBYLA (scipy, derivative-free, with
constraints) minimise CFD's H2 under H1 <= ``--h1-bound-mm`` and min V >= 0.  Every
evaluation is appended to ``OUT.csv`` as it finishes (nothing lost on a stop); the
best feasible curve is written to ``OUT-best.csv`` (``sloshopt evaluate`` takes it)
and the runs are drawn in ``OUT.png`` (``--plot`` redraws it from ``OUT.csv``).

    benchmarks/studies/cfd_polish.py START.csv --h1-bound-mm 14.56 --evaluations 60
    benchmarks/studies/cfd_polish.py START.csv --mesh study --h1-bound-mm 13.93 --evaluations 24

``--out`` defaults to ``benchmarks/results/cfd_polish/MESH`` (``smoke.csv``, ``smoke-best.csv``,
``smoke.png`` for the loop mesh; ``study.*`` with ``--mesh study``); a rerun on a mesh replaces
that mesh's files.
"""

from __future__ import annotations

import argparse
import csv
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/common.py
from common import RESULTS, ROOT, read_csv  # noqa: E402


def directions(start: np.ndarray, max_end_A: float) -> tuple[list[str], np.ndarray]:
    """The standard curves usable as directions (their ends are dwell-rise-dwell) and s_k - x, (K, 4, n)."""
    from sloshopt.curves.standard import standard_curves
    from sloshopt.optimize.genetics import shape_violations

    curves = [c for c in standard_curves(start.shape[-1]) if shape_violations(c.samples, max_end_A)[0, 1] <= 0]
    return [c.name for c in curves], np.stack([c.samples - start for c in curves])


def plot(log_csv: Path, bound: float, out_png: Path) -> None:
    """H1 and H2 of every run of the search, in order, with the H1 bound."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = read_csv(log_csv)
    run = np.array([int(r["run"]) for r in rows])
    H = np.array([[float(r["H1_mm"]), float(r["H2_mm"])] for r in rows])
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
    a1.plot(run, H[:, 0], "o-", ms=3)
    a1.axhline(bound, color="C3", lw=1, label=f"H1 bound {bound:.2f} mm")
    a1.set_ylabel("H1 (mm)")
    a1.legend(fontsize=8)
    ok = H[:, 0] <= bound
    a2.plot(run, H[:, 1], "-", color="0.7", lw=1)
    a2.plot(run[ok], H[ok, 1], "o", ms=3, label="H1 within the bound")
    a2.plot(run[~ok], H[~ok, 1], "x", ms=4, color="C3", label="H1 beyond")
    a2.axhline(H[0, 1], color="k", lw=0.8, ls=":", label=f"start {H[0, 1]:.3f} mm")
    a2.set_xlabel("CFD run")
    a2.set_ylabel("H2 (mm)")
    a2.legend(fontsize=8)
    best = H[ok, 1].min() if ok.any() else np.nan
    fig.suptitle(f"CFD-steered local search (COBYLA): best H2 within the bound {best:.3f} mm", fontsize=10)
    fig.tight_layout()
    fig.savefig(out_png, dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("start", type=Path, help="curve CSV to start from")
    ap.add_argument("--config", type=Path, default=ROOT / "config" / "config.yaml")
    ap.add_argument("--mesh", default=None, help="CFD mesh preset (default: the config's loop mesh)")
    ap.add_argument("--h1-bound-mm", type=float, required=True, help="largest H1 allowed (mm)")
    ap.add_argument("--evaluations", type=int, default=60, help="CFD runs to spend")
    ap.add_argument("--step", type=float, default=0.05, help="COBYLA's first step in each weight")
    ap.add_argument("--workdir", type=Path, default=Path("/tmp/cfd_polish"))
    ap.add_argument(
        "--out",
        type=Path,
        default=None,
        help="OUT: writes OUT.csv, OUT-best.csv, OUT.png (default: benchmarks/results/cfd_polish/MESH)",
    )
    ap.add_argument("--plot", action="store_true", help="run nothing: redraw OUT.png from OUT.csv")
    args = ap.parse_args(argv)

    import yaml
    from sloshopt.study.config import StudySettings

    settings = StudySettings.from_config(yaml.safe_load(args.config.read_text()))
    mesh = args.mesh or settings.cfd.mesh
    if args.out is None:
        args.out = RESULTS / "cfd_polish" / mesh
    if args.plot:
        plot(args.out.with_suffix(".csv"), args.h1_bound_mm, args.out.with_suffix(".png"))
        return 0

    from scipy.optimize import minimize
    from sloshopt.curves.curve import Curve, read_curve_csv, write_curve_csv
    from sloshopt.evaluators.cfd import CFDEvaluator
    from sloshopt.optimize.genetics import DEFAULT_MAX_END_A

    cfd = replace(settings.cfd_settings(mesh), work_dir=args.workdir)
    evaluator = CFDEvaluator(cfd)
    x0 = read_curve_csv(args.start).samples
    names, D = directions(x0, DEFAULT_MAX_END_A)
    bound = args.h1_bound_mm
    args.out.parent.mkdir(parents=True, exist_ok=True)
    log_path = args.out.with_suffix(".csv")
    seen: dict[bytes, tuple[float, float]] = {}
    best = {"H2": np.inf, "samples": None}
    with log_path.open("w", newline="") as fh:
        out = csv.writer(fh)
        out.writerow(["run", "H1_mm", "H2_mm", "min_V", "wall_s", *(f"w_{n}" for n in names)])

        def measure(w: np.ndarray) -> tuple[float, float]:
            key = np.round(w, 12).tobytes()
            if key in seen:
                return seen[key]
            samples = x0 + np.tensordot(w, D, axes=1)
            min_v = float(samples[1].min())
            if len(seen) >= args.evaluations:
                raise StopIteration
            if min_v < 0:  # not a cam curve: no run, COBYLA sees the violated constraint
                seen[key] = (np.nan, np.nan)
            else:
                t0 = time.time()
                r = evaluator.evaluate_one(Curve(samples, f"polish{len(seen)}"), index=len(seen))
                H = (1e3 * r.H1, 1e3 * r.H2) if r.ok else (np.nan, np.nan)
                seen[key] = H
                out.writerow(
                    [
                        len(seen),
                        *(f"{h:.4f}" for h in H),
                        f"{min_v:.4g}",
                        f"{time.time() - t0:.0f}",
                        *(f"{v:.5f}" for v in w),
                    ]
                )
                fh.flush()
                if np.isfinite(H[1]) and H[0] <= bound and H[1] < best["H2"]:
                    best.update(H2=H[1], samples=samples)
                    write_curve_csv(Curve(samples, "polished"), args.out.with_name(f"{args.out.name}-best.csv"))
                print(
                    f"run {len(seen)}: H1 {H[0]:.2f} mm, H2 {H[1]:.3f} mm (best feasible H2 {best['H2']:.3f})",
                    flush=True,
                )
            return seen[key]

        def h2(w):
            H = measure(w)
            return H[1] if np.isfinite(H[1]) else 1e3

        def h1_margin(w):
            H = measure(w)
            return bound - H[0] if np.isfinite(H[0]) else -1e3

        def monotone(w):
            return float((x0 + np.tensordot(w, D, axes=1))[1].min())

        try:
            minimize(
                h2,
                np.zeros(len(D)),
                method="COBYLA",
                constraints=[{"type": "ineq", "fun": monotone}, {"type": "ineq", "fun": h1_margin}],
                options={"rhobeg": args.step, "maxiter": 10 * args.evaluations},
            )
        except StopIteration:
            pass
    plot(log_path, bound, args.out.with_suffix(".png"))
    print(f"{len(seen)} points, best feasible H2 {best['H2']:.3f} mm; log {log_path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
