"""Does a robust study (worst case over index times) give a curve for the whole line, and what does it cost?

    .venv/bin/python benchmarks/studies/envelope.py [--workdir DIR] [--out benchmarks/results/envelope]
        [--stages study points worst speedup]

Stages (each resumable: the study is a Snakemake workflow, every other run is cached as JSON under
``--workdir``/results/envelope-bench/ and skipped when there):

1. ``study``: the robust study, ``config/robust.yaml`` over the default study (t_f x 0.9-1.1 x rest level
   20-30 mm, worst ratio to the modified sine); its outputs are copied to ``--out``, its wall time and
   interFoam runs to ``study_wall.json``; the robust optimum (``optimum.csv``, ``optimum.json``) is the study's
   own: the front's least worst H2 ratio with a worst H1 ratio of at most 1.
2. ``points``: the modified sine, the point-design optimum (``benchmarks/results/cfd_study_optimum.csv``)
   and the robust optimum at every point of t_f x {0.9, 1.0, 1.1} x rest level {20, 25, 30} mm on
   ``smoke`` (``points.csv``, ``envelope.png``, with each curve's ratio to the modified sine at every point):
   each curve's worst case against the modified sine's and its worst ratio (``worst.csv``).
3. ``worst``: the modified sine and the robust optimum on ``study`` at the design point and at the robust
   optimum's worst-ratio points on smoke (``worst_study.csv``).
4. ``speedup``: ``sloshopt speedup`` of both optima against the modified sine on ``study``, to 1 % of
   t_f (``speedup.json``: index-time reduction, throughput gain, CFD runs, every probe).

Two runs at a time; each stage writes its files as it ends.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import shutil
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/common.py
from common import RESULTS, ROOT, read_csv, run_logged, snakemake_command, write_csv, write_json  # noqa: E402

SCALES = (0.9, 1.0, 1.1)
LEVELS = (0.020, 0.025, 0.030)
POINT_COLUMNS = ["curve", "t_f_scale", "rest_level_mm", "mesh", "status", "H1_mm", "H2_mm", "H1_ratio", "H2_ratio"]
WORST_COLUMNS = [
    "curve",
    "worst_H1_mm",
    "worst_H1_at",
    "worst_H2_mm",
    "worst_H2_at",
    "all_ok",
    "design_H1_mm",
    "design_H2_mm",
    "worst_H1_vs_ms",
    "worst_H2_vs_ms",
    "design_H1_vs_ms",
    "design_H2_vs_ms",
    "worst_H1_ratio",
    "worst_H1_ratio_at",
    "worst_H2_ratio",
    "worst_H2_ratio_at",
]


def default_settings():
    import yaml
    from sloshopt.study.config import StudySettings

    return StudySettings.from_config(yaml.safe_load((ROOT / "config" / "config.yaml").read_text()))


def curves(work: Path, out: Path) -> dict:
    from sloshopt.curves.curve import read_curve_csv
    from sloshopt.curves.standard import standard_curve

    found = {
        "modified-sine": standard_curve("modified-sine"),
        "point optimum": read_curve_csv(RESULTS / "cfd_study_optimum.csv"),
    }
    robust = out / "optimum.csv"
    if robust.exists():
        found["robust optimum"] = read_curve_csv(robust)
    return found


def evaluate_at(jobs: list[tuple], cache: Path) -> dict:
    """(curve name, Curve, OperatingPoint, mesh) jobs -> Result, each cached as JSON (named by the curve's
    samples too); two at a time."""
    from sloshopt.evaluators.base import read_result, write_result

    settings = default_settings()
    cache.mkdir(parents=True, exist_ok=True)

    def one(job):
        name, curve, point, mesh = job
        digest = hashlib.sha1(np.ascontiguousarray(curve.samples).tobytes()).hexdigest()[:8]  # the curve, not its name
        stem = f"{name.replace(' ', '_')}.{digest}.{point.label}.{mesh}"
        path = cache / f"{stem}.json"
        if not path.exists():
            ev = settings.evaluation(mesh, drive=False).at_point(point)
            write_result(ev.new_evaluator().evaluate_one(curve, case_dir=cache / f"{stem}.case"), path)
            print(f"{stem}: done", flush=True)
        return (name, point, mesh), read_result(path)

    with ThreadPoolExecutor(2) as pool:
        return dict(pool.map(one, jobs))


def stage_study(work: Path, out: Path, log: Path) -> None:
    """The robust study (``config/robust.yaml``): its history, front and optimum copied to ``out``, its wall
    time and the interFoam runs of its loop (``study_wall.json``) when this call ran it."""
    study = work / "results" / "cfd-robust"
    done = (study / "report" / "optimum.json").exists()
    cmd = snakemake_command(options=["--rerun-incomplete", "--configfile", str(ROOT / "config" / "robust.yaml")])
    wall = run_logged(cmd, cwd=work, log=log)
    out.mkdir(parents=True, exist_ok=True)
    for name in ("history.csv", "pareto.csv", "reference.csv", "confirm/confirmed.csv", "report/optimum.json"):
        if (study / name).exists():
            shutil.copy2(study / name, out / Path(name).name)
    optimum = json.loads((study / "report" / "optimum.json").read_text())
    shutil.copy2(study / optimum["curve_csv"], out / "optimum.csv")
    if (study / "confirm" / "confirmed.csv").exists():
        write_confirmed_points(study, out / "confirmed_points.csv")
    if not done:
        write_json(out / "study_wall.json", {"wall_s": round(wall), **cfd_runs(study)}, indent=None)


def cfd_runs(study: Path) -> dict:
    """The interFoam runs a study made, counted from its cases (a point's case with an interFoam log; one taken
    from the store of results has none): ``loop_cfd_runs`` (generations, early-stopped ones included),
    ``reference_cfd_runs`` (the reference at each point) and ``stored_runs`` (cases taken from the store)."""

    def count(*patterns: str) -> tuple[int, int]:
        cases = [c for pattern in patterns for c in study.glob(pattern) if (c / "system").is_dir()]
        ran = sum(any(c.glob("log.interFoam*")) for c in cases)
        return ran, sum((c / "sloshopt-stored.txt").exists() for c in cases)

    loop, loop_stored = count("gen*/eval/*.case", "gen*/eval/*.case/*")  # a design-point case, an envelope's points
    reference, reference_stored = count("reference/*/*.case")
    return {"loop_cfd_runs": loop, "reference_cfd_runs": reference, "stored_runs": loop_stored + reference_stored}


def write_confirmed_points(study: Path, path: Path) -> None:
    """Every confirmed curve at every point of the study's envelope on its confirmation mesh (from
    ``confirm/eval/<slot>.json``): what the worst case is made of."""
    from sloshopt.evaluators.base import read_result

    rows = []
    for row in read_csv(study / "confirm" / "confirmed.csv"):
        for p in read_result(study / "confirm" / "eval" / f"{row['slot']}.json").info.points:
            rows.append(
                {
                    "slot": row["slot"],
                    "id": row["id"],
                    "t_f_scale": p.t_f_scale,
                    "rest_level_mm": "" if p.rest_level is None else f"{1e3 * p.rest_level:g}",
                    "status": p.status,
                    "H1_mm": f"{1e3 * p.H1:.3f}",
                    "H2_mm": f"{1e3 * p.H2:.3f}",
                }
            )
    write_csv(path, ["slot", "id", "t_f_scale", "rest_level_mm", "status", "H1_mm", "H2_mm"], rows)


def point_rows(results: dict) -> list[dict]:
    """The ``POINT_COLUMNS`` rows (mm) of ``evaluate_at``'s results, with each curve's ratio to the modified
    sine's at the same point and mesh."""
    rows = []
    for (n, p, m), r in results.items():
        ms = results[("modified-sine", p, m)]
        rows.append(
            {
                "curve": n,
                "t_f_scale": p.t_f_scale,
                "rest_level_mm": f"{1e3 * p.rest_level:g}",
                "mesh": m,
                "status": str(r.status),
                "H1_mm": f"{1e3 * r.H1:.3f}",
                "H2_mm": f"{1e3 * r.H2:.3f}",
                "H1_ratio": f"{r.H1 / ms.H1:.4f}",
                "H2_ratio": f"{r.H2 / ms.H2:.4f}",
            }
        )
    return rows


def stage_points(work: Path, out: Path) -> list[dict]:
    from sloshopt.study.envelope import OperatingPoint

    cs = curves(work, out)
    points = [OperatingPoint(s, h) for s in SCALES for h in LEVELS]
    results = evaluate_at(
        [(n, c, p, "smoke") for n, c in cs.items() for p in points], work / "results" / "envelope-bench"
    )
    rows = point_rows(results)
    write_csv(out / "points.csv", POINT_COLUMNS, rows)
    write_csv(out / "worst.csv", WORST_COLUMNS, worst_rows(rows))
    plot_points(rows, out / "envelope.png")
    return rows


def worst_rows(rows: list[dict]) -> list[dict]:
    """Per curve: its worst H1 and H2 over the points (and where), its design-point values, each against
    the modified sine's (its own worst case; at the design point)."""
    out = {}
    for name in dict.fromkeys(r["curve"] for r in rows):
        sel = [r for r in rows if r["curve"] == name]
        h1 = max(sel, key=lambda r: float(r["H1_mm"]))
        h2 = max(sel, key=lambda r: float(r["H2_mm"]))
        design = next(r for r in sel if float(r["t_f_scale"]) == 1.0 and float(r["rest_level_mm"]) == 25.0)
        out[name] = {
            "curve": name,
            "worst_H1_mm": h1["H1_mm"],
            "worst_H1_at": f"tf{h1['t_f_scale']}-{h1['rest_level_mm']}mm",
            "worst_H2_mm": h2["H2_mm"],
            "worst_H2_at": f"tf{h2['t_f_scale']}-{h2['rest_level_mm']}mm",
            "all_ok": all(r["status"] == "ok" for r in sel),
            "design_H1_mm": design["H1_mm"],
            "design_H2_mm": design["H2_mm"],
            **worst_ratio(sel),
        }
    ms = out["modified-sine"]
    for r in out.values():
        for key in ("worst_H1", "worst_H2", "design_H1", "design_H2"):
            r[f"{key}_vs_ms"] = f"{float(r[key + '_mm']) / float(ms[key + '_mm']) - 1:+.3f}"
    return list(out.values())


def worst_ratio(rows: list[dict]) -> dict:
    """One curve's largest ratio to the modified sine over its ``rows`` (one per point), each with its point."""
    out = {}
    for key in ("H1", "H2"):
        top = max(rows, key=lambda r: float(r[f"{key}_ratio"]))
        out[f"worst_{key}_ratio"] = top[f"{key}_ratio"]
        out[f"worst_{key}_ratio_at"] = f"tf{top['t_f_scale']}-{top['rest_level_mm']}mm"
    return out


def stage_worst(work: Path, out: Path, rows: list[dict]) -> None:
    """The modified sine and the robust optimum on ``study`` at the design point and at the robust optimum's
    points of largest H1 and H2 ratio on smoke (``worst_study.csv``, with the ratios on study)."""
    from sloshopt.study.envelope import OperatingPoint

    cs = {k: v for k, v in curves(work, out).items() if k != "point optimum"}
    robust = [r for r in rows if r["curve"] == "robust optimum"]
    at = {OperatingPoint(1.0, 0.025)}
    for key in ("H1_ratio", "H2_ratio"):
        top = max(robust, key=lambda r: float(r[key]))
        at.add(OperatingPoint(float(top["t_f_scale"]), float(top["rest_level_mm"]) / 1e3))
    results = evaluate_at(
        [(n, c, p, "study") for n, c in cs.items() for p in sorted(at, key=lambda p: p.label)],
        work / "results" / "envelope-bench",
    )
    write_csv(out / "worst_study.csv", POINT_COLUMNS, point_rows(results))


def stage_speedup(work: Path, out: Path, log: Path) -> None:
    """Both optima's ``sloshopt speedup`` on ``study`` (to 1 % of t_f), side by side; each answer is kept
    in ``speedup.json`` as it ends."""
    path = out / "speedup.json"
    found = json.loads(path.read_text()) if path.exists() else {}
    specs = {
        "point optimum": RESULTS / "cfd_study_optimum.csv",
        "robust optimum": out / "optimum.csv",
    }
    todo = [(name, spec) for name, spec in specs.items() if name not in found and spec.exists()]

    def one(job):
        name, spec = job
        cmd = [
            str(Path(sys.executable).with_name("sloshopt")),
            "speedup",
            str(spec),
            "--evaluator",
            "cfd",
            "--mesh",
            "study",
            "--config",
            str(ROOT / "config" / "config.yaml"),
            "--tol",
            "0.01",
            "--json",
            "--out",
            str(work / "results" / "envelope-bench" / f"speedup-{name.replace(' ', '_')}"),
        ]
        with log.open("a") as fh:
            proc = subprocess.run(cmd, cwd=work, stdout=subprocess.PIPE, stderr=fh, text=True)
        found[name] = json.loads(proc.stdout)
        write_json(path, found)

    with ThreadPoolExecutor(2) as pool:
        list(pool.map(one, todo))
    plot_speedups(found, out)


def plot_speedups(found: dict, out: Path) -> None:
    """``speedup-<optimum>.png``: each optimum's probes on ``study`` against the modified sine's design values."""
    import numpy as np
    from sloshopt.figures.speedup import plot_speedup, probe_rows

    for name, sp in found.items():
        probes = probe_rows(sp["probes"])
        reference = np.array([[sp["design_t_f_s"], sp["reference_H1"], sp["reference_H2"]]])
        plot_speedup(
            sp["design_t_f_s"],
            probes,
            reference,
            sp,
            out / f"speedup-{name.replace(' ', '_')}.png",
            units=sp["units"],
            labels=(name, "modified sine"),
        )


def plot_points(rows: list[dict], path: Path) -> None:
    """H1, H2 on smoke against the index time: one colour per curve, one line style per rest level."""
    from sloshopt.figures.style import figure, save

    fig = figure(11, 4.2)
    axes = [fig.add_subplot(1, 2, k + 1) for k in range(2)]
    levels = list(dict.fromkeys(r["rest_level_mm"] for r in rows))
    styles = dict(zip(levels, ("--", "-", ":")))
    for c, name in enumerate(dict.fromkeys(r["curve"] for r in rows)):
        for level in levels:
            sel = sorted(
                (r for r in rows if r["curve"] == name and r["rest_level_mm"] == level and r["status"] == "ok"),
                key=lambda r: float(r["t_f_scale"]),
            )
            for ax, key in zip(axes, ("H1_mm", "H2_mm")):
                ax.plot(
                    [float(r["t_f_scale"]) for r in sel],
                    [float(r[key]) for r in sel],
                    "o",
                    ls=styles.get(level, "-"),
                    color=f"C{c}",
                    lw=1.1,
                    ms=4,
                    label=f"{name}, rest {level} mm",
                )
    for ax, key in zip(axes, ("H1 (mm)", "H2 (mm)")):
        ax.set_xlabel("index time / design t_f (dwell kept)")
        ax.set_ylabel(f"{key}, smoke")
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=6)
    fig.suptitle("Each curve over the envelope: worst case at the fastest, emptiest point", fontsize=10)
    save(fig, path)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workdir", type=Path, default=ROOT, help="where the study and runs go (a copy of the repository)")
    ap.add_argument("--out", type=Path, default=RESULTS / "envelope")
    ap.add_argument(
        "--stages",
        nargs="+",
        default=["study", "points", "worst", "speedup"],
        choices=["study", "points", "worst", "speedup"],
    )
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    log = args.workdir / "results" / "envelope-bench.log"
    log.parent.mkdir(parents=True, exist_ok=True)
    if "study" in args.stages:
        stage_study(args.workdir, args.out, log)
    rows = stage_points(args.workdir, args.out) if "points" in args.stages else None
    if "worst" in args.stages:
        stage_worst(args.workdir, args.out, rows or stage_points(args.workdir, args.out))
    if "speedup" in args.stages:
        stage_speedup(args.workdir, args.out, log)
    return 0


if __name__ == "__main__":
    sys.exit(main())
