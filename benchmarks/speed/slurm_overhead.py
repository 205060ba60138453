"""What running a study through Slurm costs, on the one-node cluster of scripts/slurm/.

    scripts/slurm/start.sh
    .venv/bin/python benchmarks/speed/slurm_overhead.py [--generations 3] [--population 8] [--skip-cfd]

Runs in fresh temporary directories, each locally (`--cores 2`) and through
`--executor slurm` (profiles/slurm + profiles/slurm-local):

* a small surrogate study (G generations x P): wall times, the Slurm overhead
  per generation ((slurm - local) / G; the surrogate batch itself takes ms), and
  whether both give identical verdicts and Pareto sets;
* one CFD generation (4 smoke evaluations, t_c 0.9 s, 1 core each): wall
  times, and squeue polled every 0.25 s: the most evaluation jobs in flight
  (pending + running) and running at once, and the delay from the Snakemake
  start to the first submission and to the first job running.

Prints the figures and writes benchmarks/results/slurm_overhead.csv.
"""

from __future__ import annotations

import argparse
import filecmp
import os
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/common.py
from common import RESULTS, ROOT, snakemake_command, write_csv  # noqa: E402

SLURM = ["--workflow-profile", str(ROOT / "profiles/slurm"), "--profile", str(ROOT / "profiles/slurm-local")]
CFD = [
    "evaluator=cfd",
    "mode=plain",
    "confirm={mesh: none}",
    "render=false",
    "generations=1",
    "population=4",
    "study=c",
    "t_c=0.9",
    "cfd={mesh: smoke}",
    "surrogate_seeds={count: 0}",
]


def env() -> dict:
    e = dict(os.environ)
    e["PATH"] = e.get("PATH", "") + ":/usr/sbin:/sbin"
    e.setdefault("SLURM_CONF", str(Path(os.environ.get("SLOSHOPT_SLURM_DIR", "/tmp/sloshopt-slurm")) / "slurm.conf"))
    return e


class SqueuePoller(threading.Thread):
    """Polls squeue for this run's jobs (by Snakemake's run uuid as job name, or all jobs
    that start after the poller)."""

    def __init__(self, environ: dict, interval: float = 0.25):
        super().__init__(daemon=True)
        self.env, self.interval = environ, interval
        self.stop = threading.Event()
        self.t0 = time.monotonic()
        self.max_in_flight = self.max_running = 0
        self.first_seen = self.first_running = None
        self.seen: set[str] = set()
        self.before = set(self._jobs())

    def _jobs(self) -> dict[str, str]:
        r = subprocess.run(["squeue", "-h", "-o", "%i %T"], env=self.env, capture_output=True, text=True)
        return dict(line.split() for line in r.stdout.splitlines() if line.strip())

    def run(self):
        while not self.stop.is_set():
            jobs = {j: s for j, s in self._jobs().items() if j not in self.before}
            now = time.monotonic() - self.t0
            running = sum(s == "RUNNING" for s in jobs.values())
            in_flight = sum(s in ("PENDING", "RUNNING", "CONFIGURING") for s in jobs.values())
            if jobs and self.first_seen is None:
                self.first_seen = now
            if running and self.first_running is None:
                self.first_running = now
            self.seen |= set(jobs)
            self.max_in_flight = max(self.max_in_flight, in_flight)
            self.max_running = max(self.max_running, running)
            self.stop.wait(self.interval)


def study(work: Path, config: list[str], slurm: bool, poll: bool = False) -> dict:
    work.mkdir(parents=True)
    run = snakemake_command(config, cores=None if slurm else 2, options=SLURM if slurm else [], directory=work)
    cmd = ["timeout", "-k", "10", "900", *run]
    poller = SqueuePoller(env()) if poll else None
    if poller:
        poller.start()
    t0 = time.monotonic()
    r = subprocess.run(cmd, cwd=work, env=env(), capture_output=True, text=True)
    wall = time.monotonic() - t0
    if poller:
        poller.stop.set()
        poller.join()
    if r.returncode != 0:
        sys.exit(f"{' '.join(cmd)} exited {r.returncode}:\n{r.stderr[-4000:]}")
    out = {"wall_s": wall, "slurm_jobs": r.stderr.count("has been submitted with SLURM jobid")}
    if poller:
        out.update(
            max_in_flight=poller.max_in_flight,
            max_running=poller.max_running,
            first_submit_s=poller.first_seen,
            first_running_s=poller.first_running,
        )
    return out


def same(a: Path, b: Path, names) -> bool:
    return all(filecmp.cmp(a / n, b / n, shallow=False) for n in names)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--generations", type=int, default=3)
    parser.add_argument("--population", type=int, default=8)
    parser.add_argument("--skip-cfd", action="store_true")
    args = parser.parse_args()
    g, p = args.generations, args.population
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        surrogate = ["evaluator=surrogate", "mode=plain", f"generations={g}", f"population={p}", "study=s"]
        local = study(tmp / "s_local", surrogate, slurm=False)
        slurm = study(tmp / "s_slurm", surrogate, slurm=True, poll=True)
        files = [f"gen{k:03d}/verdicts.csv" for k in range(g)] + ["pareto.csv"]
        ident = same(tmp / "s_local/results/s", tmp / "s_slurm/results/s", files)
        per_gen = (slurm["wall_s"] - local["wall_s"]) / g
        print(
            f"surrogate {g} x {p}: local {local['wall_s']:.1f} s, Slurm {slurm['wall_s']:.1f} s "
            f"({slurm['slurm_jobs']} Slurm jobs): {per_gen:.1f} s overhead per generation; identical results: {ident}"
        )
        rows.append(
            dict(
                case=f"surrogate {g}x{p}",
                local_wall_s=round(local["wall_s"], 2),
                slurm_wall_s=round(slurm["wall_s"], 2),
                generations=g,
                population=p,
                slurm_jobs=slurm["slurm_jobs"],
                overhead_per_generation_s=round(per_gen, 2),
                max_in_flight=slurm["max_in_flight"],
                max_running=slurm["max_running"],
                first_submit_s=_r(slurm["first_submit_s"]),
                first_running_s=_r(slurm["first_running_s"]),
                identical=ident,
            )
        )
        if not args.skip_cfd:
            local = study(tmp / "c_local", CFD, slurm=False)
            slurm = study(tmp / "c_slurm", CFD, slurm=True, poll=True)
            ident = same(tmp / "c_local/results/c", tmp / "c_slurm/results/c", ["gen000/verdicts.csv", "pareto.csv"])
            print(
                f"CFD 1 x 4 (smoke, 1 core each): local {local['wall_s']:.1f} s, Slurm {slurm['wall_s']:.1f} s; "
                f"{slurm['slurm_jobs']} Slurm jobs, at most {slurm['max_in_flight']} in flight and "
                f"{slurm['max_running']} running at once (2-cpu node); "
                f"first submission {slurm['first_submit_s']:.1f} s, "
                f"first running {slurm['first_running_s']:.1f} s after start; identical verdicts: {ident}"
            )
            rows.append(
                dict(
                    case="cfd 1x4 smoke",
                    local_wall_s=round(local["wall_s"], 2),
                    slurm_wall_s=round(slurm["wall_s"], 2),
                    generations=1,
                    population=4,
                    slurm_jobs=slurm["slurm_jobs"],
                    overhead_per_generation_s=round(slurm["wall_s"] - local["wall_s"], 2),
                    max_in_flight=slurm["max_in_flight"],
                    max_running=slurm["max_running"],
                    first_submit_s=_r(slurm["first_submit_s"]),
                    first_running_s=_r(slurm["first_running_s"]),
                    identical=ident,
                )
            )
    out = RESULTS / "slurm_overhead.csv"
    out.parent.mkdir(exist_ok=True)
    write_csv(out, list(rows[0]), rows)
    print(f"written {out.relative_to(ROOT)}")


def _r(x):
    return None if x is None else round(x, 2)


if __name__ == "__main__":
    main()
