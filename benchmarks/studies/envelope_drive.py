"""How much worst-case margin do the drive limits leave a robust study? (on the surrogate)

    .venv/bin/python benchmarks/studies/envelope_drive.py [--factors 1.0 1.25 1.5] [--seeds 1 2 3]
        [--budgets 16x7 40x30] [--workdir .] [--out benchmarks/results]

A robust study's objectives are the worst case over the envelope t_f x {0.9, 1.0, 1.1}, and its
drive limits bind at the fastest point (docs/study.md, "An operating envelope").  Each row is
such a study on the surrogate (the dual pendulum: a second per hundred curves, so that budgets
and seeds a CFD study cannot afford are affordable here) under peak |A| <= f x the modified
sine's 5.528 and |J| <= 10 x its 69.47 (``none``: limits no curve reaches), at a budget of
population x generations curves (``16x7``, 112 curves, about the CFD robust study's 104;
``40x30``, 1200) and one seed.  From its Pareto front, in worst-case values against the
modified sine's worst case over the same points: the least H1, the least H2, and the least H2
among the curves with H1 at least 25 % below (the method's margin), and whether one curve is
at once 25 % below in H1 and 50 % below in H2.  Under a limit that no curve keeps at the fastest
point (|A| <= 1.0 x at t_f x 0.9 is 4.48 on the curve, and no standard curve is below 4.75) the
front is empty: the row's ``pareto_size`` is 0.

The studies are Snakemake workflows under ``--workdir``/results/envdrive-* (a rerun reuses
them).  Writes ``envelope_drive.csv`` (one row per limit, budget and seed) and
``envelope_drive.png`` (the fronts, one panel per limit).
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/common.py
from common import RESULTS, ROOT, read_csv, run_logged, snakemake_command, write_csv  # noqa: E402

MS_PEAK_A, MS_PEAK_J, JERK_FACTOR = 5.528, 69.47, 10.0
ENVELOPE = "envelope={t_f_scale: [0.9, 1.0, 1.1]}"
H1_MARGIN, H2_TARGET = 0.25, 0.50
COLUMNS = [
    "limit",
    "max_abs_A",
    "max_abs_J",
    "population",
    "generations",
    "curves",
    "seed",
    "ms_H1_rad",
    "ms_H2_rad",
    "least_H1_vs_ms",
    "least_H2_vs_ms",
    "H2_vs_ms_within_H1_margin",
    "meets_both",
    "pareto_size",
]


def study_name(factor: float | None, population: int, generations: int, seed: int) -> str:
    return f"envdrive-{'none' if factor is None else f'A{factor:g}'}-{population}x{generations}-s{seed}"


def run_study(workdir: Path, factor: float | None, population: int, generations: int, seed: int, log: Path) -> Path:
    """Run (or reuse) one surrogate robust study; its results/<study> folder."""
    study = study_name(factor, population, generations, seed)
    results = workdir / "results" / study
    if (results / "pareto.csv").exists():
        return results
    drive = (
        "{max_abs_A: 1e6, max_abs_J: 1e9}"
        if factor is None
        else f"{{max_abs_A: {round(factor * MS_PEAK_A, 4)}, max_abs_J: {round(JERK_FACTOR * MS_PEAK_J, 2)}}}"
    )
    cmd = snakemake_command(
        [
            "evaluator=surrogate",
            f"study={study}",
            f"population={population}",
            f"generations={generations}",
            f"seed={seed}",
            ENVELOPE,
            f"drive={drive}",
            "speedup={mesh: none}",
        ],
        cores=1,
    )
    try:
        run_logged(cmd, cwd=workdir, log=log)
    except subprocess.CalledProcessError as failed:
        # a limit no curve keeps at the fastest point leaves an empty front, and the report no optimum to show
        if not ((results / "pareto.csv").exists() and not read_csv(results / "pareto.csv")):
            raise RuntimeError(f"{study} failed (exit {failed.returncode}); see {log}") from failed
    return results


def modified_sine(results: Path) -> tuple[float, float]:
    """The modified sine's worst-case H1, H2 (rad) in the study's initial population (NaN when it breaks the
    study's limits and was not evaluated)."""
    pop = {r["id"]: r["parent1"] for r in read_csv(results / "gen000" / "population.csv")}
    row = next(v for v in read_csv(results / "gen000" / "verdicts.csv") if pop[v["id"]] == "modified-sine")
    return float(row["H1"]), float(row["H2"])


def front(results: Path, ms: tuple[float, float]) -> list[tuple[float, float]]:
    """The Pareto front's (H1, H2) as ratios to the modified sine's worst case."""
    return [(float(r["H1"]) / ms[0], float(r["H2"]) / ms[1]) for r in read_csv(results / "pareto.csv")]


def study_row(results: Path, factor: float | None, population: int, generations: int, seed: int) -> dict:
    ms = modified_sine(results)
    pts = front(results, ms)
    inside = [h2 for h1, h2 in pts if h1 <= 1 - H1_MARGIN]
    least = (f"{min(h1 for h1, _ in pts) - 1:+.3f}", f"{min(h2 for _, h2 in pts) - 1:+.3f}") if pts else ("", "")
    return {
        "limit": "none" if factor is None else f"|A| <= {factor:g} x MS, |J| <= {JERK_FACTOR:g} x MS",
        "max_abs_A": "" if factor is None else round(factor * MS_PEAK_A, 4),
        "max_abs_J": "" if factor is None else round(JERK_FACTOR * MS_PEAK_J, 2),
        "population": population,
        "generations": generations,
        "curves": population * generations,
        "seed": seed,
        "ms_H1_rad": f"{ms[0]:.4f}" if pts else "",
        "ms_H2_rad": f"{ms[1]:.4f}" if pts else "",
        "least_H1_vs_ms": least[0],
        "least_H2_vs_ms": least[1],
        "H2_vs_ms_within_H1_margin": f"{min(inside) - 1:+.3f}" if inside else "",
        "meets_both": any(h1 <= 1 - H1_MARGIN and h2 <= 1 - H2_TARGET for h1, h2 in pts),
        "pareto_size": len(pts),
    }


def plot(fronts: dict, out: Path) -> None:
    """One panel per limit: each seed's front (colour) at each budget (solid: the largest), the target corner
    shaded; ``fronts[(limit, curves, seed)]`` = [(H1, H2) ratios]."""
    from sloshopt.figures.style import figure, save

    labels = list(dict.fromkeys(label for label, _, _ in fronts))
    largest = max(curves for _, curves, _ in fronts)
    seeds = sorted({seed for _, _, seed in fronts})
    fig = figure(3.2 * len(labels), 3.6)
    axes = fig.subplots(1, len(labels), sharex=True, sharey=True, squeeze=False)[0]
    for ax, label in zip(axes, labels):
        for (lab, curves, seed), pts in fronts.items():
            if lab == label and pts:
                pts = sorted(pts)
                ax.plot(
                    [p[0] for p in pts],
                    [p[1] for p in pts],
                    "o-" if curves == largest else "o:",
                    ms=3 if curves == largest else 2,
                    color=f"C{seeds.index(seed)}",
                    alpha=1.0 if curves == largest else 0.6,
                    label=f"seed {seed}, {curves} curves",
                )
        if not any(pts for (lab, _, _), pts in fronts.items() if lab == label):
            ax.text(
                0.72, 0.5, "no curve found\nwithin these limits\nat t_f x 0.9", ha="center", va="center", fontsize=8
            )
        ax.fill_between([0, 1 - H1_MARGIN], 0, 1 - H2_TARGET, color="C7", alpha=0.15, label="−25 % H1 and −50 % H2")
        ax.plot([1], [1], "k*", label="modified sine")
        ax.set_title(label, fontsize=8)
        ax.set_xlabel("worst-case H1 / modified sine's")
        ax.set_xlim(0.4, 1.05)
        ax.set_ylim(0, 1.05)
    axes[0].set_ylabel("worst-case H2 / modified sine's")
    axes[0].legend(fontsize=6)
    fig.suptitle(
        "Surrogate robust studies over t_f x 0.9-1.1: worst-case fronts against the modified sine's", fontsize=9
    )
    save(fig, out / "envelope_drive.png")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--factors",
        type=float,
        nargs="+",
        default=[1.0, 1.25, 1.5],
        help="limits on peak |A| as multiples of the modified sine's 5.528 (and 'none' always)",
    )
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--budgets", nargs="+", default=["16x7", "40x30"], help="population x generations")
    ap.add_argument("--workdir", type=Path, default=ROOT, help="repository to run the studies in (default: this one)")
    ap.add_argument("--out", type=Path, default=RESULTS)
    args = ap.parse_args(argv)
    budgets = [tuple(int(n) for n in b.split("x")) for b in args.budgets]
    log = args.workdir / "results" / "envelope_drive.log"  # the studies' Snakemake output (not a result)
    log.parent.mkdir(parents=True, exist_ok=True)
    rows, fronts = [], {}
    for factor in [None, *sorted(args.factors, reverse=True)]:
        for population, generations in budgets:
            for seed in args.seeds:
                results = run_study(args.workdir, factor, population, generations, seed, log)
                row = study_row(results, factor, population, generations, seed)
                rows.append(row)
                print(row, flush=True)
                fronts[(row["limit"], population * generations, seed)] = front(results, modified_sine(results))
    write_csv(args.out / "envelope_drive.csv", COLUMNS, rows)
    plot(fronts, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
