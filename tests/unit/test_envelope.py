"""The operating envelope: worst case over index times, bottles and fills, drive limits at the fastest point."""

from dataclasses import replace

import numpy as np
import pytest
from sloshopt.curves.standard import standard_curve
from sloshopt.evaluators import SurrogateEvaluator
from sloshopt.evaluators.base import Result, Status
from sloshopt.foam import DEFAULT_BOTTLE, PRESETS
from sloshopt.foam.geometry import read_profile
from sloshopt.optimize.drive import DriveLimits, drive_peaks, wheel_peaks
from sloshopt.optimize.model import Prediction
from sloshopt.physics.motion import MotionParams
from sloshopt.study.config import SCHEMA_PATH, ConfigError, StudySettings
from sloshopt.study.envelope import OperatingPoint, drive_at_fastest, operating_points, worst_case
from sloshopt.study.steps import envelope_prediction, evaluate_batch

SCALES = [0.9, 1.0, 1.1]


def _surrogate_settings(**extra):
    return StudySettings.from_config({"evaluator": "surrogate", "envelope": {"t_f_scale": SCALES}, **extra})


def test_objectives_are_the_maxima_over_the_index_times():
    """Each curve's H1, H2 = the largest over the points, each point run here by hand: t_f scaled, the
    dwell t_c - t_f and the delay t_r - t_f kept."""
    settings = _surrogate_settings()
    curves = [standard_curve(n) for n in ("modified-sine", "cycloidal", "modified-trapezoid")]
    got = evaluate_batch(settings.evaluation(), curves)
    m, t_r = settings.motion, settings.t_r
    by_hand = []
    for s in SCALES:
        t_f = s * m.t_f
        motion = MotionParams(R_w=m.R_w, theta_f=m.theta_f, t_f=t_f, t_c=m.t_c - m.t_f + t_f, tau=m.tau)
        by_hand.append(SurrogateEvaluator(motion, settings.pendulum, t_r - m.t_f + t_f).evaluate(curves))
    for k, r in enumerate(got):
        assert r.status == Status.OK
        assert r.H1 == pytest.approx(max(p[k].H1 for p in by_hand), rel=1e-6)
        assert r.H2 == pytest.approx(max(p[k].H2 for p in by_hand), rel=1e-6)
        assert [q.H1 for q in r.info.points] == pytest.approx([p[k].H1 for p in by_hand], rel=1e-6)
    # the points differ (else the test would show nothing): a faster move sloshes more
    assert by_hand[0][0].H1 > by_hand[2][0].H1


def test_an_envelope_of_the_design_point_alone_changes_nothing():
    curves = [standard_curve("modified-sine")]
    design = StudySettings.from_config({"evaluator": "surrogate"})
    alone = StudySettings.from_config({"evaluator": "surrogate", "envelope": {"t_f_scale": [1.0]}})
    a, b = evaluate_batch(design.evaluation(), curves)[0], evaluate_batch(alone.evaluation(), curves)[0]
    assert (a.H1, a.H2) == (b.H1, b.H2)


def test_worst_case_keeps_what_is_not_known():
    points = [OperatingPoint(0.9), OperatingPoint(1.1)]
    ok = Result(Status.OK, 0.010, 0.004, "m")
    stopped = Result(Status.STOPPED, 0.012, 0.003, "m")  # lower bounds
    diverged = Result(Status.DIVERGED, np.nan, np.nan, "m", message="time step collapsed")
    r = worst_case(points, [ok, stopped])
    assert r.status == Status.STOPPED and (r.H1, r.H2) == (0.012, 0.004)  # a lower bound of the worst case
    r = worst_case(points, [ok, diverged])
    assert r.status == Status.DIVERGED and np.isnan(r.H1) and "tf1.1" in r.message
    r = worst_case(points, [ok, Result(Status.OK, 0.008, 0.005, "m")])
    assert r.status == Status.OK and (r.H1, r.H2) == (0.010, 0.005)
    assert r.info.worst_point == {"H1": "tf0.9", "H2": "tf1.1"}


def test_drive_limits_hold_on_the_wheel_at_the_fastest_point():
    """A curve at the scaled limits needs on the wheel, at the fastest t_f, exactly what the config's
    limits allow at the design t_f (a peak scales as 1 / t_f², 1 / t_f³)."""
    limits = DriveLimits(max_abs_A=6.91, max_abs_J=694.7, max_AV=7.0)
    points = operating_points({"t_f_scale": [0.8, 1.0, 1.2]})
    at_fastest = drive_at_fastest(limits, points)
    theta_f, t_f = 0.35, 0.45
    design = wheel_peaks(limits.as_dict(), theta_f, t_f)
    fastest = wheel_peaks(at_fastest.as_dict(), theta_f, 0.8 * t_f)
    for key in design:
        assert fastest[key] == pytest.approx(design[key], rel=1e-12)
    ms = standard_curve("modified-sine").samples
    peaks = {k: float(v[0]) for k, v in drive_peaks(ms).items()}
    # the modified sine keeps the design limits but not the scaled A limit (5.53 > 6.91 x 0.64)
    assert not limits.broken(ms) and at_fastest.broken(ms)
    assert peaks["max_abs_A"] > at_fastest.max_abs_A


def test_study_holds_curves_to_the_fastest_points_limits():
    s = _surrogate_settings(drive={"max_abs_A": 6.91})
    assert s.drive.max_abs_A == pytest.approx(6.91 * 0.81)
    assert s.drive_config.max_abs_A == 6.91
    assert s.breeding().drive == s.drive and s.evaluation().drive == s.drive
    assert "fastest point t_f x 0.9" in s.summary_line()


def test_the_worst_prediction_of_the_points_ranks_a_curve():
    a = Prediction(np.log([[0.01, 0.002], [0.02, 0.001]]), np.array([[0.1, 0.2], [0.3, 0.4]]))
    b = Prediction(np.log([[0.015, 0.001], [0.01, 0.003]]), np.array([[0.5, 0.6], [0.7, 0.8]]))
    mean, std = envelope_prediction([a, b])
    assert np.exp(mean) == pytest.approx(np.array([[0.015, 0.002], [0.02, 0.003]]))
    assert std == pytest.approx(np.array([[0.5, 0.2], [0.3, 0.8]]))


def test_feature_settings_follow_each_point():
    s = StudySettings.from_config(
        {"evaluator": "cfd", "envelope": {"t_f_scale": [0.9, 1.1], "rest_level": [0.02, 0.03]}}
    )
    fs = s.point_feature_settings()
    assert [(p.t_f_scale, p.rest_level) for p in s.envelope] == [(0.9, 0.02), (0.9, 0.03), (1.1, 0.02), (1.1, 0.03)]
    assert [f.depth for f in fs] == [0.02, 0.03, 0.02, 0.03]
    assert fs[0].motion.t_f == pytest.approx(0.9 * s.motion.t_f)
    assert fs[0].motion.t_c - fs[0].motion.t_f == pytest.approx(s.motion.t_c - s.motion.t_f)
    assert fs[0].t_r - fs[0].motion.t_f == pytest.approx(s.t_r - s.motion.t_f)
    # a shallower fill in the same body: a lower first mode (tanh(kh) falls with h)
    assert fs[0].cylinder_mode_hz < fs[1].cylinder_mode_hz
    cfd = s.evaluation()
    assert [p.rest_level for p in cfd.envelope] == [0.02, 0.03, 0.02, 0.03]


@pytest.mark.parametrize(
    "envelope, extra, words",
    [
        ({"t_f_scale": [0.9, 0.3]}, {}, ["envelope.t_f_scale.1", ">= 0.5"]),
        ({"t_f_scale": []}, {}, ["envelope.t_f_scale"]),
        ({"rest_level": [0.02]}, {"evaluator": "surrogate"}, ["envelope.rest_level", "evaluator cfd"]),
        ({"rest_level": [-0.01]}, {}, ["envelope.rest_level.0", "> 0"]),
        ({"aggregate": "mean"}, {}, ["envelope.aggregate", "worst"]),
        ({"t_f": [0.9]}, {}, ["t_f_scale", "rest_level"]),
        (
            {"bottles": {"narrow": {"profile": "narrow.csv", "rest_level": 0.024}}},
            {"evaluator": "surrogate"},
            ["envelope.bottles", "evaluator cfd"],
        ),
        ({"bottles": {"2nd": {}}}, {}, ["envelope.bottles", "names matching"]),
        ({"bottles": {"a": 3}}, {}, ["envelope.bottles.a", "object"]),
    ],
)
def test_bad_envelope_values_name_the_field(envelope, extra, words):
    with pytest.raises(ConfigError) as err:
        StudySettings.from_config({"evaluator": "cfd", **extra, "envelope": envelope})
    for w in words:
        assert w in str(err.value)


def test_a_rest_level_the_bottle_cannot_hold_fails_before_any_job():
    s = StudySettings.from_config({"evaluator": "cfd", "envelope": {"rest_level": [0.025, 0.5]}})
    with pytest.raises(ConfigError) as err:
        s.check_inputs()
    assert "envelope.rest_level.1" in str(err.value) and "0.5" in str(err.value)


def test_point_labels_name_index_time_and_fill():
    assert OperatingPoint(0.9, 0.02).label == "tf0.9-h0.02"
    assert replace(OperatingPoint(), t_f_scale=1.1).label == "tf1.1"


def test_the_robust_config_states_its_budget():
    """config/robust.yaml over the default study: the CFD budget its comment states."""
    import yaml
    from sloshopt.study.config import SCHEMA_PATH
    from snakemake.utils import update_config

    root = SCHEMA_PATH.parents[2]
    config = yaml.safe_load((root / "config" / "config.yaml").read_text())
    update_config(config, yaml.safe_load((root / "config" / "robust.yaml").read_text()))
    s = StudySettings.from_config(config)
    assert len(s.envelope) == 9 and s.loop_budget == 24 + 6 * 6
    line = s.summary_line()
    assert "60 evaluations in the loop" in line and f"{9 * 60} CFD runs in the loop at most" in line
    assert "ratios to modified-sine" in line and "9 runs on the loop mesh" in line
    assert "confirmation" not in line and "speed-up" not in line
    # generation 0's standard curves over the limits at t_f x 0.9 get no run: what the comment counts
    from sloshopt.curves.standard import standard_curves

    within = int(np.sum(s.drive.violations(np.stack([c.samples for c in standard_curves()])) <= 0))
    text = (root / "config" / "robust.yaml").read_text()
    assert f"{within} of the 16 standard curves" in text
    assert f"at most {9 * (within + 8 + 6 * 6)} loop runs" in text


def test_no_lists_no_envelope():
    """The default config (an envelope section with its aggregate only) is the design point alone."""
    s = StudySettings.from_config({"evaluator": "cfd", "envelope": {"aggregate": "worst"}})
    assert s.envelope == () and s.evaluation().envelope == ()
    assert "operating points" not in s.summary_line()


NARROW = {"profile": str(SCHEMA_PATH.parents[2] / "cases" / "profiles" / "narrow.csv"), "rest_level": 0.024}


def _bottles_settings(**envelope):
    return StudySettings.from_config(
        {
            "evaluator": "cfd",
            "cfd": {"mesh": "smoke"},
            "envelope": {"bottles": {"default": {}, "narrow": NARROW}, **envelope},
        }
    )


def test_each_point_runs_in_its_bottle_at_its_fill():
    """Index times x bottles x fills; a point's CFD run is its bottle, filled to the point's level if it has one
    (levels on both bottles' cell faces on smoke: multiples of 2.5 and 1.5 mm)."""
    s = _bottles_settings(t_f_scale=[0.9, 1.1], rest_level=[0.0225, 0.03])
    assert [p.label for p in s.envelope][:4] == [
        "tf0.9-default-h0.0225",
        "tf0.9-default-h0.03",
        "tf0.9-narrow-h0.0225",
        "tf0.9-narrow-h0.03",
    ]
    assert len(s.envelope) == 8
    s.check_inputs()
    evaluation = s.evaluation()
    for p in s.envelope:
        cfd = evaluation.at_point(p).cfd
        assert cfd.geometry.body_radius == (0.015 if p.bottle == "narrow" else DEFAULT_BOTTLE.body_radius)
        assert cfd.geometry.rest_level == p.rest_level
        assert cfd.motion.t_f == pytest.approx(p.t_f_scale * s.motion.t_f)


def test_feature_settings_follow_each_bottle():
    """Without rest levels each bottle keeps its own fill; the narrow cylinder (R 15 mm, 24 mm deep) has the
    first mode of linear theory, f = sqrt(g k tanh(k h)) / 2 pi with k = 1.8412 / R: 5.5 Hz."""
    s = _bottles_settings()
    fs = {p.bottle: f for p, f in zip(s.envelope, s.point_feature_settings())}
    assert (fs["narrow"].radius, fs["narrow"].depth) == (0.015, 0.024)
    assert (fs["default"].radius, fs["default"].depth) == (DEFAULT_BOTTLE.body_radius, DEFAULT_BOTTLE.rest_level)
    k = 1.8412 / 0.015
    assert fs["narrow"].cylinder_mode_hz == pytest.approx(
        np.sqrt(9.81 * k * np.tanh(k * 0.024)) / (2 * np.pi), rel=1e-3
    )
    assert fs["narrow"].cylinder_mode_hz == pytest.approx(5.5, abs=0.05)


@pytest.mark.parametrize(
    "envelope, words",
    [
        (
            {"bottles": {"round": {"profile": "no/such.csv", "rest_level": 0.02}}},
            ["envelope.bottles.round", "no/such.csv"],
        ),
        (
            {"bottles": {"narrow": NARROW}, "rest_level": [0.024, 0.0251]},
            ["envelope.rest_level.1", "0.0251", "tf1-narrow", "cell face"],
        ),
        ({"bottles": {"narrow": NARROW}, "rest_level": [0.05]}, ["envelope.rest_level.0", "0.05"]),
    ],
)
def test_a_bottle_or_fill_that_cannot_run_fails_before_any_job(envelope, words):
    s = StudySettings.from_config({"evaluator": "cfd", "cfd": {"mesh": "smoke"}, "envelope": envelope})
    with pytest.raises(ConfigError) as err:
        s.check_inputs()
    for w in words:
        assert w in str(err.value)


def test_a_refined_step_is_each_bottles_own_step_divided():
    """The confirmation's refined mesh halves the step of every bottle, whose capillary cap depends on its cells."""
    narrow = read_profile(NARROW["profile"], NARROW["rest_level"])
    refined = PRESETS["smoke"].with_step_divided(2)
    for bottle in (DEFAULT_BOTTLE, narrow):
        assert refined.time_step_cap(bottle) == pytest.approx(PRESETS["smoke"].time_step_cap(bottle) / 2, rel=1e-12)
    assert PRESETS["smoke"].time_step_cap(narrow) < PRESETS["smoke"].time_step_cap(DEFAULT_BOTTLE)
