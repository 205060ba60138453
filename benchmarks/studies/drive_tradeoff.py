"""What drive reserve sloshing is worth: the default study under limits on peak |A| (and |J|).

    .venv/bin/python benchmarks/studies/drive_tradeoff.py [--factors 1.0 1.25 1.5] [--jerk-factor 10]
        [--workdir .] [--out benchmarks/results]

For each factor f the default study (``config/config.yaml``, same seed and budget) runs with
``drive: {max_abs_A: f x 5.528}`` (the modified sine's peak |A|) and, with ``--jerk-factor k``,
``max_abs_J: k x 69.47``; ``render: false`` (the pictures do not change the optimum), every loop
run to its end (``early_stop: false``) and the confirmation at the mesh's own step
(``confirm.step_ratio: 1``), so that the rows differ by the limits alone; and
``none`` with limits no curve reaches (peak |A| 1e6: nothing is redrawn or refused); the
report's speed-up is off (``speedup: {mesh: none}``).  Its optimum and the modified sine are
read from the confirmation on the ``study`` mesh.  The studies are Snakemake workflows under
``--workdir``/results/drive-*: a rerun resumes them.

Writes ``drive_tradeoff.csv`` (one row per limit: the limits run replace their rows, the other
rows are kept; ``none`` runs when the file has no row for it or with ``--none``) and
``drive_tradeoff.png``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/common.py
from common import RESULTS, ROOT, read_csv, run_logged, snakemake_command, write_csv  # noqa: E402

MS_PEAK_A, MS_PEAK_J = 5.528, 69.47
COLUMNS = [
    "limit",
    "max_abs_A",
    "max_abs_J",
    "optimum",
    "H1_mm",
    "H2_mm",
    "ms_H1_mm",
    "ms_H2_mm",
    "H1_vs_ms",
    "H2_vs_ms",
    "met_H1_margin",
    "peak_A",
    "peak_J",
    "peak_AV",
    "cfd_runs",
    "wall_s",
]


def study_row(results: Path, label: str, limits: dict, wall_s: float | None) -> dict:
    """The optimum of a finished study (``results`` = results/<study>) against the confirmed modified sine."""
    from sloshopt.curves.curve import read_curve_csv
    from sloshopt.optimize.drive import drive_peaks

    opt = json.loads((results / "report" / "optimum.json").read_text())
    ms = next(r for r in read_csv(results / "confirm" / "confirmed.csv") if r["slot"] == "modified-sine")
    runs = int(read_csv(results / "history.csv")[-1]["evaluations"])
    peaks = drive_peaks(read_curve_csv(results / "report" / "optimum_curve.csv").samples)
    H1, H2, m1, m2 = opt["H1"], opt["H2"], float(ms["H1"]), float(ms["H2"])
    return {
        "limit": label,
        "max_abs_A": limits.get("max_abs_A", ""),
        "max_abs_J": limits.get("max_abs_J", ""),
        "optimum": opt["id"],
        "H1_mm": f"{1e3 * H1:.2f}",
        "H2_mm": f"{1e3 * H2:.2f}",
        "ms_H1_mm": f"{1e3 * m1:.2f}",
        "ms_H2_mm": f"{1e3 * m2:.2f}",
        "H1_vs_ms": f"{H1 / m1 - 1:+.3f}",
        "H2_vs_ms": f"{H2 / m2 - 1:+.3f}",
        "met_H1_margin": opt.get("met", ""),
        "peak_A": f"{peaks['max_abs_A'][0]:.3f}",
        "peak_J": f"{peaks['max_abs_J'][0]:.1f}",
        "peak_AV": f"{peaks['max_AV'][0]:.3f}",
        "cfd_runs": runs,
        "wall_s": "" if wall_s is None else f"{wall_s:.0f}",
    }


def run_limited(workdir: Path, factor: float | None, jerk: float | None, log: Path) -> dict:
    """The default study with peak |A| <= factor x the modified sine's (and |J| <= jerk x), or with no
    limit a curve reaches (``factor`` None: the config's own limits are overridden, not kept)."""
    if factor is None:
        limits, study, label = {}, "drive-none", "none"
        drive = "{max_abs_A: 1e6, max_abs_J: 1e9}"
    else:
        limits = {
            "max_abs_A": round(factor * MS_PEAK_A, 4),
            **({"max_abs_J": round(jerk * MS_PEAK_J, 2)} if jerk else {}),
        }
        study = f"drive-A{factor:g}" + (f"-J{jerk:g}" if jerk else "")
        drive = "{" + ", ".join(f"{k}: {v}" for k, v in limits.items()) + "}"
        label = f"|A| <= {factor:g} x MS" + (f", |J| <= {jerk:g} x MS" if jerk else "")
    cmd = snakemake_command(
        [
            f"study={study}",
            f"drive={drive}",
            "render=false",
            "early_stop=false",
            "confirm={step_ratio: 1}",
            "speedup={mesh: none}",
        ],
        options=["--rerun-incomplete"],
    )
    wall = run_logged(cmd, cwd=workdir, log=log)
    return study_row(workdir / "results" / study, label, limits, wall)


def write_outputs(rows: list[dict], out: Path) -> None:
    from sloshopt.figures.style import figure, save

    write_csv(out / "drive_tradeoff.csv", COLUMNS, rows)
    fig = figure(7.5, 4.8)
    ax = fig.add_subplot()
    for r in rows:
        x = float(r["peak_A"]) / MS_PEAK_A
        ax.scatter([x], [float(r["H2_mm"])], color="C0")
        ax.scatter([x], [float(r["H1_mm"])], color="C1", marker="s")
        short = "no limit" if not r["max_abs_A"] else f"|A| ≤ {float(r['max_abs_A']) / MS_PEAK_A:.3g} ×"
        ax.annotate(short, (x, float(r["H1_mm"])), textcoords="offset points", xytext=(0, 8), ha="center", fontsize=8)
    ax.axhline(float(rows[0]["ms_H2_mm"]), color="C0", ls=":", label="modified sine H2")
    ax.axhline(float(rows[0]["ms_H1_mm"]), color="C1", ls=":", label="modified sine H1")
    ax.scatter([], [], color="C0", label="optimum H2")
    ax.scatter([], [], color="C1", marker="s", label="optimum H1")
    ax.set_xlabel("optimum's peak |A| / modified sine's (5.528)")
    ax.set_ylabel("mm on the study mesh")
    ax.set_title("The default study under drive limits (|J| ≤ 10 × the modified sine's where limited)")
    ax.legend(fontsize=8)
    save(fig, out / "drive_tradeoff.png")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument(
        "--factors",
        type=float,
        nargs="+",
        default=[1.0, 1.25, 1.5],
        help="limits on peak |A| as multiples of the modified sine's 5.528",
    )
    ap.add_argument("--jerk-factor", type=float, default=None, help="also limit peak |J| to this multiple of 69.47")
    ap.add_argument("--none", action="store_true", help="run the unlimited study even when the file has its row")
    ap.add_argument("--workdir", type=Path, default=ROOT, help="repository to run the studies in (default: this one)")
    ap.add_argument("--out", type=Path, default=RESULTS)
    args = ap.parse_args(argv)
    log = args.workdir / "results" / "drive_tradeoff.log"  # the studies' Snakemake output (not a result)
    log.parent.mkdir(parents=True, exist_ok=True)
    path = args.out / "drive_tradeoff.csv"
    kept = {r["limit"]: r for r in read_csv(path)} if path.exists() else {}
    if args.none or "none" not in kept:
        kept["none"] = run_limited(args.workdir, None, None, log)
    for f in args.factors:
        row = run_limited(args.workdir, f, args.jerk_factor, log)
        kept[row["limit"]] = row
        write_outputs(by_limit(kept.values()), args.out)  # each limit's row as soon as it exists
        print(row, flush=True)
    return 0


def by_limit(rows) -> list[dict]:
    """``none`` first, then the limits from the loosest peak |A| down."""
    return sorted(rows, key=lambda r: -float(r["max_abs_A"] or "inf"))


if __name__ == "__main__":
    sys.exit(main())
