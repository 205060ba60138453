"""A surrogate study under drive limits, through the real snakemake: nothing over a limit is evaluated or kept."""

import numpy as np
import pytest
from conftest import read_csv, run_snakemake
from sloshopt.curves.curve import read_curve_csv
from sloshopt.optimize.drive import DriveLimits

LIMITS = {"max_abs_A": 6.0, "max_abs_J": 150.0}
"""Between the modified sine (peak |A| 5.53, |J| 69.5) and what breeding reaches freely."""


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    work = tmp_path_factory.mktemp("drive")
    drive = "{" + ", ".join(f"{k}: {v}" for k, v in LIMITS.items()) + "}"
    proc = run_snakemake(
        work,
        "--cores",
        "2",
        "--config",
        "evaluator=surrogate",
        "generations=4",
        "population=16",
        "seed=5",
        "study=drive",
        f"drive={drive}",
    )
    return work / "results" / "drive", proc


def test_seeds_over_a_limit_get_no_evaluation(study):
    root, _ = study
    limits = DriveLimits(**LIMITS)
    population = read_csv(root / "gen000" / "population.csv")
    verdicts = {v["id"]: v for v in read_csv(root / "gen000" / "verdicts.csv")}
    over = [p for p in population if float(p["A_max"]) > 6.0 or -float(p["A_min"]) > 6.0 or float(p["J_abs_max"]) > 150]
    assert {p["parent1"] for p in over} >= {"modified-constant-velocity", "unsymmetrical-poly7"}  # |A| 8.01, 12.1
    for p in over:
        assert verdicts[p["id"]]["status"] == "invalid"
        assert "over the drive limits" in verdicts[p["id"]]["message"]
    within = [p for p in population if p not in over]
    assert all(verdicts[p["id"]]["status"] == "ok" for p in within)
    assert limits.active


def test_bred_generations_and_the_front_keep_the_limits(study):
    root, proc = study
    limits = DriveLimits(**LIMITS)
    for gen in ("gen001", "gen002", "gen003"):
        population = read_csv(root / gen / "population.csv")
        verdicts = read_csv(root / gen / "verdicts.csv")
        for p, v in zip(population, verdicts):
            over = float(p["A_max"]) > 6.0 or -float(p["A_min"]) > 6.0 or float(p["J_abs_max"]) > 150
            assert v["status"] == ("invalid" if over else "ok"), (gen, p["id"])
        # redrawn up to `redraws` times: a child stays over only when a parent is infeasible itself
        assert sum(v["status"] == "invalid" for v in verdicts) <= len(verdicts) // 4, gen
    survivors = read_csv(root / "gen003" / "survivors.csv")
    assert all(float(s["drive_violation"]) == 0.0 for s in survivors[:8])
    pareto = read_csv(root / "pareto.csv")
    curves = np.stack([read_curve_csv(root / r["curve_csv"]).samples for r in pareto])
    assert np.all(limits.violations(curves) <= 0)
    standards = read_csv(root / "report" / "standards.csv")
    mcv = next(r for r in standards if r["curve"] == "modified-constant-velocity")
    assert "peak |A| 8.013 > drive.max_abs_A 6" in mcv["feasible"]
    assert "drive limits peak |A| <= 6, peak |J| <= 150" in proc.stderr
