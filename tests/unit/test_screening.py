"""The learning model, its features, the pre-screening and the confirmation's choice of curves."""

import numpy as np
import pytest
from scipy.stats import spearmanr
from sloshopt.curves.standard import standard_curves
from sloshopt.optimize.features import FEATURE_NAMES, FeatureSettings, curve_features
from sloshopt.optimize.model import fit_model
from sloshopt.optimize.screening import Picks, select_by_features, select_by_model
from sloshopt.physics.modal import CylinderModel, cylinder_modes, linear_levels
from sloshopt.physics.motion import MotionParams
from sloshopt.study.config import ConfigError, StudySettings, validate_config
from sloshopt.study.confirm import slot_ids, spread_along_front

R, DEPTH = 0.025, 0.025


@pytest.fixture(scope="module")
def standards():
    return np.stack([c.samples for c in standard_curves(1025)])


def test_features_are_finite_logs_of_the_linear_levels(standards):
    motion = MotionParams()
    X = curve_features(standards, FeatureSettings(motion, R, DEPTH, 0.6))
    assert X.shape == (16, len(FEATURE_NAMES)) and np.isfinite(X).all()
    lin = linear_levels(standards, motion, CylinderModel(R, DEPTH, zeta=0.02), 0.6)
    assert np.allclose(np.exp(X[:, 0]), lin.H1, rtol=1e-12)
    assert np.allclose(np.exp(X[:, 1]), lin.H2, rtol=1e-12)


def test_tuned_pendulum_is_the_first_mode_at_small_amplitude(standards):
    # The pendulum of length g / omega_1^2 and c/m = 2 zeta omega_1 obeys, at small
    # tilt, the first mode's oscillator with a / g as forcing: phi = q_1 / (2R / (xi_1^2 - 1)).
    # Two independent models (pendulum.simulate, modal.linear_levels) must agree.
    motion = MotionParams(theta_f=0.002)
    X = curve_features(standards, FeatureSettings(motion, R, DEPTH, 0.6))
    one_mode = linear_levels(standards, motion, CylinderModel(R, DEPTH, zeta=0.02, n_modes=1), 0.6)
    gain = cylinder_modes(R, DEPTH, n_modes=1).gain[0] * 9.81  # wall rise per unit tilt, m
    assert np.allclose(np.exp(X[:, 2]) * gain, one_mode.H1, rtol=5e-3)
    assert np.allclose(np.exp(X[:, 3]) * gain, one_mode.H2, rtol=2e-2)


def test_fitted_pendulum_features_follow_the_fitted_mode_and_the_others_do_not(standards):
    from dataclasses import replace

    from sloshopt.physics.pendulum import PendulumParams, simulate

    motion = MotionParams()
    plain = FeatureSettings(motion, R, DEPTH, 0.6)
    fitted = replace(plain, frequency_scale=0.9)
    X1, X2 = curve_features(standards, plain), curve_features(standards, fitted)
    assert np.array_equal(X1[:, 4:6], X1[:, 2:4])  # before a fit: the cylinder's pendulum twice
    assert np.array_equal(X2[:, :4], X1[:, :4]) and np.array_equal(X2[:, 6], X1[:, 6])
    omega = 0.9 * cylinder_modes(R, DEPTH, n_modes=1).omega[0]
    own = simulate(
        standards, motion, PendulumParams(l=9.81 / omega**2, g=9.81, c_m=2 * 0.02 * omega, reading="physical"), 0.6
    )
    assert np.allclose(np.exp(X2[:, 4:6]), own.H, rtol=1e-9)
    assert fitted.first_mode_hz == pytest.approx(omega / (2 * np.pi), rel=1e-12)


def test_linear_features_scale_with_the_stroke(standards):
    fs = [FeatureSettings(MotionParams(theta_f=th), R, DEPTH, 0.6) for th in (0.01, 0.02)]
    X1, X2 = (curve_features(standards, f) for f in fs)
    # tangential acceleration ~ theta_f, centripetal ~ theta_f^2: the wall rise is nearly linear
    assert np.allclose(X2[:, :2] - X1[:, :2], np.log(2.0), atol=0.02)


def _synthetic(rng, n, d=5):
    X = rng.normal(size=(n, d))
    logH = np.column_stack([0.8 * X[:, 0] - 0.3 * X[:, 2], 0.5 * X[:, 1] + 0.4 * np.sin(X[:, 3])]) - 3.0
    return X, np.exp(logH + rng.normal(scale=0.02, size=logH.shape))


def test_model_ranks_unseen_points_of_a_smooth_law(rng):
    X, H = _synthetic(rng, 140)
    model = fit_model(X[:60], H[:60], seed=1)
    pred = model.predict(X[60:])
    for j in range(2):
        assert spearmanr(pred.mean[:, j], np.log(H[60:, j])).statistic > 0.9
    rel = np.abs(pred.H / H[60:] - 1)
    assert np.median(rel) < 0.1
    assert (pred.std > 0).all()


def test_model_fit_is_deterministic_and_skips_unusable_rows(rng):
    X, H = _synthetic(rng, 30)
    H[3] = np.inf  # a failed run
    X[5, 1] = np.nan  # a curve without features
    a, b = fit_model(X, H, seed=7), fit_model(X, H, seed=7)
    assert a.n_train == 28
    pa, pb = a.predict(X[:10]), b.predict(X[:10])
    assert np.array_equal(pa.mean[np.isfinite(pa.mean)], pb.mean[np.isfinite(pb.mean)])
    assert np.isnan(pa.mean[5]).all()
    with pytest.raises(ValueError, match="at least 3"):
        fit_model(X[:2], H[:2], seed=1)


def test_exploitation_takes_the_largest_gain_and_spreads_the_batch(rng):
    archive = np.array([[1.0, 4.0], [2.0, 2.0], [4.0, 1.0]])
    ref = np.array([5.0, 5.0])
    # candidate 0 and 1 are the same strong point; 2 improves elsewhere; 3 is dominated
    pts = np.array([[1.5, 1.5], [1.5, 1.5], [0.8, 3.5], [3.0, 3.0]])
    mean, std = np.log(pts), np.zeros_like(pts)
    sel = select_by_model(mean, std, archive, ref, np.ones(4, bool), Picks(2, 0, 0.0), rng)
    assert list(sel.index) == [0, 2] and sel.reason == ("exploit", "exploit")


def test_optimism_prefers_the_uncertain_candidate_of_equal_mean(rng):
    archive = np.array([[1.0, 1.0]])
    mean = np.log(np.array([[1.2, 1.2], [1.2, 1.2]]))
    std = np.array([[0.01, 0.01], [0.5, 0.5]])
    sel = select_by_model(mean, std, archive, np.array([3.0, 3.0]), np.ones(2, bool), Picks(1, 0, 1.0), rng)
    assert list(sel.index) == [1]


def test_exploration_and_eligibility(rng):
    mean = np.log(rng.uniform(1, 2, size=(20, 2)))
    eligible = np.ones(20, bool)
    eligible[:5] = False
    sel = select_by_model(
        mean, np.zeros_like(mean), np.array([[1.5, 1.5]]), np.array([3.0, 3.0]), eligible, Picks(8, 2, 1.0), rng
    )
    assert len(sel.index) == 8 and len(set(sel.index)) == 8
    assert sel.reason.count("explore") == 2 and sel.reason[-2:] == ("explore", "explore")
    assert min(sel.index) >= 5


def test_focus_picks_take_the_least_H2_within_the_bound_interleaved(rng):
    # A front from (1, 9) to (9, 1): the hypervolume favours the middle, the focus the
    # least predicted H2 among H1 <= 5 (candidates 0..4 of H2 5.5, 4.5, ... 1.5 below).
    h1 = np.arange(1.0, 10.0)
    cand = np.column_stack([h1, np.concatenate([10.5 - h1[:5] - 4.0, 10.5 - h1[5:]])])
    mean, std = np.log(cand), np.zeros_like(cand)
    archive = np.column_stack([h1, 10.0 - h1 + 1.0])
    ref = np.array([11.0, 11.0])
    eligible = np.ones(len(cand), bool)
    plain = select_by_model(mean, std, archive, ref, eligible, Picks(4, 0, 1.0), rng)
    assert "focus" not in plain.reason
    sel = select_by_model(mean, std, archive, ref, eligible, Picks(4, 0, 1.0, H1_bound=5.0, focus=0.5), rng)
    assert sel.reason == ("exploit", "focus", "exploit", "focus")
    inside = np.flatnonzero(cand[:, 0] <= 5.0)
    for j, (k, r) in enumerate(zip(sel.index, sel.reason)):
        if r == "focus":  # the least H2 within the bound among those not picked before
            left = [i for i in inside if i not in sel.index[:j]]
            assert k == min(left, key=lambda i: cand[i, 1])
    every = select_by_model(mean, std, archive, ref, eligible, Picks(5, 0, 1.0, H1_bound=5.0, focus=1.0), rng)
    assert sorted(every.index) == list(inside) and set(every.reason) == {"focus"}
    none_inside = select_by_model(mean, std, archive, ref, eligible, Picks(4, 0, 1.0, H1_bound=0.5, focus=1.0), rng)
    assert set(none_inside.reason) == {"exploit"}  # nothing within the bound: hypervolume picks instead


def test_fallback_rule_takes_the_non_dominated_features_first(rng):
    X = np.zeros((6, len(FEATURE_NAMES)))
    X[:, 2] = [1, 2, 3, 1.5, 4, 5]
    X[:, 3] = [3, 2, 1, 2.5, 4, 5]
    sel = select_by_features(X, (2, 3), 4, np.ones(6, bool), rng)
    assert set(sel.index[:4]) == {0, 1, 2, 3} and set(sel.reason) == {"fallback"}


def test_confirmation_spreads_along_the_front_and_fills_by_rank():
    h1 = np.linspace(1, 10, 10)
    F = np.column_stack([h1, 11 - h1])  # a front of 10
    G = np.zeros((10, 3))
    rank = np.zeros(10, int)
    picks = spread_along_front(F, G, rank, 4, must=4)
    assert 0 in picks and 9 in picks and 4 in picks and len(picks) == 4
    F2 = np.array([[1.0, 2.0], [2.0, 1.0], [3.0, 3.0], [4.0, 4.0], [5.0, 5.0]])
    picks = spread_along_front(F2, np.zeros((5, 3)), np.array([0, 0, 1, 2, 3]), 4)
    assert list(picks) == [0, 1, 2, 3]
    assert slot_ids(2) == ["c00", "c01", "modified-sine"]


def test_confirmation_under_the_margin_rule_takes_the_least_H2_near_the_bound():
    from sloshopt.study.confirm import H1_SLACK

    h1 = np.linspace(1, 10, 10)
    F = np.column_stack([h1, 11 - h1])  # H2 falls as H1 rises
    G, rank = np.zeros((10, 3)), np.zeros(10, int)
    picks = spread_along_front(F, G, rank, 3, H1_bound=6.0)
    assert list(picks) == [3, 4, 5]  # H1 4, 5, 6: the least H2 with H1 <= 6
    slack = spread_along_front(F, G, rank, 3, H1_bound=7.0 / (1 + H1_SLACK))
    assert list(slack) == [4, 5, 6]  # H1 7 is within the slack of a bound of 6.67
    few = spread_along_front(F, G, rank, 3, H1_bound=1.5)
    assert list(few) == [0, 1, 2]  # one inside, then the nearest beyond


def test_budget_is_known_before_the_study():
    s = StudySettings.from_config(
        {
            "evaluator": "cfd",
            "mode": "screened",
            "generations": 9,
            "population": 16,
            "screening": {"evaluations": 16},
            "confirm": {"mesh": "study", "count": 6},
        }
    )
    assert (s.loop_budget, s.confirm_budget) == (16 + 8 * 16, 2 * 7)  # each confirmed curve at two steps
    once = StudySettings.from_config({"evaluator": "cfd", "confirm": {"mesh": "study", "count": 6, "step_ratio": 1}})
    assert once.confirm_budget == 7 and not once.refines_step
    plain = StudySettings.from_config({"mode": "plain", "generations": 50, "population": 36})
    assert (plain.loop_budget, plain.confirm_budget) == (1800, 0)


@pytest.mark.parametrize(
    "override, words",
    [
        ({"mode": "smart"}, ["mode", "screened, plain"]),
        ({"screening": {"evaluations": 0}}, ["screening.evaluations", ">= 1"]),
        ({"screening": {"evaluations": 20, "pool": 10}}, ["screening.pool", ">= screening.evaluations = 20"]),
        ({"screening": {"explore": 1.5}}, ["screening.explore", "<= 1"]),
        ({"screening": {"kappa": -1}}, ["screening.kappa", ">= 0"]),
        ({"screening": {"min_results": 1}}, ["screening.min_results", ">= 3"]),
        ({"screening": {"zeta": 0}}, ["screening.zeta", "> 0"]),
        ({"screening": {"pools": 3}}, ["pools"]),
        ({"screening": {"focus": 1.5}}, ["screening.focus", "<= 1"]),
        ({"optimum": {"rule": "min_H2_with_H1_margin", "H1_margin": 1.0}}, ["optimum.H1_margin", "< 1"]),
        ({"optimum": {"rule": "least_slosh"}}, ["optimum.rule", "min_H2_with_H1_margin"]),
        ({"confirm": {"mesh": "huge"}}, ["confirm.mesh", "none, smoke, study, fine"]),
        (
            {"evaluator": "cfd", "population": 8, "confirm": {"mesh": "study", "count": 9}},
            ["confirm.count", "population = 8"],
        ),
        ({"screening": {"kappa": float("nan")}}, ["screening.kappa", "finite"]),
        ({"sigma_c": float("inf")}, ["sigma_c"]),
        ({"confirm": {"step_ratio": 0.5}}, ["confirm.step_ratio", ">= 1"]),
        ({"confirm": {"step_ratio": 16}}, ["confirm.step_ratio", "<= 8"]),
        ({"confirm": {"step_order": 0}}, ["confirm.step_order", "> 0"]),
    ],
)
def test_bad_screening_and_confirm_values_name_the_field(override, words):
    with pytest.raises(ConfigError) as err:
        validate_config(override)
    for word in words:
        assert word in str(err.value)


def test_all_failed_runs_fall_back_to_the_stated_rule(tmp_path):
    """Every run of generation 0 failed: the model cannot be fitted, the fallback picks and says why."""
    import csv

    from sloshopt.study import records, steps

    s = StudySettings.from_config(
        {
            "evaluator": "surrogate",
            "mode": "screened",
            "generations": 2,
            "population": 16,
            "screening": {"evaluations": 5, "pool": 20},
        }
    )
    seeds, pop0, pool1 = tmp_path / "seeds.npz", tmp_path / "pop0.npz", tmp_path / "pool1.npz"
    b = s.breeding()
    steps.write_seeds(s.extra_seeds, s.n_points, seeds, tmp_path / "seeds.csv")
    steps.seed_step(b, seeds, pop0, tmp_path / "pop0.csv")
    ver0 = tmp_path / "ver0.csv"
    with ver0.open("w", newline="") as fh:  # what gather writes when every CFD job was lost
        w = csv.writer(fh)
        w.writerow(records.VERDICT_HEADER)
        w.writerows([i, "failed", "nan", "nan", "m", "node lost"] for i in records.individual_ids(0, 16))
    surv0 = tmp_path / "surv0.npz"
    files0 = steps.SurviveFiles(pop0, ver0, None, None, surv0, tmp_path / "surv0.csv", tmp_path / "sum0.json")
    steps.survive_step(0, b, s.evaluation(), s.loop_budget, files0)
    steps.breed_step(b, 1, surv0, seeds, pool1, tmp_path / "pool1.csv")
    log = tmp_path / "screen.log"
    screen = steps.ScreenSettings(s.screening, s.feature_settings(), b, s.optimum)
    files = steps.ScreenFiles(
        pool1, seeds, surv0, [pop0], [ver0], tmp_path / "pop1.npz", tmp_path / "pop1.csv", tmp_path / "pred1.csv"
    )
    steps.screen_step(1, screen, files, log)
    assert "fallback rule" in log.read_text() and "0 usable results" in log.read_text()
    assert "features at the cylinder's first mode 4.172 Hz" in log.read_text()  # nothing to fit the mode to
    picks = records.read_predictions(tmp_path / "pred1.csv")
    assert len(picks) == 5 and {p["model"] for p in picks.values()} == {"fallback"}
    f1 = cylinder_modes(R, DEPTH, n_modes=1).frequency[0]
    assert all(p["f1_Hz"] == pytest.approx(f1, rel=1e-9) for p in picks.values())
    assert len(set(p["candidate"] for p in picks.values())) == 5


def test_true_false_from_the_command_line_become_booleans():
    # snakemake --config render=false passes the string 'false'
    assert validate_config({"render": "false"})["render"] is False
    assert validate_config({"render": "True"})["render"] is True
    with pytest.raises(ConfigError, match="'render'.*boolean"):
        validate_config({"render": "maybe"})
