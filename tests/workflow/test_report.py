"""The report: the optimum rule on hand-made fronts, and a real study's report through snakemake."""

import json
import zipfile
from pathlib import Path

import numpy as np
import pytest
from conftest import read_csv, run_snakemake
from sloshopt.optimize.optimum import OptimumError, check_optimum_config, choose_optimum, knee_index

STUDY = ["evaluator=surrogate", "mode=plain", "generations=4", "population=12", "seed=5", "study=rep"]
FIGURES = [
    "pareto_front.png",
    "optimum_vs_modified_sine.png",
    "response_vs_modified_sine.png",
    "convergence.png",
    "speedup.png",
]
TABLES = ["standards.csv", "optimum_curve.csv", "speedup.json"]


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


def test_margin_rule_is_the_least_H2_a_margin_below_the_reference():
    F = np.array([[1.0, 5.0], [2.0, 3.0], [3.0, 1.0], [4.0, 0.5]])
    assert choose_optimum(F, "min_H2_with_H1_margin", reference_H1=4.0) == 2  # H1 <= 0.75 x 4 = 3, inclusive
    assert choose_optimum(F, "min_H2_with_H1_margin", H1_margin=0.5, reference_H1=4.0) == 1
    assert choose_optimum(F, "min_H2_with_H1_margin", reference_H1=100.0) == 3
    with pytest.raises(OptimumError, match=r"optimum\.H1_margin.*least H1 = 1"):
        choose_optimum(F, "min_H2_with_H1_margin", reference_H1=1.0)
    with pytest.raises(OptimumError, match="needs the modified sine's H1"):
        choose_optimum(F, "min_H2_with_H1_margin", reference_H1=float("nan"))
    for bad in (0, 1, -0.1, 1.5, True, "a"):
        with pytest.raises(OptimumError, match=r"'optimum\.H1_margin'.*\(0, 1\)"):
            check_optimum_config({"rule": "min_H2_with_H1_margin", "H1_margin": bad})


def _tables(tmp_path, reference_status="ok", reference_H1="4.0"):
    pareto = tmp_path / "pareto.csv"
    pareto.write_text(
        "id,H1,H2,curve_csv,result_json\n"
        + "".join(
            f"g001-i00{k},{h1},{h2},pareto/g001-i00{k}.csv,\n" for k, (h1, h2) in enumerate([(1, 5), (2, 3), (3, 1)])
        )
    )
    history = tmp_path / "history.csv"
    history.write_text("generation,units\n0,m\n")
    verdicts = tmp_path / "verdicts.csv"
    verdicts.write_text(f"id,status,H1,H2,units,message\ng000-i006,{reference_status},{reference_H1},1.0,m,\n")
    return pareto, history, verdicts


def test_margin_rule_at_the_end_of_a_study_never_stops_it(tmp_path):
    from sloshopt.optimize.optimum import optimum_step

    pareto, history, verdicts = _tables(tmp_path)
    rule = {"rule": "min_H2_with_H1_margin", "H1_margin": 0.25}
    opt = optimum_step(rule, pareto, history, tmp_path / "o.json", tmp_path / "o.log", verdicts, "g000-i006")
    assert (opt["id"], opt["met"], opt["H1_bound"], opt["reference_H1"]) == ("g001-i002", True, 3.0, 4.0)
    assert "25% below the modified sine's (4 m): H1 <= 3 m" in opt["description"]
    tight = optimum_step(
        {**rule, "H1_margin": 0.9}, pareto, history, tmp_path / "o.json", tmp_path / "o.log", verdicts, "g000-i006"
    )
    assert (tight["id"], tight["met"]) == ("g001-i000", False)  # none within 0.4: the least H1
    assert "no Pareto point has H1 <= 0.4 m (0.10 x the modified sine's 4): the least H1 (1) is taken" == tight["note"]
    assert tight["note"] in (tmp_path / "o.log").read_text()
    _, _, failed = _tables(tmp_path, "failed", "nan")
    lost = optimum_step(rule, pareto, history, tmp_path / "o.json", None, failed, "g000-i006")
    assert (lost["id"], lost["met"]) == (pareto_knee(pareto), False) and "the knee is taken" in lost["note"]


def pareto_knee(pareto):
    rows = read_csv(pareto)
    return rows[knee_index(np.array([[float(r["H1"]), float(r["H2"])] for r in rows]))]["id"]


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
    assert logs == [
        "convergence.log",
        "curves.log",
        "optimum.log",
        "pareto_front.log",
        "response.log",
        "speedup.log",
        "standards.log",
    ]


def test_default_optimum_is_the_least_H2_within_the_best_standard_curve(study):
    root = study / "results/rep"
    opt = json.loads((root / "report/optimum.json").read_text())
    verdicts = {r["id"]: r for r in read_csv(root / "gen000/verdicts.csv")}
    ms = verdicts["g000-i006"]  # standard curve No. 7
    # the best standard curve: least H2 among generation 0's standard curves (the first 12 of Table I) with H1
    # no higher than the modified sine's
    standards = [(p["parent1"], verdicts[p["id"]]) for p in read_csv(root / "gen000/population.csv")]
    inside = [(n, v) for n, v in standards if v["status"] == "ok" and float(v["H1"]) <= float(ms["H1"])]
    name, best = min(inside, key=lambda nv: (float(nv[1]["H2"]), float(nv[1]["H1"])))
    pareto = read_csv(root / "pareto.csv")
    assert opt["rule"] == "min_H2_vs_best_standard" and opt["units"] == "rad"
    assert opt["reference_H1"] == pytest.approx(float(ms["H1"]), rel=1e-12)
    assert opt["best_standard"]["name"] == name and opt["best_standard"]["id"] == best["id"]
    assert opt["best_standard"]["H1"] == pytest.approx(float(best["H1"]), rel=1e-12)
    margin = min(0.75 * float(ms["H1"]), float(best["H1"]))
    # per bound, the least H2 within it: the margin's pick when it is 30 % below the best standard's H2 (or
    # no pick is), else the best standard's H1 bound's; with neither, the least H1
    picks = [
        (bound, min(within, key=lambda r: float(r["H2"])))
        for bound in (margin, float(best["H1"]))
        if (within := [r for r in pareto if float(r["H1"]) <= bound])
    ]
    clear = [(b, r) for b, r in picks if float(r["H2"]) <= 0.7 * float(best["H2"])]
    bound, want = (clear or picks or [(None, min(pareto, key=lambda r: float(r["H1"])))])[0]
    assert opt["id"] == want["id"] and opt["met"] is (bound == margin)
    assert (opt["note"] == "") is opt["met"]
    assert opt["note"] in (root / "report/logs/optimum.log").read_text()
    # the optimum's curve CSV is the Pareto curve itself
    assert np.allclose(
        np.loadtxt(root / "report/optimum_curve.csv", delimiter=",", skiprows=1),
        np.loadtxt(root / opt["curve_csv"], delimiter=",", skiprows=1),
        rtol=0,
        atol=0,
    )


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
        v, row = verdicts[p["id"]], by_name[p["parent1"]]
        if v["status"] == "invalid":  # over the default drive limits: never evaluated, and the table says why
            assert "over the drive limits" in v["message"] and row["H1"] == "" and "drive" in row["feasible"]
            continue
        assert float(row["H1"]) == pytest.approx(float(v["H1"]), rel=1e-5)
        assert float(row["H2"]) == pytest.approx(float(v["H2"]), rel=1e-5)
    # the 4 left out of generation 0 (population 12 < 16) are evaluated for the report
    late = [r for r in rows[1:] if r["source"].startswith("evaluated for the report")]
    assert [r["curve"] for r in late] == [
        "unsymmetrical-poly7",
        "unsymmetrical-cycloidal",
        "ferguson-iv",
        "makino-trapezoid",
    ]
    assert all(float(r["H1"]) > 0 for r in late)
    opt = json.loads((root / "report/optimum.json").read_text())
    assert rows[0]["curve"] == f"optimum {opt['id']}" and float(rows[0]["H1"]) == pytest.approx(opt["H1"], rel=1e-5)


def test_report_speedup_is_the_search_on_the_optimum_and_the_modified_sine_at_its_times(study):
    """The report's speed-up against an independent run of the search on the same surrogate, optimum and
    machine, and the modified sine's runs against direct evaluations at the same index times."""
    from sloshopt.curves.curve import read_curve_csv
    from sloshopt.curves.standard import standard_curve
    from sloshopt.evaluators import SurrogateEvaluator
    from sloshopt.physics.motion import MotionParams
    from sloshopt.physics.pendulum import PendulumParams
    from sloshopt.study.speedup import SpeedupSearch, find_speedup

    root = study / "results/rep"
    got = json.loads((root / "report/speedup.json").read_text())
    curve = read_curve_csv(root / "report/optimum_curve.csv")
    motion, pendulum = MotionParams(), PendulumParams()  # the schema's machine and pendulum

    def evaluate(c, m, t_r):
        return SurrogateEvaluator(m, pendulum, t_r).evaluate([c])[0]

    want = find_speedup(
        evaluate, curve, standard_curve("modified-sine"), SpeedupSearch(motion, 0.6, rel_tol=0.01)
    ).as_dict()
    assert (
        got["status"] == want["status"] == "found"
        and got["curve"] == json.loads((root / "report/optimum.json").read_text())["id"]
    )
    for key in ("t_f_s", "index_time_reduction", "throughput_gain", "reference_H1", "reference_H2"):
        assert got[key] == pytest.approx(want[key], rel=1e-6), key
    assert got["evaluations"] == want["evaluations"] and len(got["probes"]) == len(want["probes"])
    assert got["throughput_gain"] == pytest.approx(1.5 / (got["t_f_s"] + 1.5 - 0.45) - 1, rel=1e-12)
    ms = standard_curve("modified-sine")
    times = sorted({p["t_f"] for p in got["probes"]})
    assert [r["t_f"] for r in got["reference_runs"]] == sorted(times, key=lambda t: (t != 0.45, t))
    for run in got["reference_runs"]:
        shift = run["t_f"] - 0.45
        r = evaluate(ms, MotionParams(t_f=run["t_f"], t_c=1.5 + shift), 0.6 + shift)
        assert (run["H1"], run["H2"]) == pytest.approx((r.H1, r.H2), rel=1e-9)
    assert got["runs"] == got["evaluations"] + len(times) - 1


def test_no_speedup_in_the_report_when_its_mesh_is_none(tmp_path):
    out = run_snakemake(tmp_path, "-n", "--config", *STUDY, "speedup={mesh: none}")
    assert "report_speedup" not in out.stdout and "report_pareto" in out.stdout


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
    config.write_text("optimum:\n  rule: min_H2_with_H1_margin\n  H1_margin: 0.1\n")
    run_snakemake(study, "--cores", "2", "--configfile", str(config), "--config", *STUDY)
    opt = json.loads((study / "results/rep/report/optimum.json").read_text())
    ms = {r["id"]: r for r in read_csv(study / "results/rep/gen000/verdicts.csv")}["g000-i006"]
    within = [r for r in pareto if float(r["H1"]) <= 0.9 * float(ms["H1"])]
    assert within and opt["met"] is True and opt["id"] == min(within, key=lambda r: float(r["H2"]))["id"]
    config.write_text("optimum:\n  rule: knee\n")
    run_snakemake(study, "--cores", "2", "--configfile", str(config), "--config", *STUDY)
    opt = json.loads((study / "results/rep/report/optimum.json").read_text())
    assert opt["rule"] == "knee" and opt["id"] == pareto_knee(study / "results/rep/pareto.csv")


def test_margin_rule_without_the_modified_sine_takes_the_knee_and_says_so(tmp_path):
    config = tmp_path / "margin.yaml"
    config.write_text("optimum:\n  rule: min_H2_with_H1_margin\n")
    small = [a for a in STUDY if not a.startswith(("population=", "generations="))] + ["population=6", "generations=2"]
    proc = run_snakemake(tmp_path, "--cores", "1", "--configfile", str(config), "--config", *small)
    assert "never evaluates" in proc.stderr and "population >= 7" in proc.stderr
    root = tmp_path / "results/rep"
    opt = json.loads((root / "report/optimum.json").read_text())
    assert opt["met"] is False and "the knee is taken" in opt["note"]
    assert opt["id"] == pareto_knee(root / "pareto.csv")


def test_missing_H1_bound_stops_before_any_job(tmp_path):
    config = tmp_path / "bounded.yaml"
    config.write_text("optimum:\n  rule: min_H2_with_H1_bound\n")
    proc = run_snakemake(tmp_path, "--cores", "1", "--configfile", str(config), "--config", *STUDY, check=False)
    assert proc.returncode != 0
    assert "optimum.H1_bound" in proc.stdout + proc.stderr
    assert not (tmp_path / "results").exists()
