"""Wall time and quality of the paper's 50 x 36 study on the surrogate.

    .venv/bin/python benchmarks/speed/study_wall.py [--cores 2]

Runs `snakemake --cores N` in a fresh temporary directory, then compares the
final Pareto set with the modified sine (Table I No. 7) evaluated alike.
Targets: <= 60 s wall on 2 cores; best curves >= 30 % lower H1 and >= 70 %
lower H2 than the modified sine (physical reading).
Writes benchmarks/results/study_wall.csv.
"""

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/common.py
from common import RESULTS, read_csv, snakemake_command  # noqa: E402


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--cores", type=int, default=2)
    args = parser.parse_args()
    from sloshopt.curves.standard import standard_curve
    from sloshopt.evaluators import SurrogateEvaluator

    with tempfile.TemporaryDirectory() as work:
        start = time.perf_counter()
        subprocess.run(
            snakemake_command(
                ["study=bench", "evaluator=surrogate", "mode=plain", "generations=50", "population=36"],
                cores=args.cores,
                options=["--quiet"],
                directory=Path(work),
            ),
            check=True,
            capture_output=True,
        )
        wall = time.perf_counter() - start
        front = [(float(r["H1"]), float(r["H2"])) for r in read_csv(Path(work) / "results/bench/pareto.csv")]
    ms = SurrogateEvaluator().evaluate([standard_curve("modified-sine")])[0]
    best_h1, best_h2 = min(f[0] for f in front), min(f[1] for f in front)
    both = [f for f in front if f[0] <= 0.7 * ms.H1 and f[1] <= 0.3 * ms.H2]
    print(f"50 x 36 study, --cores {args.cores}: {wall:.1f} s wall")
    print(f"modified sine: H1 {ms.H1:.4f} rad, H2 {ms.H2:.4f} rad")
    print(
        f"best H1 {best_h1:.4f} rad ({100 * (1 - best_h1 / ms.H1):.0f} % lower), "
        f"best H2 {best_h2:.5f} rad ({100 * (1 - best_h2 / ms.H2):.0f} % lower)"
    )
    print(f"{len(both)} of {len(front)} Pareto curves beat it by >= 30 % in H1 and >= 70 % in H2 at once")
    out = RESULTS / "study_wall.csv"
    out.parent.mkdir(exist_ok=True)
    out.write_text(
        "cores,wall_s,ms_H1,ms_H2,best_H1,best_H2,pareto,both_targets\n"
        f"{args.cores},{wall:.2f},{ms.H1:.6g},{ms.H2:.6g},{best_h1:.6g},{best_h2:.6g},{len(front)},{len(both)}\n"
    )


if __name__ == "__main__":
    main()
