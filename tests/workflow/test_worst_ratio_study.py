"""A study over an operating envelope with ``aggregate: worst_ratio``, through snakemake on the surrogate: the
reference runs once at each point before the loop, is reused by every generation (and by a longer rerun of
the study), and every recorded objective is the worst ratio the surrogate gives by hand."""

import json

import numpy as np
import pytest
from conftest import read_csv, run_snakemake
from sloshopt.curves.curve import Curve
from sloshopt.curves.standard import standard_curve
from sloshopt.evaluators import SurrogateEvaluator
from sloshopt.physics.motion import MotionParams
from sloshopt.physics.pendulum import PendulumParams
from sloshopt.study.records import read_population

SCALES = (0.9, 1.1)
LABELS = ("tf0.9", "tf1.1")
STUDY = [
    "evaluator=surrogate",
    "mode=plain",
    "population=12",
    "seed=4",
    "study=ratio",
    "envelope={t_f_scale: [0.9, 1.1], aggregate: worst_ratio}",
]


def _jobs(text: str, rule: str) -> int:
    """How many jobs of ``rule`` a snakemake run's job table lists (0 when none)."""
    rows = [line.split() for line in text.splitlines()]
    return next((int(r[1]) for r in rows if len(r) == 2 and r[0] == rule and r[1].isdigit()), 0)


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    """The study over 3 generations, then again over 4: (results, first run's output, second run's output,
    the reference files' mtimes after the first run)."""
    work = tmp_path_factory.mktemp("worst-ratio-study")
    first = run_snakemake(work, "--cores", "2", "--config", "generations=3", *STUDY)
    root = work / "results" / "ratio"
    files = [root / "reference.csv", *(root / "reference" / "modified-sine" / f"{p}.json" for p in LABELS)]
    mtimes = {f: f.stat().st_mtime_ns for f in files}
    second = run_snakemake(work, "--cores", "2", "--config", "generations=4", *STUDY)
    return root, first.stdout + first.stderr, second.stdout + second.stderr, mtimes


def by_hand(samples: np.ndarray) -> np.ndarray:
    """(P, B, 2) H1, H2 of curves at the two index times, the schema's default machine and pendulum."""
    m, t_r, out = MotionParams(), 0.6, []
    for s in SCALES:
        t_f = s * m.t_f
        motion = MotionParams(R_w=m.R_w, theta_f=m.theta_f, t_f=t_f, t_c=m.t_c - m.t_f + t_f, tau=m.tau)
        results = SurrogateEvaluator(motion, PendulumParams(), t_r - m.t_f + t_f).evaluate([Curve(x) for x in samples])
        out.append([[r.H1, r.H2] for r in results])
    return np.array(out)


def test_the_reference_runs_once_per_point_before_the_loop_and_is_reused(study):
    root, first, second, mtimes = study
    assert _jobs(first, "reference_point") == len(SCALES) and _jobs(first, "reference_table") == 1
    assert _jobs(first, "evaluate_generation") == 3
    # the longer study reruns its generations (their budget changed) but not the reference
    assert _jobs(second, "evaluate_generation") >= 1
    assert _jobs(second, "reference_point") == 0 and _jobs(second, "reference_table") == 0
    assert {f: f.stat().st_mtime_ns for f in mtimes} == mtimes
    # every generation's evaluation came after the reference
    assert all(
        (root / f"gen{g:03d}/verdicts.csv").stat().st_mtime_ns > mtimes[root / "reference.csv"] for g in range(4)
    )


def test_the_reference_values_are_reported(study):
    root, first, _, _ = study
    rows = read_csv(root / "reference.csv")
    expected = by_hand(standard_curve("modified-sine").samples[None])[:, 0]
    assert [r["point"] for r in rows] == list(LABELS) and all(r["status"] == "ok" for r in rows)
    assert np.array([[float(r["H1"]), float(r["H2"])] for r in rows]) == pytest.approx(expected, rel=1e-6)
    assert "of the ratios to modified-sine at each point" in first
    assert "reference modified-sine at 2 points" in first


def test_every_recorded_objective_is_the_worst_ratio_and_both_aggregates_are_kept(study):
    root, _, _, _ = study
    ref = by_hand(standard_curve("modified-sine").samples[None])[:, 0]  # (P, 2)
    for gen in range(4):
        pop = read_population(root / f"gen{gen:03d}/population.npz")
        verdicts = read_csv(root / f"gen{gen:03d}/verdicts.csv")
        ok = [k for k, v in enumerate(verdicts) if v["status"] == "ok"]
        assert ok
        H = by_hand(pop["samples"][ok])  # (P, B, 2)
        got = np.array([[float(verdicts[k]["H1"]), float(verdicts[k]["H2"])] for k in ok])
        assert got == pytest.approx((H / ref[:, None, :]).max(axis=0), rel=1e-6)
        for j, k in enumerate(ok):
            aggregates = json.loads(verdicts[k]["aggregates"])
            assert [aggregates["worst"]["H1"], aggregates["worst"]["H2"]] == pytest.approx(
                H[:, j].max(axis=0), rel=1e-6
            )
            points = json.loads(verdicts[k]["points"])
            assert [p["H1_ratio"] for p in points] == pytest.approx(H[:, j, 0] / ref[:, 0], rel=1e-6)
    history = read_csv(root / "history.csv")
    assert all(h["units"] == "ratio" for h in history)
    assert all(float(h["best_abs_H1"]) > 0 and float(h["best_abs_H2"]) > 0 for h in history)


def test_a_bad_aggregate_fails_before_any_job_naming_the_field(tmp_path):
    config = [s for s in STUDY if not s.startswith("envelope=")] + ["envelope={t_f_scale: [0.9, 1.1], aggregate: x}"]
    proc = run_snakemake(tmp_path, "--cores", "1", "--config", "generations=2", *config, check=False)
    assert proc.returncode != 0
    assert "config field 'envelope.aggregate': got 'x', allowed: one of worst, worst_ratio" in proc.stderr
    assert not (tmp_path / "results").exists()
