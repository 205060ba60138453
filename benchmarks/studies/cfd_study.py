"""The default CFD study (screened, CFD in the loop) against plain NSGA-II on the same CFD budget.

    .venv/bin/python benchmarks/studies/cfd_study.py [--workdir DIR] [--out benchmarks/results]
        [--reuse plain pendulum --reuse-from OLD.json]

Stages (each resumable: the studies are Snakemake workflows, the extra runs are
skipped when their result exists; each stage's figures are written as soon as it ends):

1. ``screened``: the default ``config/config.yaml`` (4 retuned-pendulum seeds, loop
   on the smoke mesh, 148 interFoam runs, Pareto set and modified sine confirmed on
   the study mesh).
2. ``plain``: the paper's plain NSGA-II (standard seeds only) with the same seed, mesh
   and generations (9) at population 16: 144 runs; its optimum (same rule) then run
   on the study mesh.
3. ``pendulum``: the paper's 50 x 36 surrogate study with the pendulum retuned to
   the bottle's first sloshing mode (l = g / omega_1^2); its optimum on the study mesh.

``--reuse`` takes the named stages from an earlier summary (``--reuse-from``) and,
for ``plain``, its Pareto set from ``--out``/cfd_study/plain/pareto.csv, instead of
running them again: for a stage whose code and settings have not changed since.

Writes ``cfd_study.json`` / ``cfd_study.md`` (the comparison table), ``confirm_uncertainty.csv``
(the modified sine's and the optimum's confirmed values with their step error),
``cfd_study_optimum.csv`` (the screened study's optimum as a curve CSV) and
``cfd_study/`` (histories, Pareto sets, confirmation table, report figures).
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/common.py
from common import RESULTS, ROOT, read_csv, run_logged, snakemake_command, write_csv, write_json  # noqa: E402


def run_study(workdir: Path, study: str, config: list[str], log: Path) -> float:
    """Run (or resume) one study in ``workdir``; returns the wall time of this call, s."""
    cmd = snakemake_command([f"study={study}", *config], options=["--rerun-incomplete"])
    return run_logged(cmd, cwd=workdir, log=log)


def study_mesh_result(workdir: Path, name: str, curve_csv: Path) -> dict:
    """H1, H2 (m) of one curve with the CFD evaluator on the study mesh (cached as JSON)."""
    from sloshopt.curves.curve import read_curve_csv
    from sloshopt.evaluators.base import read_result, write_result
    from sloshopt.evaluators.cfd import CFDEvaluator, CFDSettings

    out = workdir / "extra" / f"{name}.json"
    if not out.exists():
        out.parent.mkdir(parents=True, exist_ok=True)
        t0 = time.monotonic()
        result = CFDEvaluator(CFDSettings(mesh="study", wall_limit_s=3600, work_dir=out.parent)).evaluate_one(
            read_curve_csv(curve_csv), case_dir=out.with_suffix(".case")
        )
        result.info.wall_s = time.monotonic() - t0
        write_result(result, out)
    r = read_result(out)
    return {"status": r.status, "H1": r.H1, "H2": r.H2, "wall_s": r.info.wall_s}


def loop_front(results: Path) -> np.ndarray:
    return np.array([[float(r["H1"]), float(r["H2"])] for r in read_csv(results / "pareto.csv")]).reshape(-1, 2)


def front_hypervolume(F: np.ndarray, ref: np.ndarray) -> float:
    """Hypervolume of a loop front ``F`` (n, 2) below ``ref`` (2,) (m²): every point of a Pareto set is feasible."""
    from sloshopt.optimize.nsga import hypervolume

    return hypervolume(F, np.ones(len(F), dtype=bool), ref)


def copy_outputs(results: Path, dest: Path, names: list[str]) -> None:
    """Replace ``dest`` by the study's files ``names`` (nothing of an earlier study is left beside them), without
    the report's ``liquid/`` folder."""
    shutil.rmtree(dest, ignore_errors=True)
    dest.mkdir(parents=True)
    for name in names:
        src = results / name
        if src.is_dir():
            # not the report's ParaView surfaces (17 MB; the pictures of them are copied)
            shutil.copytree(src, dest / name, ignore=shutil.ignore_patterns("liquid"))
        elif src.exists():
            (dest / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / name)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workdir", type=Path, default=ROOT, help="where the studies run (a copy of the repository)")
    ap.add_argument("--out", type=Path, default=RESULTS)
    ap.add_argument("--reuse", nargs="*", default=[], choices=["plain", "pendulum"])
    ap.add_argument("--reuse-from", type=Path, help="the earlier cfd_study.json of --reuse")
    ap.add_argument("--table", action="store_true", help="run nothing: rewrite cfd_study.md from cfd_study.json")
    ap.add_argument(
        "--screened-study",
        default="bench-screened",
        help="the study name of stage 1 (e.g. es-on, the default study early_stop.py ran: it is resumed, "
        "finished, and its wall time is then the one recorded by that run)",
    )
    args = ap.parse_args(argv)
    if args.table:
        write_table(json.loads((args.out / "cfd_study.json").read_text()), args.out / "cfd_study.md")
        return 0
    old = json.loads(args.reuse_from.read_text()) if args.reuse else {}

    out, work = args.out, args.workdir
    out.mkdir(parents=True, exist_ok=True)
    log = out / "cfd_study.log"
    summary_path = out / "cfd_study.json"
    summary = json.loads(summary_path.read_text()) if summary_path.exists() else {}
    for stage in args.reuse:
        summary[stage] = {**old[stage], "reused_from": str(args.reuse_from)}
        if stage == "plain":
            summary.setdefault("wall_s", {})["plain"] = old["wall_s"]["plain"]

    def save():
        write_json(summary_path, summary)

    # 1. the default study
    s_res = work / "results" / args.screened_study
    ran_before = (s_res / "report" / "optimum.json").exists()
    wall = run_study(work, args.screened_study, [], log)
    if not ran_before:
        summary.setdefault("wall_s", {})["screened"] = wall
    copy_outputs(
        s_res,
        out / "cfd_study" / "screened",
        ["history.csv", "pareto.csv", "pareto", "confirm/confirmed.csv", "report", "machine.json"],
    )
    opt = json.loads((s_res / "report" / "optimum.json").read_text())
    shutil.copy2(s_res / opt["curve_csv"], out / "cfd_study_optimum.csv")
    confirmed = {r["slot"]: r for r in read_csv(s_res / "confirm" / "confirmed.csv")}
    ms = confirmed["modified-sine"]
    summary["modified_sine_study_mesh"] = {"H1": float(ms["H1"]), "H2": float(ms["H2"])}
    write_uncertainty(confirmed, opt["id"], out / "confirm_uncertainty.csv")
    # at the study mesh's own step, as the plain and pendulum picks are run (the optimum itself was chosen
    # on the confirmation's zero-step values)
    as_run = {"H1": opt.get("H1_as_run", opt["H1"]), "H2": opt.get("H2_as_run", opt["H2"])}
    summary["screened"] = {
        "optimum": opt,
        "study_mesh": as_run,
        "confirmed": list(confirmed.values()),
        "evaluations_loop": int(read_csv(s_res / "history.csv")[-1]["evaluations"]),
        "evaluations_confirm": len(confirmed),
    }
    save()

    # 2. plain NSGA-II, same budget, mesh and seed
    p_res = work / "results" / "bench-plain"
    if "plain" not in args.reuse:
        run_plain(work, p_res, summary, out, log)
        save()

    # 3. the retuned-pendulum surrogate study's pick
    if "pendulum" not in args.reuse:
        run_pendulum(work, summary, log)
        save()

    # the comparison
    ref = np.array([float(v) for v in json.loads((s_res / "gen000" / "summary.json").read_text())["hv_ref"]])
    fs = loop_front(s_res)
    fp = loop_front(p_res if "plain" not in args.reuse else out / "cfd_study" / "plain")
    summary["loop_smoke"] = {
        "hv_ref": ref.tolist(),
        "screened": {
            "best_H1": float(fs[:, 0].min()),
            "best_H2": float(fs[:, 1].min()),
            "hypervolume": front_hypervolume(fs, ref),
        },
        "plain": {
            "best_H1": float(fp[:, 0].min()),
            "best_H2": float(fp[:, 1].min()),
            "hypervolume": front_hypervolume(fp, ref),
        },
    }
    save()
    write_table(summary, out / "cfd_study.md")
    return 0


UNCERTAINTY = [
    "curve",
    "H1_mm",
    "H2_mm",
    "H1_extrapolated_mm",
    "H2_extrapolated_mm",
    "H1_u_mm",
    "H2_u_mm",
    "id",
    "source",
]
FINEST = ("euler-calpha2-gamg-dt0.3ms", 15)  # cfd_numerics.csv: the modified sine on study, step cap 0.3 ms


def write_uncertainty(confirmed: dict, optimum_id: str, path: Path) -> None:
    """The confirmation's values with their step error (mm): the modified sine and the optimum at the study
    mesh's step, extrapolated to zero step, with the GCI band; and, as a check of the band, the modified sine
    at the finest step taken (``cfd_numerics.csv``, step cap 0.3 ms)."""

    def mm(r, key):
        return f"{1e3 * float(r[key]):.3f}" if r.get(key) else ""

    opt = next(r for r in confirmed.values() if r["id"] == optimum_id and r["slot"] != "modified-sine")
    rows = [
        {
            "curve": name,
            "id": r["id"],
            "source": "confirm/confirmed.csv",
            **{f"{k}_mm": mm(r, k) for k in ("H1", "H2", "H1_extrapolated", "H2_extrapolated", "H1_u", "H2_u")},
        }
        for name, r in (("modified-sine", confirmed["modified-sine"]), ("optimum", opt))
    ]
    numerics = RESULTS / "cfd_numerics.csv"
    finest = next(
        (
            r
            for r in read_csv(numerics)
            if r["case"] == "bottle"
            and r["curve"] == "modified-sine"
            and r["variant"] == FINEST[0]
            and int(r["cells_per_radius"]) == FINEST[1]
        ),
        None,
    )
    if finest is not None:
        rows.append(
            {
                "curve": "modified-sine at a 0.3 ms step",
                "id": "",
                "H1_mm": finest["H1_mm"],
                "H2_mm": finest["H2_mm"],
                "source": f"cfd_numerics.csv ({FINEST[0]})",
            }
        )
    write_csv(path, UNCERTAINTY, rows)


def run_plain(work: Path, p_res: Path, summary: dict, out: Path, log: Path) -> None:
    """Plain NSGA-II, same budget, mesh and seed; its optimum on the study mesh."""
    ran_before = (p_res / "report" / "optimum.json").exists()
    wall = run_study(
        work,
        "bench-plain",
        ["mode=plain", "population=16", "surrogate_seeds={count: 0}", "confirm={mesh: none}", "render=false"],
        log,
    )
    if not ran_before:  # a resumed study's wall time is not the study's
        summary.setdefault("wall_s", {})["plain"] = wall
    copy_outputs(p_res, out / "cfd_study" / "plain", ["history.csv", "pareto.csv", "report/optimum.json"])
    p_opt = json.loads((p_res / "report" / "optimum.json").read_text())
    summary["plain"] = {
        "optimum": p_opt,
        "study_mesh": study_mesh_result(work, "plain-optimum", p_res / p_opt["curve_csv"]),
        "evaluations_loop": int(read_csv(p_res / "history.csv")[-1]["evaluations"]),
    }


def run_pendulum(work: Path, summary: dict, log: Path) -> None:
    """The 50 x 36 surrogate study with the pendulum retuned to the bottle's first mode; its pick on the study mesh."""
    from sloshopt.foam import DEFAULT_BOTTLE
    from sloshopt.physics.pendulum import PendulumParams
    from sloshopt.study.surrogate_seeds import tuned_pendulum

    b = DEFAULT_BOTTLE
    l_tuned = tuned_pendulum(b.mode_wavenumber(b.rest_level), b.rest_level, PendulumParams()).l
    u_res = work / "results" / "bench-pendulum"
    run_study(
        work,
        "bench-pendulum",
        [
            "evaluator=surrogate",
            "mode=plain",
            "generations=50",
            "population=36",
            f"pendulum_l={l_tuned:.6g}",
            "confirm={mesh: none}",
        ],
        log,
    )
    u_opt = json.loads((u_res / "report" / "optimum.json").read_text())
    summary["pendulum"] = {
        "pendulum_l": l_tuned,
        "optimum": u_opt,
        "study_mesh": study_mesh_result(work, "pendulum-optimum", u_res / u_opt["curve_csv"]),
    }


def write_table(s: dict, path: Path) -> None:
    ms = s["modified_sine_study_mesh"]
    rows = [
        ("modified sine", ms["H1"], ms["H2"]),
        (
            f"screened optimum {s['screened']['optimum']['id']} ({s['screened']['optimum']['rule']})",
            s["screened"]["study_mesh"]["H1"],
            s["screened"]["study_mesh"]["H2"],
        ),
        (
            f"plain NSGA-II optimum {s['plain']['optimum']['id']} ({s['plain']['optimum']['rule']})",
            s["plain"]["study_mesh"]["H1"],
            s["plain"]["study_mesh"]["H2"],
        ),
        (
            f"retuned-pendulum surrogate pick {s['pendulum']['optimum']['id']} ({s['pendulum']['optimum']['rule']})",
            s["pendulum"]["study_mesh"]["H1"],
            s["pendulum"]["study_mesh"]["H2"],
        ),
    ]
    confirmed = [r for r in s["screened"]["confirmed"] if r["slot"] != "modified-sine" and r["status"] == "ok"]
    low_h2 = min(confirmed, key=lambda r: float(r["H2"]), default=None)
    bounded = [r for r in confirmed if float(r["H1"]) <= 0.75 * ms["H1"]]
    best_bounded = min(bounded, key=lambda r: float(r["H2"]), default=None)
    for label, r in (
        ("screened, confirmed point with the least H2", low_h2),
        ("screened, least H2 of the confirmed points with H1 at least 25 % below MS", best_bounded),
    ):
        if r is not None:
            rows.append((f"{label} ({r['id']})", float(r["H1"]), float(r["H2"])))
    lines = ["| curve (CFD, study mesh) | H1 (mm) | H2 (mm) | H1 vs MS | H2 vs MS |", "|---|---|---|---|---|"]
    for name, h1, h2 in rows:
        lines.append(
            f"| {name} | {1e3 * h1:.2f} | {1e3 * h2:.2f} | "
            f"{100 * (h1 / ms['H1'] - 1):+.0f} % | {100 * (h2 / ms['H2'] - 1):+.0f} % |"
        )
    ls = s["loop_smoke"]
    lines += [
        "",
        "| loop (smoke mesh) | CFD runs | best H1 (mm) | best H2 (mm) | hypervolume (mm²) |",
        "|---|---|---|---|---|",
    ]
    for k in ("screened", "plain"):
        lines.append(
            f"| {k} | {s[k]['evaluations_loop']} | {1e3 * ls[k]['best_H1']:.2f} | {1e3 * ls[k]['best_H2']:.2f} | "
            f"{1e6 * ls[k]['hypervolume']:.2f} |"
        )
    lines.append(
        f"| screened / plain | | {ls['screened']['best_H1'] / ls['plain']['best_H1']:.3f} | "
        f"{ls['screened']['best_H2'] / ls['plain']['best_H2']:.3f} | "
        f"{ls['screened']['hypervolume'] / max(ls['plain']['hypervolume'], 1e-30):.3f} |"
    )
    path.write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    sys.exit(main())
