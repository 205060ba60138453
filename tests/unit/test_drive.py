"""Drive limits (config ``drive``): peaks of the standard curves, the constraint, breeding and evaluation."""

import math

import numpy as np
import pytest
from sloshopt.curves.standard import standard_curve, standard_curves
from sloshopt.optimize.drive import WHEEL_LIMITS, DriveLimits, drive_peaks, wheel_peaks
from sloshopt.optimize.genetics import Operators, breed, shape_violations
from sloshopt.study.config import ConfigError, StudySettings, validate_config
from sloshopt.study.records import read_verdicts, save_npz
from sloshopt.study.steps import evaluate_one_step, evaluate_step


def test_peaks_of_the_cycloidal_are_its_closed_forms():
    """S = T - sin(2 pi T) / (2 pi): |A| peaks at 2 pi, |J| at 4 pi^2, and A V = 2 pi sin x (1 - cos x)
    at x = 2 pi / 3, 3 sqrt(3) pi / 2."""
    p = drive_peaks(standard_curve("cycloidal", 20001).samples)
    assert p["max_abs_A"][0] == pytest.approx(2 * math.pi, rel=1e-8)
    assert p["A_minus"][0] == pytest.approx(-2 * math.pi, rel=1e-8)
    assert p["max_abs_J"][0] == pytest.approx(4 * math.pi**2, rel=1e-8)
    assert p["max_AV"][0] == pytest.approx(3 * math.sqrt(3) * math.pi / 2, rel=1e-6)


def test_wheel_units_scale_by_the_index_angle_and_time():
    p = {"max_abs_A": 5.528, "max_abs_J": 69.47, "max_AV": 5.458}
    w = wheel_peaks(p, theta_f=0.35, t_f=0.45)
    assert w["max_abs_A"] == pytest.approx(5.528 * 0.35 / 0.45**2)
    assert w["max_abs_J"] == pytest.approx(69.47 * 0.35 / 0.45**3)
    assert w["max_AV"] == pytest.approx(5.458 * 0.35**2 / 0.45**3)


def test_violation_is_the_largest_relative_excess():
    ms = standard_curve("modified-sine").samples  # peaks |A| 5.528, |J| 69.47 (Table I)
    assert DriveLimits().violations(ms)[0] == 0.0
    assert DriveLimits(max_abs_A=5.528 / 1.1).violations(ms)[0] == pytest.approx(0.1, rel=1e-3)
    both = DriveLimits(max_abs_A=5.528 / 1.1, max_abs_J=69.47 / 1.5).violations(ms)[0]
    assert both == pytest.approx(0.5, rel=1e-3)
    assert DriveLimits(max_abs_A=6.0, max_abs_J=70.0).violations(ms)[0] < 0
    assert DriveLimits(max_abs_A=5.0).broken(ms) == ["peak |A| 5.528 > drive.max_abs_A 5"]


@pytest.mark.parametrize(
    "drive, words",
    [
        ({"max_abs_A": 0}, ["drive.max_abs_A", "> 0"]),
        ({"max_abs_J": -5}, ["drive.max_abs_J", "> 0"]),
        ({"max_AV": "fast"}, ["drive.max_AV", "number"]),
        ({"max_A": 8}, ["max_A", "known fields: max_AV, max_abs_A, max_abs_J"]),
        ({"max_wheel_acceleration": 0}, ["drive.max_wheel_acceleration", "> 0"]),
        ({"max_wheel_jerk": -5}, ["drive.max_wheel_jerk", "> 0"]),
        ({"max_wheel_power": "fast"}, ["drive.max_wheel_power", "number"]),
    ],
)
def test_bad_limits_name_the_field(drive, words):
    with pytest.raises(ConfigError) as err:
        validate_config({"drive": drive})
    for word in words:
        assert word in str(err.value)


def test_breeding_draws_children_over_a_limit_again():
    """Feasible parents (within the limits and eqs 4, 24, as a study's feasible survivors are), every seed
    mixed in by mutation."""
    seeds = np.stack([c.samples for c in standard_curves()])
    limits = DriveLimits(max_abs_A=5.6, max_abs_J=10 * 69.47)  # the modified sine (5.528) and a little
    within = np.flatnonzero((limits.violations(seeds) <= 0) & np.all(shape_violations(seeds) <= 0, axis=1))
    assert 0 < len(within) < len(seeds)
    pairs = within[np.random.default_rng(4).integers(0, len(within), (300, 2))]
    free, _ = breed(
        seeds[pairs[:, 0]], seeds[pairs[:, 1]], seeds, Operators(1.0, 0.1, redraws=0), np.random.default_rng(1)
    )
    kept, draws = breed(
        seeds[pairs[:, 0]],
        seeds[pairs[:, 1]],
        seeds,
        Operators(1.0, 0.1, redraws=200, drive=limits),
        np.random.default_rng(1),
    )
    assert np.mean(limits.violations(free) > 0) > 0.1  # without the limits, many children break them
    assert np.all(limits.violations(kept) <= 0)
    assert draws.max() > 1


def _population(tmp_path, names):
    path = tmp_path / "population.npz"
    ids = np.array([f"g000-i{k:03d}" for k in range(len(names))])
    save_npz(path, ids=ids, samples=np.stack([standard_curve(n).samples for n in names]))
    return path, ids


def test_a_surrogate_generation_evaluates_only_the_curves_within_the_limits(tmp_path):
    # modified constant velocity: peak |A| 8.01 (Table I), over 6.5; the others are within it
    names = ["modified-sine", "modified-constant-velocity", "cycloidal"]
    pop, ids = _population(tmp_path, names)
    evaluation = StudySettings.from_config({"evaluator": "surrogate", "drive": {"max_abs_A": 6.5}}).evaluation()
    evaluate_step(evaluation, pop, tmp_path / "verdicts.csv")
    verdicts = read_verdicts(tmp_path / "verdicts.csv")
    assert [v.status for v in verdicts] == ["ok", "invalid", "ok"]
    assert "over the drive limits: peak |A| 8.013 > drive.max_abs_A 6.5" in verdicts[1].message
    free = StudySettings.from_config({"evaluator": "surrogate"}).evaluation()
    evaluate_step(free, pop, tmp_path / "free.csv")
    assert [v.H1 for v in read_verdicts(tmp_path / "free.csv")][::2] == [v.H1 for v in verdicts][::2]


def test_a_cfd_candidate_over_a_limit_gets_no_run(tmp_path):
    """No case is written and no tool starts: the verdict comes from the curve alone (no OpenFOAM needed)."""
    pop, ids = _population(tmp_path, ["modified-constant-velocity"])
    evaluation = StudySettings.from_config(
        {"evaluator": "cfd", "cfd": {"mesh": "smoke"}, "drive": {"max_abs_J": 150}}
    ).evaluation()
    out = tmp_path / "eval" / f"{ids[0]}.json"
    out.parent.mkdir()
    evaluate_one_step(evaluation, pop, str(ids[0]), out)
    text = out.read_text()
    assert '"status": "invalid"' in text and "peak |J| 201.4 > drive.max_abs_J 150" in text
    assert not out.with_suffix(".case").exists()


def test_the_confirmation_runs_whatever_the_limits():
    s = StudySettings.from_config({"evaluator": "cfd", "drive": {"max_abs_A": 5.0}})
    assert s.evaluation().drive.as_dict() == {"max_abs_A": 5.0}
    assert s.evaluation("study", drive=False).drive.as_dict() == {}


# the machine of the wheel-unit tests: not the default one, so that theta_f and t_f both count
THETA_F, T_F = 0.5, 0.6
# (dimensionless, the same in the wheel's units: theta_f / t_f² A, theta_f / t_f³ J, theta_f² / t_f³ A·V)
HAND_LIMITS = [
    ({"max_abs_A": 6.5}, {"max_wheel_acceleration": 6.5 * 0.5 / 0.36}),
    ({"max_abs_J": 100.0}, {"max_wheel_jerk": 100.0 * 0.5 / 0.216}),
    ({"max_AV": 9.0}, {"max_wheel_power": 9.0 * 0.25 / 0.216}),
    (
        {"max_abs_A": 6.5, "max_abs_J": 100.0, "max_AV": 9.0},
        {"max_wheel_acceleration": 6.5 * 0.5 / 0.36, "max_wheel_jerk": 100.0 * 0.5 / 0.216, "max_AV": 9.0},
    ),
]


def _study_drive(drive: dict, **extra) -> DriveLimits:
    return StudySettings.from_config({"theta_f": THETA_F, "t_f": T_F, "drive": drive, **extra}).drive


@pytest.mark.parametrize("dimensionless, wheel", HAND_LIMITS)
def test_wheel_limits_mark_the_same_standard_curves_as_the_dimensionless_ones(dimensionless, wheel):
    curves = standard_curves()
    assert len(curves) == 16
    plain, on_wheel = _study_drive(dimensionless), _study_drive(wheel)
    marks = {c.name: plain.broken(c.samples) for c in curves}
    assert 0 < sum(map(bool, marks.values())) < 16  # the limits part the curves
    assert {c.name: on_wheel.broken(c.samples) for c in curves} == marks
    assert on_wheel.as_dict() == pytest.approx(plain.as_dict(), rel=1e-12, abs=0)


@pytest.mark.parametrize("dimensionless, wheel", list(WHEEL_LIMITS.items()))
def test_a_limit_given_both_ways_is_an_error_naming_both_fields(dimensionless, wheel):
    with pytest.raises(ConfigError) as err:
        validate_config({"drive": {dimensionless: 5.0, wheel: 10.0}})
    assert f"drive.{dimensionless}" in str(err.value) and f"drive.{wheel}" in str(err.value)


def test_a_bad_wheel_limit_names_its_field_outside_a_config_too():
    with pytest.raises(ValueError, match=r"drive\.max_wheel_jerk: got 0, allowed: a number > 0"):
        DriveLimits.from_config({"max_wheel_jerk": 0}, THETA_F, T_F)


def test_a_wheel_limit_holds_at_the_fastest_point_of_an_envelope():
    """At t_f_scale 0.8 the fastest index time is 0.48 s: the wheel's 20 rad/s² and 500 rad/s³ are there
    peak |A| 20 x 0.48² / 0.5 = 9.216 and |J| 500 x 0.48³ / 0.5 = 110.592."""
    s = StudySettings.from_config(
        {
            "theta_f": THETA_F,
            "t_f": T_F,
            "drive": {"max_wheel_acceleration": 20.0, "max_wheel_jerk": 500.0},
            "envelope": {"t_f_scale": [0.8, 1.0, 1.2]},
        }
    )
    assert s.drive.max_abs_A == pytest.approx(9.216, rel=1e-12)
    assert s.drive.max_abs_J == pytest.approx(110.592, rel=1e-12)
    assert s.drive_config.max_abs_A == pytest.approx(20.0 * 0.36 / 0.5, rel=1e-12)  # at the design t_f 0.6 s
    assert s.drive.on_wheel(THETA_F, 0.8 * T_F) == pytest.approx(
        {"max_wheel_acceleration": 20.0, "max_wheel_jerk": 500.0}
    )
