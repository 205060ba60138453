"""The progress line of a generation: what a user reads while a study runs."""

from sloshopt.study.steps import progress_line

SUMMARY = {
    "generation": 3,
    "evaluations": 68,
    "budget": 148,
    "best_H1": 0.0114315,
    "best_H2": 0.00300296,
    "hypervolume": 7.917e-4,
    "model_rho_H1": 0.91,
    "model_rho_H2": None,
}


def test_cfd_levels_print_in_mm():
    line = progress_line({**SUMMARY, "units": "m"})
    assert "evaluations    68/148" in line
    assert "best H1 11.43 best H2 3.003 mm" in line
    assert "hypervolume 791.7 mm²" in line  # m² -> mm²: 1e6
    assert "model rho H1 0.91 H2 -" in line


def test_surrogate_angles_keep_their_unit():
    line = progress_line({**SUMMARY, "units": "rad", "best_H1": 0.437, "best_H2": 0.0097, "hypervolume": 0.05})
    assert "best H1 0.437 best H2 0.0097 rad" in line
    assert "hypervolume 0.05 rad²" in line


def test_an_envelope_study_counts_its_cfd_runs_against_the_most_it_may_take():
    """3 operating points: at most 3 runs a curve; points not run (the curve already dominated) are not counted."""
    from sloshopt.evaluators.base import PointResult, Result, RunInfo, Status
    from sloshopt.study.steps import solver_cost

    envelope = Result(
        Status.STOPPED,
        0.02,
        0.01,
        "m",
        info=RunInfo(
            solver_s=30.0,
            points=[
                PointResult(1.0, None, "ok", None, None, saved_s=0.0),
                PointResult(1.0, None, "stopped", None, None, saved_s=4.0),
                PointResult(1.0, None, "not run", None, None, saved_s=12.0),
            ],
        ),
    )
    design = Result(Status.OK, 0.02, 0.01, "m", info=RunInfo(solver_s=15.0))
    over_the_drive = Result(Status.INVALID, float("nan"), float("nan"), "m")  # never run
    cost = solver_cost([envelope, design, over_the_drive], t_c=1.5)
    assert cost["cfd_runs"] == 3 and cost["solver_s"] == 45.0 and cost["solver_saved_s"] == 16.0
    line = progress_line(
        {**SUMMARY, "units": "m", "budget": 104, "run_budget": 312, "cfd_runs": 95, "solver_s": 1956.0}
    )
    assert "CFD runs 95/312 at most  interFoam 1956 s" in line
    assert "CFD runs" not in progress_line({**SUMMARY, "units": "m", "run_budget": 148, "solver_s": 10.0})


def test_results_taken_from_the_store_are_counted_apart_from_the_cfd_runs(tmp_path):
    """A stored result is no interFoam run: the generation counts it as stored (a single-point result and an
    envelope's point alike), its verdicts.csv row keeps the store key, and the progress line says so."""
    from sloshopt.evaluators.base import PointResult, Result, RunInfo, Status
    from sloshopt.study.records import read_verdicts, verdict_header, verdict_row, write_csv
    from sloshopt.study.steps import solver_cost

    ran = Result(Status.OK, 0.02, 0.01, "m", info=RunInfo(steps={"log.interFoam": 15.0}, last_time_s=1.5))
    stored = Result(Status.OK, 0.02, 0.01, "m", info=RunInfo(last_time_s=1.5, stored="ab" * 32))
    envelope = Result(
        Status.OK,
        0.02,
        0.01,
        "m",
        info=RunInfo(
            steps={"log.interFoam": 20.0},
            points=[
                PointResult(1.0, None, "ok", 0.02, 0.01, stored=True),
                PointResult(0.9, None, "ok", 0.02, 0.01),
            ],
        ),
    )
    results = [ran, stored, envelope]
    header = verdict_header(results)
    assert header[-1] == "stored" and verdict_header([ran]) == header[: header.index("stored")]
    write_csv(tmp_path / "verdicts.csv", header, (verdict_row(str(i), r, header) for i, r in enumerate(results)))
    back = read_verdicts(tmp_path / "verdicts.csv")
    assert back[1].info.stored == "ab" * 32 and back[0].info.stored is None
    assert [p.stored for p in back[2].info.points] == [True, False]
    cost = solver_cost(back, t_c=1.5)
    assert cost["cfd_runs"] == 2 and cost["stored_runs"] == 2 and cost["solver_s"] == 35.0
    assert "stored_runs" not in solver_cost(back[:1], t_c=1.5)
    line = progress_line({**SUMMARY, "units": "m", "solver_s": 35.0, "stored_runs": 2})
    assert "interFoam 35 s  2 from the store (not run)" in line
