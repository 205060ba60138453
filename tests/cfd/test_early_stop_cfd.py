"""Early stopping on real interFoam runs (smoke mesh, the modified sine, default bottle).

The run to the end gives the reference h_max(t) from its monitors.  Against a known
result 10 % below it in both objectives the same curve must stop, at the very time step
where ``first_dominated`` finds the reference's running bounds dominated (the solver is
deterministic: the stopped run's monitors are the reference's up to there), with those
bounds as H1, H2 and well before t_c.  Against a known result that does not dominate the
final values (5 % above in H1), it must run to the end and give the reference's H1, H2
exactly.  Three smoke runs, about a minute.
"""

from __future__ import annotations

import pytest
from conftest import require_interfoam
from sloshopt.curves.standard import standard_curve
from sloshopt.evaluators.cfd import CFDEvaluator, CFDSettings
from sloshopt.evaluators.early_stop import first_dominated
from sloshopt.foam import monitor_series

pytestmark = pytest.mark.cfd

T_R = 0.6


@pytest.fixture(scope="module")
def evaluator(tmp_path_factory):
    require_interfoam()
    return CFDEvaluator(CFDSettings(mesh="smoke", t_r=T_R, work_dir=tmp_path_factory.mktemp("early_stop")))


@pytest.fixture(scope="module")
def reference(evaluator):
    result = evaluator.evaluate_one(standard_curve("modified-sine"))
    assert result.ok, result.message
    return result


def test_a_dominated_run_stops_at_the_first_dominated_step(evaluator, reference):
    known = [[0.9 * reference.H1, 0.9 * reference.H2]]
    result = evaluator.evaluate_one(standard_curve("modified-sine"), index=1, stop_against=known)
    assert result.status == "stopped", result.message
    mon = monitor_series(reference.info.case_dir)
    expected = first_dominated(mon.t, mon.h, T_R, known)
    assert result.info.stopped_at_s == expected.t_s
    assert (result.H1, result.H2) == (expected.H1, expected.H2)
    assert result.H1 <= reference.H1 and result.H2 <= reference.H2
    assert result.info.stopped_by == known[0]
    assert T_R <= result.info.stopped_at_s <= result.info.last_time_s < 1.5 - 0.2
    assert result.t[-1] <= expected.t_s + 1e-9  # the series ends where it was dominated
    assert result.info.steps["log.interFoam"] < reference.info.steps["log.interFoam"]
    # the solver's CPU seconds: its own (one rank), at most its wall seconds, and fewer for the stopped run
    for r in (result, reference):
        assert 0 < r.info.cpu_s["log.interFoam"] <= 1.05 * r.info.steps["log.interFoam"]
    assert result.info.cpu_s["log.interFoam"] < reference.info.cpu_s["log.interFoam"]


def test_a_run_that_is_not_dominated_runs_to_the_end(evaluator, reference):
    known = [[1.05 * reference.H1, 0.5 * reference.H2], [0.5 * reference.H1, 1.05 * reference.H2]]
    result = evaluator.evaluate_one(standard_curve("modified-sine"), index=2, stop_against=known)
    assert result.ok, result.message
    assert (result.H1, result.H2) == (reference.H1, reference.H2)
    assert result.info.last_time_s == pytest.approx(1.5)
