"""Surrogate throughput: evaluations per second per core at the default accuracy.

    .venv/bin/python benchmarks/speed/surrogate_speed.py [--batch 2000]

Runs the batch on one numba thread (per-core figure) and on all threads, and
writes benchmarks/results/surrogate_speed.csv.  Target: >= 10,000 per second
per core.
"""

import argparse
import sys
import time
from pathlib import Path

import numba
import numpy as np
from sloshopt.curves.curve import grid
from sloshopt.curves.universal import universal_samples_batch
from sloshopt.physics.motion import MotionParams
from sloshopt.physics.pendulum import PendulumParams, simulate

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/common.py
from common import RESULTS, write_csv  # noqa: E402


def rate(samples, threads, repeats=3):
    numba.set_num_threads(threads)
    simulate(samples[:2], MotionParams(), PendulumParams(), 0.6)  # compile / load cache
    best = np.inf
    for _ in range(repeats):
        start = time.perf_counter()
        simulate(samples, MotionParams(), PendulumParams(), 0.6)
        best = min(best, time.perf_counter() - start)
    return len(samples) / best


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--batch", type=int, default=2000)
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    samples, _ = universal_samples_batch(np.sort(rng.uniform(0.02, 0.98, (args.batch, 6)), axis=1), grid(1025))
    rows = []
    for threads in sorted({1, numba.config.NUMBA_NUM_THREADS}):
        r = rate(samples, threads)
        rows.append({"threads": threads, "evaluations_per_s": round(r), "per_core": round(r / threads)})
        print(
            f"threads {threads}: {r:,.0f} evaluations/s ({r / threads:,.0f} per core); "
            f"step {PendulumParams().step * 1e3:g} ms"
        )
    RESULTS.mkdir(exist_ok=True)
    write_csv(RESULTS / "surrogate_speed.csv", list(rows[0]), rows)


if __name__ == "__main__":
    main()
