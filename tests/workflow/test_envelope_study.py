"""A study over an operating envelope, through snakemake on the surrogate: every objective it records is the
worst case over the index times, as each point run by hand gives it."""

import json

import numpy as np
import pytest
from conftest import read_csv, run_snakemake
from sloshopt.curves.curve import Curve
from sloshopt.evaluators import SurrogateEvaluator
from sloshopt.physics.motion import MotionParams
from sloshopt.physics.pendulum import PendulumParams
from sloshopt.study.records import read_population

SCALES = (0.9, 1.1)
STUDY = [
    "evaluator=surrogate",
    "mode=plain",
    "generations=3",
    "population=12",
    "seed=4",
    "study=env",
    "envelope={t_f_scale: [0.9, 1.1]}",
    "drive={max_abs_A: 6.91, max_abs_J: 694.7}",
]


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    work = tmp_path_factory.mktemp("envelope-study")
    proc = run_snakemake(work, "--cores", "2", "--config", *STUDY)
    return work / "results" / "env", proc.stdout + proc.stderr


def by_hand(samples: np.ndarray) -> np.ndarray:
    """(B, 2) worst-case H1, H2 of curves at the two index times, the schema's default machine and pendulum."""
    m, t_r = MotionParams(), 0.6
    per_point = []
    for s in SCALES:
        t_f = s * m.t_f
        motion = MotionParams(R_w=m.R_w, theta_f=m.theta_f, t_f=t_f, t_c=m.t_c - m.t_f + t_f, tau=m.tau)
        results = SurrogateEvaluator(motion, PendulumParams(), t_r - m.t_f + t_f).evaluate([Curve(x) for x in samples])
        per_point.append([[r.H1, r.H2] for r in results])
    return np.max(per_point, axis=0)


def test_every_recorded_objective_is_the_worst_case(study):
    root, text = study
    assert "worst case over 2 operating points (tf0.9, tf1.1)" in text
    assert "(the config's, at the fastest point t_f x 0.9)" in text
    for gen in range(3):
        pop = read_population(root / f"gen{gen:03d}/population.npz")
        verdicts = read_csv(root / f"gen{gen:03d}/verdicts.csv")
        ok = [k for k, v in enumerate(verdicts) if v["status"] == "ok"]
        assert ok
        expected = by_hand(pop["samples"][ok])
        got = np.array([[float(verdicts[k]["H1"]), float(verdicts[k]["H2"])] for k in ok])
        assert got == pytest.approx(expected, rel=1e-6)
        points = [json.loads(verdicts[k]["points"]) for k in ok]
        assert all([p["t_f_scale"] for p in pts] == list(SCALES) for pts in points)


def test_curves_over_the_drive_limits_at_the_fastest_point_get_no_evaluation(study):
    from sloshopt.optimize.drive import drive_peaks

    root, _ = study
    scaled_A, scaled_J = 6.91 * 0.9**2, 694.7 * 0.9**3
    between = 0  # curves within the config's limits at the design t_f, but not at t_f x 0.9
    for gen in range(3):
        peaks = drive_peaks(read_population(root / f"gen{gen:03d}/population.npz")["samples"])
        verdicts = read_csv(root / f"gen{gen:03d}/verdicts.csv")
        over = (peaks["max_abs_A"] > scaled_A) | (peaks["max_abs_J"] > scaled_J)
        for k, v in enumerate(verdicts):
            assert (v["status"] == "invalid" and "over the drive limits" in v["message"]) == bool(over[k]), v
        between += int(np.sum(over & (peaks["max_abs_A"] <= 6.91) & (peaks["max_abs_J"] <= 694.7)))
    assert between > 0


def test_the_report_judges_standard_curves_by_the_same_worst_case(study):
    root, _ = study
    from sloshopt.curves.standard import standard_curve

    rows = {r["curve"]: r for r in read_csv(root / "report/standards.csv")}
    late = [name for name, r in rows.items() if r["source"].startswith("evaluated for the report")]
    assert late  # population 12 < 16: four standard curves are evaluated for the report
    expected = by_hand(np.stack([standard_curve(n).samples for n in late]))
    for name, (h1, h2) in zip(late, expected):
        assert float(rows[name]["H1"]) == pytest.approx(h1, rel=1e-4)
        assert float(rows[name]["H2"]) == pytest.approx(h2, rel=1e-4)
