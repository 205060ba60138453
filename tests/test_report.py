"""The report: the optimum rule on hand-made fronts, and a real study's report through snakemake."""

import json
import zipfile
from pathlib import Path

import numpy as np
import pytest

from sloshopt.optimum import OptimumError, check_optimum_config, choose_optimum, knee_index

from conftest import read_csv, run_snakemake

STUDY = ["evaluator=surrogate", "mode=plain", "generations=4", "population=12", "seed=5", "study=rep"]
FIGURES = ["pareto_front.png", "optimum_vs_modified_sine.png", "response_vs_modified_sine.png", "convergence.png"]
TABLES = ["standards.csv", "optimum_curve.csv"]


# -- the rule on hand-made fronts ----------------------------------------------------

CONVEX = np.array([[0.0, 1.0], [0.2, 0.2], [0.5, 0.1], [1.0, 0.0]])


def test_knee_is_farthest_from_the_line_of_the_extremes():
    assert knee_index(CONVEX) == 1
    assert choose_optimum(CONVEX) == 1  # knee is the default rule


def test_knee_ignores_units_order_dominated_and_nonfinite_rows():
    F = CONVEX * [100.0, 0.01] + [5.0, 2.0]  # per-objective scale and offset: same knee
    assert knee_index(F) == 1
    shuffled = F[[3, 1, 0, 2]]
    assert knee_index(shuffled) == 1
    with_noise = np.vstack([F, [[F[1, 0] + 1, F[1, 1] + 0.001], [np.nan, 0.0], [np.inf, np.inf]]])
    assert knee_index(with_noise) == 1


def test_knee_without_a_bulge_is_the_point_nearest_the_ideal():
    assert knee_index([[0.0, 1.0], [0.5, 0.5], [1.0, 0.0]]) == 1  # straight front
    assert knee_index([[0.0, 1.0], [0.8, 0.8], [1.0, 0.0]]) == 0  # concave: extremes tie, least H1 wins
    assert knee_index([[3.0, 4.0]]) == 0
    assert knee_index([[1.0, 2.0], [2.0, 1.0]]) == 0


def test_min_rules_and_the_bounded_minimum():
    F = np.array([[1.0, 5.0], [2.0, 3.0], [3.0, 1.0], [4.0, 0.5]])
    assert choose_optimum(F, "min_H1") == 0
    assert choose_optimum(F, "min_H2") == 3
    assert choose_optimum(F, "min_H2_with_H1_bound", 2.5) == 1
    assert choose_optimum(F, "min_H2_with_H1_bound", 3.0) == 2  # the bound is inclusive
    assert choose_optimum(F, "min_H2_with_H1_bound", 10.0) == 3
    with pytest.raises(OptimumError, match=r"optimum\.H1_bound.*least H1 = 1"):
        choose_optimum(F, "min_H2_with_H1_bound", 0.5)


def test_missing_bound_and_bad_rule_name_the_field():
    with pytest.raises(OptimumError, match=r"'optimum\.H1_bound' is required"):
        choose_optimum(CONVEX, "min_H2_with_H1_bound")
    with pytest.raises(OptimumError, match=r"'optimum\.H1_bound' is required"):
        check_optimum_config({"rule": "min_H2_with_H1_bound"})
    with pytest.raises(OptimumError, match=r"'optimum\.rule'"):
        choose_optimum(CONVEX, "best")
    with pytest.raises(OptimumError, match="no finite point"):
        choose_optimum([[np.nan, 1.0]])


# -- a real study's report -----------------------------------------------------------

@pytest.fixture(scope="module")
def study(tmp_path_factory):
    work = tmp_path_factory.mktemp("report")
    run_snakemake(work, "--cores", "2", "--config", *STUDY)
    return work


def test_study_makes_every_report_output(study):
    report = study / "results/rep/report"
    for name in FIGURES:
        data = (report / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000, name
    for name in TABLES:
        assert (report / name).stat().st_size > 0
    logs = sorted(p.name for p in (report / "logs").iterdir())
    assert logs == ["convergence.log", "curves.log", "optimum.log", "pareto_front.log", "response.log", "standards.log"]


def test_optimum_is_the_knee_of_the_pareto_set(study):
    root = study / "results/rep"
    opt = json.loads((root / "report/optimum.json").read_text())
    pareto = read_csv(root / "pareto.csv")
    F = np.array([[float(r["H1"]), float(r["H2"])] for r in pareto])
    assert opt["rule"] == "knee" and opt["units"] == "rad"
    assert opt["id"] == pareto[knee_index(F)]["id"]
    assert (opt["H1"], opt["H2"]) == tuple(F[knee_index(F)])
    # the optimum's curve CSV is the Pareto curve itself
    assert np.allclose(np.loadtxt(root / "report/optimum_curve.csv", delimiter=",", skiprows=1),
                       np.loadtxt(root / opt["curve_csv"], delimiter=",", skiprows=1), rtol=0, atol=0)


def test_standards_table_beside_the_optimum(study):
    root = study / "results/rep"
    rows = read_csv(root / "report/standards.csv")
    assert [r["no"] for r in rows] == ["opt"] + [str(k) for k in range(1, 17)]
    by_name = {r["curve"]: r for r in rows}
    assert by_name["cubic"]["feasible"].startswith("no: end acceleration")
    ms = by_name["modified-sine"]
    assert ms["H1_vs_modified_sine"] == "1" and ms["H2_vs_modified_sine"] == "1" and ms["Vm"] == "1.7596"
    # the first 12 standard curves are generation 0; their values are its verdicts
    pop = read_csv(root / "gen000/population.csv")
    verdicts = {v["id"]: v for v in read_csv(root / "gen000/verdicts.csv")}
    for p in pop:
        v = verdicts[p["id"]]
        assert float(by_name[p["parent1"]]["H1"]) == pytest.approx(float(v["H1"]), rel=1e-5)
        assert float(by_name[p["parent1"]]["H2"]) == pytest.approx(float(v["H2"]), rel=1e-5)
    # the 4 left out of generation 0 (population 12 < 16) are evaluated for the report
    late = [r for r in rows[1:] if r["source"].startswith("evaluated for the report")]
    assert [r["curve"] for r in late] == ["unsymmetrical-poly7", "unsymmetrical-cycloidal", "ferguson-iv", "makino-trapezoid"]
    assert all(float(r["H1"]) > 0 for r in late)
    opt = json.loads((root / "report/optimum.json").read_text())
    assert rows[0]["curve"] == f"optimum {opt['id']}" and float(rows[0]["H1"]) == pytest.approx(opt["H1"], rel=1e-5)


def test_report_zip_and_html_hold_every_figure_and_table(study):
    run_snakemake(study, "--config", *STUDY, "--report", "report.zip")
    run_snakemake(study, "--config", *STUDY, "--report", "report.html")
    names = [Path(n).name for n in zipfile.ZipFile(study / "report.zip").namelist()]
    for name in FIGURES + TABLES + ["report.html"]:
        assert name in names, names
    html = (study / "report.html").read_text()
    for name in FIGURES + TABLES:
        assert name in html
    for words in ("Pareto front", "modified sine", "knee", "hypervolume"):  # captions and global description
        assert words in html


def test_optimum_rule_from_the_config_reruns_only_the_report(study, tmp_path):
    config = tmp_path / "optimum.yaml"
    config.write_text("optimum:\n  rule: min_H1\n")
    before = (study / "results/rep/gen003/verdicts.csv").stat().st_mtime_ns
    run_snakemake(study, "--cores", "2", "--configfile", str(config), "--config", *STUDY)
    assert (study / "results/rep/gen003/verdicts.csv").stat().st_mtime_ns == before
    opt = json.loads((study / "results/rep/report/optimum.json").read_text())
    pareto = read_csv(study / "results/rep/pareto.csv")
    assert opt["rule"] == "min_H1" and opt["id"] == min(pareto, key=lambda r: float(r["H1"]))["id"]


def test_missing_H1_bound_stops_before_any_job(tmp_path):
    config = tmp_path / "bounded.yaml"
    config.write_text("optimum:\n  rule: min_H2_with_H1_bound\n")
    proc = run_snakemake(tmp_path, "--cores", "1", "--configfile", str(config), "--config", *STUDY, check=False)
    assert proc.returncode != 0
    assert "optimum.H1_bound" in proc.stdout + proc.stderr
    assert not (tmp_path / "results").exists()
