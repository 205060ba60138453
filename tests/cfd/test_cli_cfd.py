"""The sloshopt command with the CFD evaluator."""

import re
import time

import pytest
from conftest import run_sloshopt

PROGRESS = re.compile(r"interFoam: t = ([0-9.]+) / ([0-9.]+) s \(([0-9]+) %\), ([0-9]+) s elapsed")


@pytest.mark.cfd
def test_cfd_evaluation_reports_the_solver_time_on_stderr(tmp_path):
    from sloshopt.foam import have_interfoam
    from sloshopt.foam.run import PROGRESS_INTERVAL_S

    if not have_interfoam():
        pytest.skip("interFoam is not installed")
    start = time.monotonic()
    proc = run_sloshopt("evaluate", "modified-sine", "--evaluator", "cfd", "--mesh", "smoke", "--out", str(tmp_path))
    wall = time.monotonic() - start
    assert proc.returncode == 0, proc.stderr
    lines = [m.groups() for m in map(PROGRESS.fullmatch, proc.stderr.splitlines()) if m]
    assert lines, proc.stderr
    t = [float(g[0]) for g in lines]
    elapsed = [float(g[3]) for g in lines]
    assert all(g[1] == "1.50" and abs(int(g[2]) - 100 * float(g[0]) / 1.5) <= 1 for g in lines)
    assert t == sorted(t) and 0 < t[0] and t[-1] <= 1.5
    assert all(b - a >= PROGRESS_INTERVAL_S - 1 for a, b in zip(elapsed, elapsed[1:]))
    assert len(lines) <= wall / PROGRESS_INTERVAL_S + 1
