"""Early stopping: a run is stopped exactly when a known result dominates its running lower bounds,
and that happens if and only if the known result dominates the run's final (H1, H2).

The bounds are checked against brute-force maxima of each prefix of the series; the
"if and only if" (bounds only grow, and never pass the final values) on random series.
A stopped run's bounds then rank behind the result that dominates them, are left out of
the model's training data and never reach the Pareto set.
"""

from __future__ import annotations

import csv

import numpy as np
import pytest
from sloshopt.evaluators.base import Result
from sloshopt.evaluators.early_stop import first_dominated, front_of, running_bounds
from sloshopt.optimize.operators import objectives_and_constraints
from sloshopt.study import records
from sloshopt.study.steps import finalize_step, known_results, training_data

T_R = 0.6


def sloshing(t, amplitude=0.012, f=4.1, zeta=0.02, t_f=0.45):
    """A level rise that grows during the move and rings down after it, m."""
    envelope = np.where(t < t_f, t / t_f, np.exp(-2 * np.pi * f * zeta * (t - t_f)))
    return amplitude * envelope * np.sin(2 * np.pi * f * t)


def final(t, h):
    return h.max(), h[t >= T_R].max()


def dominates(a, b):
    return bool(np.all(a <= b) and np.any(a < b))


def test_running_bounds_are_the_maxima_of_each_prefix():
    t = np.linspace(0, 1.5, 1501)
    h = sloshing(t)
    lb1, lb2 = running_bounds(t, h, T_R)
    for k in range(0, len(t), 37):
        assert lb1[k] == h[: k + 1].max()
        late = h[: k + 1][t[: k + 1] >= T_R]
        assert lb2[k] == (late.max() if late.size else -np.inf)
    assert (lb1[-1], lb2[-1]) == final(t, h)


def test_a_run_stops_at_the_first_step_a_known_result_dominates_its_bounds():
    t = np.linspace(0, 1.5, 1501)
    h = sloshing(t)
    H1, H2 = final(t, h)
    known = np.array([[0.9 * H1, 0.9 * H2], [2 * H1, 0.1 * H2]])  # the first dominates the final result
    point = first_dominated(t, h, T_R, known)
    assert point is not None and point.by == (0.9 * H1, 0.9 * H2)
    k = int(np.flatnonzero(t == point.t_s)[0])
    lb1, lb2 = running_bounds(t, h, T_R)
    assert dominates(known[0], np.array([lb1[k], lb2[k]]))
    assert not any(dominates(f, np.array([lb1[k - 1], lb2[k - 1]])) for f in known)  # not one step earlier
    assert (point.H1, point.H2) == (lb1[k], lb2[k])
    assert point.H1 <= H1 and point.H2 <= H2  # lower bounds of the final values
    assert point.t_s >= T_R  # nothing is known of H2 before t_r


@pytest.mark.parametrize("seed", range(20))
def test_stopped_if_and_only_if_the_final_result_is_dominated(seed):
    rng = np.random.default_rng(seed)
    t = np.sort(rng.uniform(0, 1.5, 400))
    h = sloshing(t, amplitude=rng.uniform(0.005, 0.02), f=rng.uniform(3, 6), zeta=rng.uniform(0.005, 0.05))
    H = np.array(final(t, h))
    for _ in range(30):
        known = H * rng.uniform(0.8, 1.2, size=(rng.integers(1, 4), 2))
        point = first_dominated(t, h, T_R, known)
        assert (point is not None) == any(dominates(f, H) for f in known)


def test_equal_to_a_known_result_is_not_dominated():
    t = np.linspace(0, 1.5, 301)
    h = sloshing(t)
    assert first_dominated(t, h, T_R, np.array([final(t, h)])) is None
    assert first_dominated(t, h, T_R, np.empty((0, 2))) is None


def test_the_front_of_known_results_keeps_only_the_non_dominated_finite_ones():
    F = np.array([[1.0, 5.0], [2.0, 2.0], [3.0, 3.0], [5.0, 1.0], [np.inf, np.inf], [2.0, 2.0]])
    assert front_of(F).tolist() == [[1.0, 5.0], [2.0, 2.0], [5.0, 1.0], [2.0, 2.0]]


def _verdicts(path, rows):
    records.write_csv(path, records.VERDICT_HEADER, rows)
    return path


def test_stopped_runs_rank_on_their_bounds_leave_the_model_out_and_are_not_known_results(tmp_path, preset_samples):
    samples = preset_samples[:3]
    results = [
        Result("ok", 0.010, 0.004, "m"),
        Result("stopped", 0.012, 0.005, "m"),
        Result("failed", np.nan, np.nan, "m"),
    ]
    F, G = objectives_and_constraints(results, samples)
    assert F[:2].tolist() == [[0.010, 0.004], [0.012, 0.005]] and np.isinf(F[2]).all()
    assert G[:2, 2].tolist() == [0.0, 0.0] and G[2, 2] == 1.0
    ids = records.individual_ids(0, 3)
    pop = tmp_path / "population.npz"
    records.write_population(pop, tmp_path / "population.csv", ids, samples, [("a", "")] * 3, [0] * 3)
    ver = _verdicts(tmp_path / "verdicts.csv", [records.verdict_row(i, r) for i, r in zip(ids, results)])
    _, train_F, _ = training_data(0.0, [pop], [ver])
    assert np.isfinite(train_F[0]).all() and not np.isfinite(train_F[1:]).any()
    assert known_results([ver]).tolist() == [[0.010, 0.004]]


def test_a_stopped_run_never_reaches_the_pareto_set(tmp_path, preset_samples):
    """A stopped run whose bounds look better than every measured survivor (its dominating
    result has left the population) is still not on the front."""
    from sloshopt.study.config import StudySettings

    settings = StudySettings.from_config({"evaluator": "surrogate", "generations": 1, "population": 4})
    surv = tmp_path / "survivors.npz"
    F = np.array([[0.010, 0.004], [0.009, 0.003], [0.011, 0.002]])
    records.save_npz(
        surv,
        ids=np.array(["g000-i000", "g000-i001", "g000-i002"]),
        samples=preset_samples[:3],
        F=F,
        G=np.zeros((3, 4)),
        stopped=np.array([False, True, False]),
        rank=np.zeros(3, int),
        crowding=np.zeros(3),
        hv_ref=np.array([1.0, 1.0]),
        evaluations=3,
    )
    summary = tmp_path / "summary.json"
    summary.write_text('{"generation": 0}')
    finalize_step(
        settings.evaluator, surv, [summary], tmp_path / "pareto.csv", tmp_path / "pareto", tmp_path / "history.csv"
    )
    with open(tmp_path / "pareto.csv", newline="") as fh:
        assert [r["id"] for r in csv.DictReader(fh)] == ["g000-i000", "g000-i002"]
