"""The paper's Section IV experiment at full size: wall time and the table.

    .venv/bin/python benchmarks/validation/section4.py [--runs 1000] [--seed 1]

Target: 1000 runs of both algorithms in <= 60 s on 2 cores.  Writes
benchmarks/results/section4.csv (both readings).
"""

import argparse
import time
from pathlib import Path

from sloshopt.optimize.paper import PAPER_RESULTS, run_section4, summarize
from sloshopt.physics.pendulum import PendulumParams


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--runs", type=int, default=1000)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    lines = ["reading,algorithm,min,mean,max,wall_s"]
    for reading in ("paper", "physical"):
        start = time.perf_counter()
        table = summarize(run_section4(args.runs, args.seed, pendulum=PendulumParams(reading=reading)))
        wall = time.perf_counter() - start
        print(f"reading {reading}: {args.runs} runs of both algorithms in {wall:.1f} s")
        for algo, (lo, mean, hi) in table.items():
            print(f"  {algo:<9} min {lo:.4f}  mean {mean:.4f}  max {hi:.4f}   paper: {PAPER_RESULTS[algo]}")
            lines.append(f"{reading},{algo},{lo:.6g},{mean:.6g},{hi:.6g},{wall:.2f}")
    out = Path(__file__).resolve().parents[1] / "results" / "section4.csv"
    out.parent.mkdir(exist_ok=True)
    out.write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
