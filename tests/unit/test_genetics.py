import numpy as np
from sloshopt.curves.curve import grid
from sloshopt.optimize.genetics import MIN_V_ROUNDING, Operators, breed, crossover, initial_population, mutate


def test_crossover_with_constant_weight_is_the_blend(preset_samples):
    p1, p2 = preset_samples[0], preset_samples[1]
    child = crossover(p1, p2, 0.3, 0.3)
    np.testing.assert_allclose(child, 0.3 * p1 + 0.7 * p2, atol=1e-14)


def test_crossover_weight_function_is_linear_in_T(preset_samples):
    # f(T) = Rc1 T + Rc2 (1 - T): f(0) = Rc2 takes only p1 at T=0 in S's weighting.
    p1, p2 = preset_samples[0], preset_samples[2]
    child = crossover(p1, p2, 2.0, -1.0)
    T = grid(p1.shape[-1])
    f = 2.0 * T - (1 - T)
    np.testing.assert_allclose(child[0], f * p1[0] + (1 - f) * p2[0], atol=1e-14)


def test_operators_keep_end_conditions_to_1e12(preset_samples, rng):
    P = preset_samples
    for _ in range(50):
        i, j, k = rng.integers(0, len(P), 3)
        child = mutate(crossover(P[i], P[j], *rng.normal(0.5, 1.0, 2)), P[k], rng.normal(0, 0.1))
        assert abs(child[0, 0]) < 1e-12 and abs(child[0, -1] - 1) < 1e-12
        assert np.all(np.abs(child[1:3][:, [0, -1]]) < 1e-12)


def test_exact_derivatives_agree_with_finite_differences(preset_samples, rng):
    from sloshopt.curves.universal import universal_curve

    fine = np.stack(
        [
            universal_curve(b, 20001).samples
            for b in [(0.1, 0.2, 0.45, 0.5, 0.8, 0.9), (0.25, 0.25, 0.5, 0.5, 0.75, 0.75)]
        ]
    )
    child = crossover(fine[0], fine[1], 1.7, -0.4)
    T = grid(fine.shape[-1])
    away = np.min(np.abs(T[:, None] - np.array([0, 0.1, 0.2, 0.25, 0.45, 0.5, 0.75, 0.8, 0.9, 1])[None]), axis=1) > 2e-4
    for k in range(3):
        np.testing.assert_allclose(
            np.gradient(child[k], T)[away], child[k + 1][away], atol=2e-4 * np.abs(child[k + 1]).max()
        )


def test_breed_redraws_until_monotone(preset_samples, rng):
    P = preset_samples
    i = np.array([rng.choice(len(P), 2, replace=False) for _ in range(400)])
    free, _ = breed(P[i[:, 0]], P[i[:, 1]], P, Operators(1.0, 0.1, redraws=0), np.random.default_rng(1))
    kept, draws = breed(P[i[:, 0]], P[i[:, 1]], P, Operators(1.0, 0.1, redraws=100), np.random.default_rng(1))
    # With sigma_c = 1 a sizeable share of free children is non-monotone (docs/study.md: about a quarter).
    share = np.mean(free[:, 1].min(axis=1) < -1e-9)
    assert 0.1 < share < 0.5, share
    assert np.all(kept[:, 1].min(axis=1) >= -MIN_V_ROUNDING)
    assert draws.max() > 1


def test_seed_reproduces_everything(preset_samples):
    a = initial_population(preset_samples, 12, Operators(1.0, 0.1, redraws=100), np.random.default_rng(7))
    b = initial_population(preset_samples, 12, Operators(1.0, 0.1, redraws=100), np.random.default_rng(7))
    c = initial_population(preset_samples, 12, Operators(1.0, 0.1, redraws=100), np.random.default_rng(8))
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)
    np.testing.assert_array_equal(a[:4], preset_samples)


def test_pymoo_operators_run_inside_nsga2(preset_samples):
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.optimize import minimize
    from sloshopt.evaluators import SurrogateEvaluator
    from sloshopt.optimize.operators import CurveCrossover, CurveMutation, CurveProblem, SeedSampling

    problem = CurveProblem(SurrogateEvaluator(), preset_samples.shape[-1])
    algo = NSGA2(
        pop_size=8,
        sampling=SeedSampling(preset_samples),
        crossover=CurveCrossover(1.0),
        mutation=CurveMutation(preset_samples, 0.1),
        eliminate_duplicates=False,
    )
    res = minimize(problem, algo, ("n_gen", 3), seed=1, verbose=False)
    assert res.F is not None and np.all(np.isfinite(res.F))
    X = res.X.reshape(len(res.X), 4, -1)
    assert np.all(np.abs(X[:, 0, -1] - 1) < 1e-12)


def test_only_the_cubic_breaks_the_shape_constraints():
    from sloshopt.curves.standard import standard_curves
    from sloshopt.optimize.genetics import shape_violations

    curves = standard_curves()
    bad = [c.name for c, v in zip(curves, shape_violations(np.stack([c.samples for c in curves]))) if np.any(v > 0)]
    assert bad == ["cubic"]  # A(0) = 6, A(1) = -6: not dwell-rise-dwell (eq 4)
