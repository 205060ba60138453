"""The first mode's frequency fitted to results: it must find the frequency of the law that made them."""

import numpy as np
import pytest
from sloshopt.curves.curve import Curve
from sloshopt.curves.standard import standard_curves
from sloshopt.evaluators import SurrogateEvaluator
from sloshopt.optimize.features import FeatureSettings
from sloshopt.optimize.frequency_fit import SCALES, fit_frequency
from sloshopt.optimize.genetics import Operators, breed
from sloshopt.physics.modal import CylinderModel, cylinder_modes, linear_levels
from sloshopt.physics.motion import MotionParams
from sloshopt.physics.pendulum import PendulumParams

R, DEPTH, T_R = 0.025, 0.025, 0.6
STEP = float(SCALES[1] - SCALES[0])


@pytest.fixture(scope="module")
def curves():
    """The 16 standard curves and 48 of their children: a study's first generations."""
    seeds = np.stack([c.samples for c in standard_curves(1025)])
    rng = np.random.default_rng(5)
    pairs = rng.integers(0, len(seeds), (48, 2))
    children, _ = breed(seeds[pairs[:, 0]], seeds[pairs[:, 1]], seeds, Operators(1.0, 0.1, redraws=50), rng)
    return np.concatenate([seeds, children])


def test_fit_finds_the_frequency_of_a_pendulum_that_made_the_results(curves):
    # Results of the paper's pendulum (l = 8.2 mm, its own c/m): its frequency
    # sqrt(g / l) / 2 pi = 5.50 Hz is 1.32 x the 25 mm cylinder's 4.17 Hz.
    motion = MotionParams()
    pendulum = PendulumParams(l=0.0082, g=9.81, c_m=0.05, reading="physical")
    results = SurrogateEvaluator(motion, pendulum, T_R).evaluate([Curve(x) for x in curves], with_series=False)
    H = np.array([[r.H1, r.H2] for r in results])
    fit = fit_frequency(curves, H, FeatureSettings(motion, R, DEPTH, T_R))
    cylinder = float(cylinder_modes(R, DEPTH, n_modes=1).frequency[0])
    assert fit.first_mode_hz == pytest.approx(np.sqrt(9.81 / 0.0082) / (2 * np.pi), abs=0.5 * STEP * cylinder)
    assert fit.n == len(curves) and min(fit.rho_H1, fit.rho_H2) > 0.95


@pytest.mark.parametrize("scale", [0.9, 1.1])
def test_fit_finds_the_frequency_of_linear_sloshing_that_made_the_results(curves, scale):
    # Small amplitude: the features' pendulum is the first mode's oscillator, so
    # results of the one-mode linear model with frequencies x scale give scale back.
    motion = MotionParams(theta_f=0.01)
    lin = linear_levels(curves, motion, CylinderModel(R, DEPTH, zeta=0.02, n_modes=1, frequency_scale=scale), T_R)
    fit = fit_frequency(curves, np.column_stack([lin.H1, lin.H2]), FeatureSettings(motion, R, DEPTH, T_R))
    assert fit.scale == pytest.approx(scale, abs=1e-9)
    assert min(fit.rho_H1, fit.rho_H2) > 0.999


def test_failed_results_are_left_out_and_too_few_are_refused(curves):
    motion = MotionParams(theta_f=0.01)
    fs = FeatureSettings(motion, R, DEPTH, T_R)
    lin = linear_levels(curves[:20], motion, CylinderModel(R, DEPTH, zeta=0.02, n_modes=1, frequency_scale=0.9), T_R)
    H = np.column_stack([lin.H1, lin.H2])
    H[:4] = np.inf  # what a failed CFD run contributes
    fit = fit_frequency(curves[:20], H, fs)
    assert fit.n == 16 and fit.scale == pytest.approx(0.9)
    with pytest.raises(ValueError, match="2 usable results, at least 3"):
        fit_frequency(curves[:2], H[4:6], fs)
    with pytest.raises(ValueError, match="ranks the results"):
        fit_frequency(curves[:5], np.full((5, 2), 0.01), fs)
