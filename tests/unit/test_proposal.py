"""The model's in-silico search (``optimize.proposal``) on predictors whose optimum is known."""

import numpy as np
import pytest
from sloshopt.optimize.drive import DriveLimits, drive_peaks
from sloshopt.optimize.genetics import Operators, shape_violations
from sloshopt.optimize.nsga import hypervolume
from sloshopt.optimize.proposal import Proposal, constraints, propose_by_model

OPS = Operators(sigma_c=0.5, sigma_m=0.1, redraws=5)


@pytest.fixture(scope="module")
def standard():
    """The 16 standard curves (16, 4, n) that keep eqs 4 and 24."""
    from sloshopt.curves.standard import standard_curves

    samples = np.stack([c.samples for c in standard_curves()])
    return samples[~np.any(shape_violations(samples) > 0, axis=1)]


def _peaks(samples):
    """Log peak |A| and log peak |J|: both fall together towards smooth curves, a front of two."""
    p = drive_peaks(samples)
    return np.column_stack([np.log(p["max_abs_A"]), np.log(p["max_abs_J"])])


def _exact(samples):
    mean = _peaks(samples)
    return mean, np.zeros_like(mean)


def _best(samples, F, size):
    from sloshopt.optimize.nsga import survive

    keep, _, _ = survive(F, constraints(samples, OPS), size, np.random.default_rng(0))
    return F[keep]


def test_the_search_never_loses_hypervolume_and_finds_smoother_curves(standard):
    """Elitist survival: the last population's hypervolume of the predicted objectives is at least the first
    population's; on peak |A| and |J| the search goes below every start curve's jerk."""
    start = standard
    proposal = Proposal(generations=12, population=12, kappa=0.0)
    out, draws = propose_by_model(_exact, start, standard, OPS, proposal, np.random.default_rng(3))
    assert out.shape == (12, *start.shape[1:]) and draws.shape == (12,)
    ref = _peaks(start).max(axis=0) + 1.0
    first, last = _best(start, _peaks(start), 12), _peaks(out)
    feasible = np.ones(len(last), bool)
    assert hypervolume(last, feasible, ref) >= hypervolume(first, np.ones(len(first), bool), ref)
    assert last[:, 1].min() < first[:, 1].min()  # a smoother curve than any standard curve's jerk


def test_its_curves_keep_the_shape_constraints_and_drive_limits(standard):
    drive = DriveLimits(max_abs_A=6.0)
    ops = Operators(sigma_c=0.5, sigma_m=0.1, redraws=10, drive=drive)
    within = standard[drive.violations(standard) <= 0]
    assert 2 <= len(within) < len(standard)
    out, _ = propose_by_model(_exact, within, standard, ops, Proposal(6, 8, 0.0), np.random.default_rng(1))
    assert np.all(constraints(out, ops) <= 0)


def test_optimism_prefers_the_uncertain_curve_among_equal_means(preset_samples):
    """With equal predicted means the lower confidence bound ranks by std: kappa > 0 keeps the most
    uncertain curves, kappa = 0 cannot tell them apart by the prediction."""
    std = np.linspace(0.0, 1.0, len(preset_samples))
    by_curve = {s.tobytes(): k for k, s in enumerate(preset_samples)}

    def flat(samples):
        k = [by_curve.get(s.tobytes()) for s in samples]
        sd = np.array([std[i] if i is not None else 0.0 for i in k])
        return np.zeros((len(samples), 2)), np.column_stack([sd, sd])

    out, _ = propose_by_model(flat, preset_samples, preset_samples, OPS, Proposal(0, 4, 1.0), np.random.default_rng(0))
    kept = sorted(by_curve[s.tobytes()] for s in out)
    assert kept == list(range(len(preset_samples) - 4, len(preset_samples)))


@pytest.mark.parametrize("seed", [0, 7])
def test_the_search_is_reproducible_from_its_generator(preset_samples, seed):
    a = propose_by_model(_exact, preset_samples, preset_samples, OPS, Proposal(4, 8, 0.5), np.random.default_rng(seed))
    b = propose_by_model(_exact, preset_samples, preset_samples, OPS, Proposal(4, 8, 0.5), np.random.default_rng(seed))
    np.testing.assert_array_equal(a[0], b[0])
