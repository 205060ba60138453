"""The default study's report speed-up, from its committed optimum.

    .venv/bin/python benchmarks/studies/report_speedup.py [--report benchmarks/results/cfd_study/screened/report]
        [--config config/config.yaml] [--workdir DIR]

The default study's report ends with the speed-up of its optimum (``speedup`` in the config: the shortest
index time at which the optimum sloshes no more, in H1 and H2, than the modified sine at t_f, by a
bracketing search on the loop mesh, and the modified sine at the same index times).  This runs that
report step (``figures.report.speedup_step``) for the optimum the committed report chose
(``optimum.json``, its curve ``optimum_curve.csv``) with the config's settings, two runs at a time, and
writes ``speedup.json`` and ``speedup.png`` beside them, as the study itself writes them.  The runs go to
``--workdir`` (trimmed; default: a temporary folder, removed at the end).
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/common.py
from common import RESULTS, ROOT  # noqa: E402
from sloshopt.curves.curve import read_curve_csv  # noqa: E402
from sloshopt.figures.report import OptimumFiles, speedup_step  # noqa: E402
from sloshopt.study.config import StudySettings  # noqa: E402
from sloshopt.study.records import save_npz  # noqa: E402
from sloshopt.study.steps import write_seeds  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--report", type=Path, default=RESULTS / "cfd_study" / "screened" / "report")
    ap.add_argument("--config", type=Path, default=ROOT / "config" / "config.yaml")
    ap.add_argument("--workdir", type=Path, default=None, help="where the runs go (default: a temporary folder)")
    args = ap.parse_args(argv)
    import yaml

    settings = StudySettings.from_config(yaml.safe_load(args.config.read_text()))
    opt = json.loads((args.report / "optimum.json").read_text())
    curve = read_curve_csv(args.report / "optimum_curve.csv", settings.n_points)
    with tempfile.TemporaryDirectory() as tmp:
        survivors, seeds = Path(tmp) / "survivors.npz", Path(tmp) / "seeds.npz"
        save_npz(survivors, ids=np.array([opt["id"]]), samples=curve.samples[None])
        write_seeds((), settings.n_points, seeds, Path(tmp) / "seeds.csv")
        t0 = time.time()
        found = speedup_step(
            evaluation=settings.speedup_evaluation(),
            tolerance=settings.speedup.tolerance,
            optimum=OptimumFiles(args.report / "optimum.json", survivors, seeds),
            out_json=args.report / "speedup.json",
            out_png=args.report / "speedup.png",
            out_dir=args.workdir or Path(tmp) / "runs",
            log=args.report / "logs" / "speedup.log",
            threads=2,
        )
    print(f"{found['message']} ({found['runs']} runs, {time.time() - t0:.0f} s on 2 cores)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
