"""A small screened CFD study for real: interFoam in the loop, model-picked runs, confirmation."""

import json

import numpy as np
import pytest
from conftest import read_csv, run_snakemake
from sloshopt.foam import FoamNotFound, find_openfoam

try:
    find_openfoam()
except FoamNotFound as exc:  # pragma: no cover - only where OpenFOAM cannot be installed
    pytest.skip(f"OpenFOAM is missing, so the CFD study cannot run: {exc}", allow_module_level=True)

pytestmark = pytest.mark.cfd

# A short cycle (t_c 0.7 s) keeps each smoke run near 10 s; the confirmation uses the
# loop's own mesh here, so confirmed values must equal the loop's (serial interFoam is
# deterministic), which checks that every slot carries the right curve.
CONFIG = [
    "evaluator=cfd",
    "mode=screened",
    "generations=2",
    "population=4",
    "study=cs",
    "t_c=0.7",
    "cfd={mesh: smoke}",
    "screening={evaluations: 2, pool: 8, min_results: 3}",
    "confirm={mesh: smoke, count: 2}",
    "surrogate_seeds={count: 0}",
    "speedup={tolerance: 0.2}",
]  # the widest bracket: fewest runs


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    work = tmp_path_factory.mktemp("cfdstudy")
    proc = run_snakemake(work, "--cores", "2", "--config", *CONFIG, timeout=1200)
    return work / "results" / "cs", proc.stdout + proc.stderr


def test_loop_spends_the_stated_budget_with_model_picks(study):
    root, output = study
    history = read_csv(root / "history.csv")
    assert [int(h["evaluations"]) for h in history] == [4, 6]
    assert "evaluations     6/6" in output
    picks = read_csv(root / "gen001/predictions.csv")
    assert len(picks) == 2 and {p["model"] for p in picks} == {"gp"}
    assert len(list((root / "gen001/eval").glob("*.json"))) == 2
    # the model's held-out accuracy is measured on the generation's finished runs (not the stopped ones)
    finished = [v for v in read_csv(root / "gen001/verdicts.csv") if v["status"] == "ok"]
    assert (history[1]["model_rel_err_H1"] not in ("", "None")) == bool(finished)


def test_early_stopping_stops_only_runs_an_earlier_result_dominates(study):
    """Generation 1's runs were checked against generation 0's results: a stopped run's lower
    bounds are dominated by one of them and it stopped before t_c (what it saves: the solver's
    time is the machine's, so the simulated time solved is what is compared)."""
    root, output = study
    known = np.array(
        [[float(v["H1"]), float(v["H2"])] for v in read_csv(root / "gen000/verdicts.csv") if v["status"] == "ok"]
    )
    gen1 = read_csv(root / "gen001/verdicts.csv")
    assert {v["status"] for v in gen1} <= {"ok", "stopped"}
    for v in gen1:
        bounds = np.array([float(v["H1"]), float(v["H2"])])
        dominated = np.any(np.all(known <= bounds, axis=1) & np.any(known < bounds, axis=1))
        if v["status"] == "stopped":
            result = json.loads((root / f"gen001/eval/{v['id']}.json").read_text())
            assert dominated and result["stopped_by"] in known.tolist()
            assert float(v["solved_to_s"]) < 0.7
        else:
            assert not dominated and float(v["solved_to_s"]) == pytest.approx(0.7)
    stopped = sum(v["status"] == "stopped" for v in gen1)
    assert (f"({stopped} stopped early" in output) == (stopped > 0)
    pareto = {r["id"] for r in read_csv(root / "pareto.csv")}
    assert not pareto & {v["id"] for v in gen1 if v["status"] == "stopped"}


def test_confirmation_reproduces_the_loop_on_the_same_mesh(study):
    root, _ = study
    rows = {r["slot"]: r for r in read_csv(root / "confirm/confirmed.csv")}
    assert set(rows) == {"c00", "c01", "modified-sine"}
    for slot in ("c00", "c01"):
        r = rows[slot]
        assert r["status"] == "ok"
        assert float(r["H1"]) == pytest.approx(float(r["loop_H1"]), rel=1e-9)
        assert float(r["H2"]) == pytest.approx(float(r["loop_H2"]), rel=1e-9)
    ms = rows["modified-sine"]
    assert ms["status"] == "ok" and np.isnan(float(ms["loop_H1"]))  # not among the 4 seeds of this population
    assert 0.005 < float(ms["H1"]) < 0.05  # a level rise of millimetres to centimetres


def test_optimum_comes_from_the_confirmed_values(study):
    root, _ = study
    opt = json.loads((root / "report/optimum.json").read_text())
    rows = {r["slot"]: r for r in read_csv(root / "confirm/confirmed.csv")}
    assert opt["slot"] in ("c00", "c01")
    # chosen on the zero-step values: each confirmed curve ran again at half the step (confirm.step_ratio 2)
    assert opt["values"] == "extrapolated"
    assert opt["H1"] == pytest.approx(float(rows[opt["slot"]]["H1_extrapolated"]))
    assert (root / opt["result_json"]).exists() and (root / opt["curve_csv"]).exists()
    for name in (
        "confirmation.png",
        "model_accuracy.png",
        "response_vs_modified_sine.png",
        "pareto_front.png",
        "liquid_optimum_vs_modified_sine.png",
        "liquid_same_instants.png",
        "liquid_frames_optimum.png",
    ):
        assert (root / "report" / name).stat().st_size > 10_000


def test_the_refined_step_gives_first_order_extrapolation_and_gci(study):
    """Richardson for a first-order scheme at step ratio 2: f_0 = 2 f_fine - f_coarse; Roache's GCI
    with an assumed order: 3 |f_fine - f_coarse|."""
    root, output = study
    assert "each curve at its step and at 1/2 of it" in output
    for r in read_csv(root / "confirm/confirmed.csv"):
        assert r["status"] == "ok"
        for h in ("H1", "H2"):
            coarse, fine = float(r[h]), float(r[f"{h}_refined"])
            assert float(r[f"{h}_extrapolated"]) == pytest.approx(2 * fine - coarse, rel=1e-9)
            assert float(r[f"{h}_u"]) == pytest.approx(3 * abs(fine - coarse), rel=1e-9)
        assert float(r["H2_refined"]) != float(r["H2"])  # the second run is at another step (H1 may sit at the top)
    refined = json.loads((root / "confirm/refined/c00.json").read_text())
    shipped = json.loads((root / "confirm/eval/c00.json").read_text())
    assert refined["mesh"] == "smoke-step-2" and refined["cells"] == shipped["cells"]


def test_the_liquid_reruns_reproduce_the_confirmed_values(study):
    # The pictures come from reruns with fields kept, on the confirmation's mesh.  Writing every
    # 10 ms makes the solver land its time steps on the write times, which moves H1, H2 a little
    # (measured 0.05 % over the default 1.5 s cycle, up to 0.6 % for H2 in this short one).
    import re

    root, _ = study
    opt = json.loads((root / "report/optimum.json").read_text())
    ms = {r["slot"]: r for r in read_csv(root / "confirm/confirmed.csv")}["modified-sine"]
    log = (root / "report/logs/liquid.log").read_text()
    got = [tuple(float(v) / 1e3 for v in m) for m in re.findall(r"H1 ([\d.]+) mm H2 ([\d.]+) mm", log)]
    assert len(got) == 2
    assert got[0] == pytest.approx((opt["H1_as_run"], opt["H2_as_run"]), rel=2e-2)  # the optimum's own-step values
    assert got[1] == pytest.approx((float(ms["H1"]), float(ms["H2"])), rel=2e-2)
    series = root / "report/liquid/optimum.surface.pvd"
    assert series.is_file() and len(list((root / "report/liquid").glob("optimum.surface/*.vtp"))) > 50
    assert sum(f.stat().st_size for f in (root / "report/liquid").rglob("*") if f.is_file()) < 30e6  # cases trimmed


def test_the_report_speedup_starts_from_the_confirmed_runs_and_meets_at_its_answer(study):
    """The search's design-point runs are the confirmation's (same mesh, step and machine: serial
    interFoam repeats them to the bit); at the t_f it gives, the optimum is within both of the
    modified sine's values, and the throughput follows from the kept dwell."""
    root, output = study
    got = json.loads((root / "report/speedup.json").read_text())
    opt = json.loads((root / "report/optimum.json").read_text())
    ms = {r["slot"]: r for r in read_csv(root / "confirm/confirmed.csv")}["modified-sine"]
    assert "the report's speed-up" in output and got["mesh"] == "smoke" and got["curve"] == opt["id"]
    assert (got["reference_H1"], got["reference_H2"]) == pytest.approx((float(ms["H1"]), float(ms["H2"])), rel=1e-9)
    design = next(p for p in got["probes"] if p["t_f"] == 0.45)
    assert (design["H1"], design["H2"]) == pytest.approx((opt["H1_as_run"], opt["H2_as_run"]), rel=1e-9)
    assert got["status"] in ("found", "none"), got["message"]
    for p in got["probes"]:
        assert p["meets"] == (p["status"] == "ok" and p["H1"] <= got["reference_H1"] and p["H2"] <= got["reference_H2"])
    if got["status"] == "found":
        at = next(p for p in got["probes"] if p["t_f"] == got["t_f_s"])
        assert at["meets"] and got["throughput_gain"] == pytest.approx(0.7 / (got["t_f_s"] + 0.7 - 0.45) - 1)
    assert len(got["reference_runs"]) == len({p["t_f"] for p in got["probes"]})
    assert (root / "report/speedup.png").stat().st_size > 10_000
