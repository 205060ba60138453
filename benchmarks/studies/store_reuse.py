"""Does a second study on the same bottle take the runs it shares with the first from the store of results?

    .venv/bin/python benchmarks/studies/store_reuse.py [--workdir DIR] [--out benchmarks/results/store_reuse.json]

Two CFD studies of the default bottle (``smoke``, generation 0 only: the 16 standard curves and 4 surrogate
seeds), one store of results between them (``--workdir``/store), under two drive limits loose enough that
every standard curve runs under both (peak |A| <= 100 and 50, |J| <= 1e5 and 5e4).  The surrogate seeds
depend on the limits (the seed study keeps them), the standard curves do not: the second study runs only
what differs.  ``--out`` (JSON): each study's interFoam runs and stored results (counted from its cases,
``envelope.cfd_runs``), wall time, and whether the curves both studies ran have bit-identical verdicts
(``verdicts.csv`` rows but the runs' cost) and h_max(t) series.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/common.py
from common import RESULTS, read_csv, run_logged, snakemake_command, write_json  # noqa: E402
from envelope import cfd_runs  # noqa: E402
from sloshopt.evaluators.base import read_result  # noqa: E402

STUDIES = {
    "store-a": "drive={max_abs_A: 100, max_abs_J: 100000}",
    "store-b": "drive={max_abs_A: 50, max_abs_J: 50000}",
}
COMMON = [
    "generations=1",
    "population=20",
    "confirm={mesh: none}",
    "speedup={mesh: none}",
    "render=false",
]


def run_study(work: Path, name: str, drive: str, store: Path, log: Path) -> dict:
    config = [f"study={name}", drive, f"store={{path: {store}}}", *COMMON]
    cmd = snakemake_command(config, options=["--rerun-incomplete"], directory=work)
    wall = run_logged(cmd, cwd=work, log=log)
    study = work / "results" / name
    loop = cfd_runs(study)
    return {"wall_s": round(wall), "cfd_runs": loop["loop_cfd_runs"], "stored_runs": loop["stored_runs"]}


def _same_series(a, b) -> bool:
    return a.H1 == b.H1 and a.H2 == b.H2 and np.array_equal(a.t, b.t) and np.array_equal(a.series, b.series)


def shared_identical(work: Path) -> dict:
    """The curves both studies evaluated (same samples: the standard curves) and whether their verdicts and
    series are bit-identical."""
    a, b = (work / "results" / n / "gen000" for n in STUDIES)
    rows_a = {r["id"]: r for r in read_csv(a / "verdicts.csv")}
    rows_b = {r["id"]: r for r in read_csv(b / "verdicts.csv")}
    pop_a, pop_b = read_csv(a / "population.csv"), read_csv(b / "population.csv")
    shared = [ra["id"] for ra, rb in zip(pop_a, pop_b) if ra == rb and rows_a[ra["id"]]["status"] == "ok"]
    cost = {"solver_s", "solved_to_s"}  # a stored result's cost is 0: the run it stands for is not made
    same_rows = all(
        {k: v for k, v in rows_a[i].items() if k not in cost} == {k: v for k, v in rows_b[i].items() if k not in cost}
        for i in shared
    )
    same_series = all(
        _same_series(read_result(a / "eval" / f"{i}.json"), read_result(b / "eval" / f"{i}.json")) for i in shared
    )
    return {"shared_curves": len(shared), "verdicts_identical": same_rows, "series_identical": same_series}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workdir", type=Path, default=Path("results") / "store-reuse")
    ap.add_argument("--out", type=Path, default=RESULTS / "store_reuse.json")
    args = ap.parse_args(argv)
    work = args.workdir.resolve()
    work.mkdir(parents=True, exist_ok=True)
    log = work / "store_reuse.log"
    found = {name: run_study(work, name, drive, work / "store", log) for name, drive in STUDIES.items()}
    found["shared"] = shared_identical(work)
    write_json(args.out, found)
    print(found)
    return 0


if __name__ == "__main__":
    sys.exit(main())
