"""``envelope: {aggregate: worst_ratio}``: each curve's objectives are its largest H1 and H2 over the points,
each divided by the reference curve's at the same point, the points and the reference run here by hand."""

import math
from pathlib import Path

import numpy as np
import pytest
from sloshopt.curves.curve import Curve
from sloshopt.curves.standard import standard_curve
from sloshopt.evaluators import SurrogateEvaluator
from sloshopt.evaluators.base import Result, RunInfo, Status, write_result
from sloshopt.optimize.model import Prediction
from sloshopt.physics.motion import MotionParams
from sloshopt.study import steps
from sloshopt.study.config import ConfigError, StudySettings
from sloshopt.study.envelope import OperatingPoint, as_ratio, worst_case
from sloshopt.study.records import read_verdicts
from sloshopt.study.reference import ReferenceError, curve_step, point_step, read_reference, table_step

SCALES = [0.9, 1.0, 1.1]
CURVES = ("cycloidal", "modified-trapezoid", "poly5")


def _settings(**envelope):
    return StudySettings.from_config(
        {"evaluator": "surrogate", "envelope": {"t_f_scale": SCALES, "aggregate": "worst_ratio", **envelope}}
    )


def _by_hand(settings, curves) -> np.ndarray:
    """(P, B, 2) H1, H2 of ``curves`` at each index time, the surrogate run directly: t_f scaled, the dwell
    t_c - t_f and the delay t_r - t_f kept."""
    m, out = settings.motion, []
    for s in SCALES:
        t_f = s * m.t_f
        motion = MotionParams(R_w=m.R_w, theta_f=m.theta_f, t_f=t_f, t_c=m.t_c - m.t_f + t_f, tau=m.tau)
        results = SurrogateEvaluator(motion, settings.pendulum, settings.t_r - m.t_f + t_f).evaluate(curves)
        out.append([[r.H1, r.H2] for r in results])
    return np.array(out)


def _study_reference(settings, tmp_path: Path):
    """The reference as the study runs it: its seed curve, one run per point, reference.csv read back."""
    seeds = tmp_path / "seeds.npz"
    steps.write_seeds([], settings.n_points, seeds, tmp_path / "seeds.csv")
    curve_step(settings.reference_curve, seeds, tmp_path / "curve.npz", tmp_path / "curve.csv")
    evaluation, jsons = settings.evaluation(drive=False), []
    for p in settings.envelope:
        jsons.append(tmp_path / f"{p.label}.json")
        point_step(evaluation.at_point(p), tmp_path / "curve.npz", jsons[-1])
    table_step(settings.reference_curve, list(settings.envelope), jsons, tmp_path / "reference.csv")
    return read_reference(tmp_path / "reference.csv")


def test_objectives_are_the_largest_ratios_to_the_reference_at_each_point(tmp_path):
    settings = _settings()
    curves = [standard_curve(n) for n in CURVES]
    reference = _study_reference(settings, tmp_path)
    got = steps.evaluate_batch(settings.evaluation(), curves, reference)
    H = _by_hand(settings, curves)  # (P, B, 2)
    H_ref = _by_hand(settings, [standard_curve("modified-sine")])[:, 0]  # (P, 2)
    assert np.array([reference[p.label] for p in settings.envelope]) == pytest.approx(H_ref, rel=1e-6)
    for k, r in enumerate(got):
        ratios = [[H[p, k, 0] / H_ref[p, 0], H[p, k, 1] / H_ref[p, 1]] for p in range(len(SCALES))]
        assert r.status == Status.OK and r.units == "ratio"
        assert r.H1 == pytest.approx(max(q[0] for q in ratios), rel=1e-6)
        assert r.H2 == pytest.approx(max(q[1] for q in ratios), rel=1e-6)
        assert np.array([[q.H1_ratio, q.H2_ratio] for q in r.info.points]) == pytest.approx(np.array(ratios), rel=1e-6)
        assert np.array([[q.H1, q.H2] for q in r.info.points]) == pytest.approx(H[:, k], rel=1e-6)
        worst = r.info.aggregates["worst"]
        assert (worst["H1"], worst["H2"]) == pytest.approx(tuple(H[:, k].max(axis=0)), rel=1e-6)
        assert worst["units"] == "rad"
        assert r.info.aggregates["worst_ratio"]["H1"] == r.H1
    # the worst ratio and the worst case come from different points for some curve (else nothing is shown)
    assert any(r.info.aggregates["worst"]["worst_point"] != r.info.worst_point for r in got)


def test_the_reference_against_itself_is_one_at_every_point(tmp_path):
    settings = _settings()
    reference = _study_reference(settings, tmp_path)
    r = steps.evaluate_batch(settings.evaluation(), [standard_curve("modified-sine")], reference)[0]
    assert (r.H1, r.H2) == pytest.approx((1.0, 1.0), rel=1e-12)
    assert all(q.H1_ratio == pytest.approx(1.0) and q.H2_ratio == pytest.approx(1.0) for q in r.info.points)


def test_another_standard_curve_can_be_the_reference(tmp_path):
    settings = _settings(reference="cycloidal")
    reference = _study_reference(settings, tmp_path)
    r = steps.evaluate_batch(settings.evaluation(), [standard_curve("cycloidal")], reference)[0]
    assert (r.H1, r.H2) == pytest.approx((1.0, 1.0), rel=1e-12)


def test_statuses_keep_their_meaning_for_ratios():
    points = [OperatingPoint(0.9), OperatingPoint(1.1)]
    reference = {"tf0.9": (0.02, 0.01), "tf1.1": (0.01, 0.002)}
    ok = Result(Status.OK, 0.010, 0.004, "m")
    stopped = Result(Status.STOPPED, 0.012, 0.003, "m")  # lower bounds: so are their ratios
    top = Result(Status.REACHED_TOP, 0.030, 0.001, "m")
    r = worst_case(points, [ok, stopped], reference)
    assert r.status == Status.STOPPED and (r.H1, r.H2) == pytest.approx((1.2, 1.5))
    assert worst_case(points, [top, ok], reference).status == Status.REACHED_TOP
    diverged = Result(Status.DIVERGED, np.nan, np.nan, "m", message="time step collapsed")
    bad = worst_case(points, [ok, diverged], reference)
    assert bad.status == Status.DIVERGED and math.isnan(bad.H1) and "tf1.1" in bad.message


def test_a_reference_not_measured_at_every_point_stops_the_study(tmp_path):
    points = [OperatingPoint(0.9), OperatingPoint(1.1)]
    jsons = [tmp_path / "a.json", tmp_path / "b.json"]
    write_result(Result(Status.OK, 0.02, 0.01, "m"), jsons[0])
    write_result(Result(Status.REACHED_TOP, 0.05, 0.01, "m"), jsons[1])  # H1 a lower bound: no ratio
    with pytest.raises(ReferenceError, match="tf1.1: reached_top"):
        table_step("modified-sine", points, jsons, tmp_path / "reference.csv", tmp_path / "table.log")
    assert "tf1.1: reached_top" in (tmp_path / "table.log").read_text()
    assert not (tmp_path / "reference.csv").exists()


class _Recording:
    """A point's evaluator that records what it is stopped against and gives fixed values."""

    def __init__(self, seen: list, values: tuple[float, float]):
        self.seen, self.values = seen, values

    def evaluate_one(self, curve, case_dir=None, stop_against=None):
        self.seen.append(stop_against)
        return Result(Status.OK, *self.values, "m", info=RunInfo(steps={"log.interFoam": 1.0}))


def test_early_stopping_scales_known_ratios_by_the_reference_at_each_point(tmp_path, monkeypatch):
    settings = StudySettings.from_config(
        {"evaluator": "cfd", "envelope": {"t_f_scale": [0.9, 1.1], "aggregate": "worst_ratio"}}
    )
    evaluation = settings.evaluation()
    reference = {"tf0.9": (0.020, 0.010), "tf1.1": (0.010, 0.004)}
    values = {0.45 * 0.9: (0.016, 0.006), 0.45 * 1.1: (0.009, 0.001)}
    seen = []
    monkeypatch.setattr(
        type(evaluation),
        "new_evaluator",
        lambda ev: _Recording(seen, values[min(values, key=lambda t: abs(t - ev.motion.t_f))]),
    )
    known = np.array([[0.5, 2.0], [1.5, 0.1]])  # ratios
    r = steps.evaluate_envelope(evaluation, Curve(standard_curve("cycloidal").samples), tmp_path, known, reference)
    assert seen[0] == pytest.approx(known * [0.020, 0.010])  # tf0.9 first, the fastest
    assert seen[1] == pytest.approx(known * [0.010, 0.004])
    # ratios 0.8 / 0.6 at tf0.9, 0.9 / 0.25 at tf1.1: no known ratio dominates (0.9, 0.6)
    assert r.status == Status.OK and (r.H1, r.H2) == pytest.approx((0.9, 0.6))


def test_the_points_left_once_the_ratios_are_dominated_are_not_run(tmp_path, monkeypatch):
    settings = StudySettings.from_config(
        {"evaluator": "cfd", "envelope": {"t_f_scale": [0.9, 1.1], "aggregate": "worst_ratio"}}
    )
    evaluation = settings.evaluation()
    reference = {"tf0.9": (0.020, 0.010), "tf1.1": (0.010, 0.004)}
    seen = []
    monkeypatch.setattr(type(evaluation), "new_evaluator", lambda ev: _Recording(seen, (0.016, 0.006)))
    known = np.array([[0.7, 0.5]])  # dominates the ratios 0.8 / 0.6 of tf0.9 alone
    r = steps.evaluate_envelope(evaluation, Curve(standard_curve("cycloidal").samples), tmp_path, known, reference)
    assert len(seen) == 1 and r.status == Status.STOPPED
    assert [q.status for q in r.info.points] == ["ok", "not run"]


def test_the_screening_predicts_the_worst_ratio():
    """The largest over the points of the predicted log H minus log H_ref there."""
    mean = [np.log([[0.010, 0.004], [0.020, 0.001]]), np.log([[0.012, 0.001], [0.011, 0.002]])]  # (P) x (B, 2)
    std = [np.full((2, 2), 0.1), np.full((2, 2), 0.2)]
    reference = {"tf0.9": (0.020, 0.008), "tf1.1": (0.010, 0.001)}
    got, got_std = steps.envelope_prediction([Prediction(m, s) for m, s in zip(mean, std)], reference)
    # ratios: curve 0 H1 0.5 | 1.2 -> 1.2 (tf1.1), H2 0.5 | 1.0 -> 1.0 (tf1.1); curve 1 H1 1.0 | 1.1, H2 0.125 | 2.0
    assert np.exp(got) == pytest.approx(np.array([[1.2, 1.0], [1.1, 2.0]]))
    assert got_std == pytest.approx(np.full((2, 2), 0.2))
    absolute, _ = steps.envelope_prediction([Prediction(m, s) for m, s in zip(mean, std)])
    assert np.exp(absolute[0]) == pytest.approx([0.012, 0.004])  # the absolute worst case: another point


def test_the_confirmation_divides_by_the_references_own_run(tmp_path):
    """A confirmed curve's absolute envelope result, made a ratio to the reference's run on the same mesh,
    is the worst ratio of the same point values."""
    settings = _settings()
    curves = [standard_curve(n) for n in ("modified-sine", *CURVES)]
    absolute = steps.evaluate_batch(settings.evaluation(), curves)
    jsons = []
    for name, r in zip(["modified-sine", *CURVES], absolute):
        jsons.append(tmp_path / f"{name}.json")
        write_result(r, jsons[-1])
    steps.gather_step(jsons, tmp_path / "verdicts.csv", reference_json=jsons[0])
    H, H_ref = _by_hand(settings, curves), _by_hand(settings, curves[:1])[:, 0]
    got = {r.info.id: r for r in read_verdicts(tmp_path / "verdicts.csv")}
    for k, name in enumerate(CURVES, start=1):
        assert (got[name].H1, got[name].H2) == pytest.approx(tuple((H[:, k] / H_ref).max(axis=0)), rel=1e-6)
        assert got[name].info.aggregates["worst"]["H1"] == pytest.approx(H[:, k, 0].max(), rel=1e-6)
    assert (got["modified-sine"].H1, got["modified-sine"].H2) == pytest.approx((1.0, 1.0))
    failed = Result(Status.FAILED, np.nan, np.nan, "m", message="no attempt finished")
    assert as_ratio(failed, {}) is failed


@pytest.mark.parametrize(
    "envelope, words",
    [
        ({"t_f_scale": SCALES, "aggregate": "x"}, "'envelope.aggregate': got 'x', allowed: one of worst, worst_ratio"),
        ({"t_f_scale": SCALES, "aggregate": "worst_ratio", "reference": "sine"}, "'envelope.reference': got 'sine'"),
        ({"aggregate": "worst_ratio"}, "'envelope.aggregate': got 'worst_ratio', allowed: worst_ratio only over"),
    ],
)
def test_bad_aggregate_or_reference_names_the_field(envelope, words):
    with pytest.raises(ConfigError, match="config field " + words.replace("(", r"\(")):
        StudySettings.from_config({"evaluator": "surrogate", "envelope": envelope})


def test_a_confirmation_needs_its_own_reference_curve():
    config = {
        "evaluator": "cfd",
        "confirm": {"mesh": "study"},
        "envelope": {"t_f_scale": SCALES, "aggregate": "worst_ratio", "reference": "cycloidal"},
    }
    with pytest.raises(ConfigError, match="'envelope.reference': got 'cycloidal', allowed: modified-sine with a"):
        StudySettings.from_config(config)


def test_the_default_aggregate_runs_no_reference():
    settings = StudySettings.from_config({"evaluator": "surrogate", "envelope": {"t_f_scale": SCALES}})
    assert settings.reference_curve is None and settings.envelope_settings.as_dict()["aggregate"] == "worst"
    assert "reference" not in settings.envelope_settings.as_dict()
    r = steps.evaluate_batch(settings.evaluation(), [standard_curve("cycloidal")])[0]
    assert r.info.aggregates is None and r.info.points[0].H1_ratio is None
    assert "H1_ratio" not in r.info.points[0].as_dict()


def test_the_surrogate_seed_study_judges_curves_by_their_worst_ratio_too():
    """Under worst_ratio the seed study's objectives are ratios to the reference on its own pendulums: the
    modified sine scores exactly 1 in both, another curve its largest H / H_ref over the points."""
    config = {
        "evaluator": "cfd",
        "population": 20,
        "surrogate_seeds": {"count": 4},
        "envelope": {"t_f_scale": [0.9, 1.0, 1.1], "aggregate": "worst_ratio"},
    }
    seeding = StudySettings.from_config(config).surrogate_seeding()
    assert seeding.reference == "modified-sine"
    ms, cyc = standard_curve("modified-sine"), standard_curve("cycloidal")
    [r_ms, r_cyc] = seeding.evaluator(ms.samples.shape[-1]).evaluate([ms, cyc])
    assert (r_ms.H1, r_ms.H2) == (1.0, 1.0)
    by_point = [e.evaluate([ms, cyc]) for e in seeding._replace(reference=None).evaluator(1).evaluators]
    assert r_cyc.H1 == pytest.approx(max(c.H1 / m.H1 for m, c in by_point), rel=1e-12)
    assert r_cyc.H2 == pytest.approx(max(c.H2 / m.H2 for m, c in by_point), rel=1e-12)
