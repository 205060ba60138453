"""What early stopping saves: the default study without it and with it, same seed, one after the other.

    .venv/bin/python benchmarks/studies/early_stop.py [--workdir DIR] [--out benchmarks/results]

Each arm is the default study (``config/config.yaml``) as a Snakemake workflow under
``--workdir``/results/es-<arm> with ``early_stop`` false (arm ``off``) or true (``on``, the
default); a rerun resumes an arm (its wall time is then kept from the row already written).
The loop's interFoam time (``interfoam_s``) is the sum of the solver's CPU seconds over the
loop runs' results (``genNNN/eval/*.json``; its wall seconds in ``interfoam_wall_s``), the
confirmation's over ``confirm/``; ``loop_wall_s`` runs from the study's first file to its last
generation's summary; the optimum is the study's ``report/optimum.json`` (chosen on the
confirmation's zero-step values, or with ``confirm.step_ratio: 1`` on the values at the mesh's
step; ``optimum_H*_as_run_mm``: at the mesh's step either way).  ``--off-config`` adds settings to
the off arm alone (to run it with a cheaper confirmation, say, when time is short: then compare
the as-run columns).

Writes ``early_stop.csv``, one row per arm (replaced on a rerun), as each arm ends.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/common.py
from common import RESULTS, ROOT, read_csv, run_logged, snakemake_command, write_csv  # noqa: E402

COLUMNS = [
    "arm",
    "cfd_runs",
    "stopped_runs",
    "interfoam_s",
    "wall_s",
    "optimum_H1_mm",
    "optimum_H2_mm",
    "optimum",
    "optimum_H1_as_run_mm",
    "optimum_H2_as_run_mm",
    "interfoam_wall_s",
    "loop_wall_s",
    "confirm_interfoam_s",
    "load",
]


def solver_seconds(jsons, kind: str = "cpu_s") -> float:
    """interFoam seconds summed over evaluation results (JSON files): CPU (``cpu_s``, what the runs cost
    whatever else ran) or wall (``steps``)."""
    total = 0.0
    for path in jsons:
        steps = json.loads(Path(path).read_text()).get(kind) or {}
        total += float(steps.get("log.interFoam", 0.0))
    return total


def arm_row(results: Path, arm: str, wall_s: float | None, load: str) -> dict:
    runs = int(read_csv(results / "history.csv")[-1]["evaluations"])
    stopped = sum(r["status"] == "stopped" for ver in sorted(results.glob("gen*/verdicts.csv")) for r in read_csv(ver))
    opt = json.loads((results / "report" / "optimum.json").read_text())
    summaries = sorted(results.glob("gen*/summary.json"))
    started = min(p.stat().st_mtime for p in results.iterdir())  # its first file (the surrogate seeds)
    return {
        "arm": arm,
        "cfd_runs": runs,
        "stopped_runs": stopped,
        "interfoam_s": f"{solver_seconds(results.glob('gen*/eval/*.json')):.0f}",
        "interfoam_wall_s": f"{solver_seconds(results.glob('gen*/eval/*.json'), 'steps'):.0f}",
        "loop_wall_s": f"{summaries[-1].stat().st_mtime - started:.0f}",
        "wall_s": "" if wall_s is None else f"{wall_s:.0f}",
        "optimum_H1_mm": f"{1e3 * opt['H1']:.2f}",
        "optimum_H2_mm": f"{1e3 * opt['H2']:.2f}",
        "optimum": opt["id"],
        "optimum_H1_as_run_mm": f"{1e3 * opt.get('H1_as_run', opt['H1']):.2f}",
        "optimum_H2_as_run_mm": f"{1e3 * opt.get('H2_as_run', opt['H2']):.2f}",
        "confirm_interfoam_s": f"{solver_seconds(results.glob('confirm/*/*.json')):.0f}",
        "load": load,
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workdir", type=Path, default=ROOT, help="repository to run the studies in (default: this one)")
    ap.add_argument("--out", type=Path, default=RESULTS)
    ap.add_argument("--arms", nargs="+", default=["off", "on"], choices=["off", "on"])
    ap.add_argument(
        "--off-config",
        nargs="*",
        default=[],
        help="more --config items for the off arm only (e.g. 'confirm={step_ratio: 1}' render=false: "
        "its confirmation at the mesh's own step, compared with the on arm's as-run values)",
    )
    args = ap.parse_args(argv)
    out_csv = args.out / "early_stop.csv"
    rows = {r["arm"]: r for r in read_csv(out_csv)} if out_csv.exists() else {}
    log = args.workdir / "results" / "early_stop.log"  # the studies' Snakemake output (not a result)
    log.parent.mkdir(parents=True, exist_ok=True)
    for arm in args.arms:
        study = f"es-{arm}"
        results = args.workdir / "results" / study
        fresh = not (results / "report" / "optimum.json").exists()
        cmd = snakemake_command(
            [
                f"study={study}",
                f"early_stop={'true' if arm == 'on' else 'false'}",
                *(args.off_config if arm == "off" else []),
            ],
            options=["--rerun-incomplete"],
        )
        load = f"{os.getloadavg()[0]:.2f}"
        wall = run_logged(cmd, cwd=args.workdir, log=log)
        old = rows.get(arm, {})
        wall = wall if fresh else (float(old["wall_s"]) if old.get("wall_s") else None)
        rows[arm] = arm_row(results, arm, wall, load if fresh else old.get("load", ""))
        write_csv(out_csv, COLUMNS, (rows[a] for a in ("off", "on") if a in rows))
        print(rows[arm], flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
