"""The first sloshing mode's frequency, fitted to the study's own CFD results.

The features' models start at the first mode of a straight cylinder as wide as
the bottle at the rest level (``modal.cylinder_modes``).  The liquid in the
bottle does not keep to it: the shoulder above the rest level and waves of a
third of the radius (the paper's motion) lower the frequency at which it
answers.  On the default bottle, over 288 smoke-mesh CFD results of two
studies, the tuned pendulum's H2 ranks the CFD's H2 with a Spearman
coefficient of 0.41 at the cylinder's 4.17 Hz and of 0.93 at 3.84 Hz
(``benchmarks/validation/frequency_fit.py``).

The fit is a grid search over factors ``s`` on the cylinder's frequencies: at
each, the pendulum of the features (``features.feature_pendulum``) runs the
curve of every result, and the factor whose pendulum H1 and H2 rank the CFD's
H1 and H2 best (the mean of the two Spearman coefficients; on a tie, the factor
closest to 1) wins.  Rank correlation needs no amplitude calibration (the
learning model does that): what is fitted is where the curves' spectra meet
the bottle's mode.  The damping stays the config's ``screening.zeta``: on the
same results the ranking moves by at most 0.03 between zeta 0.02 and 0.05.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..physics.pendulum import simulate
from .features import FeatureSettings, feature_pendulum

__all__ = ["SCALES", "FrequencyFit", "fit_frequency"]

SCALES = np.round(np.arange(0.50, 1.5001, 0.01), 2)
"""Factors on the cylinder's frequencies that the fit tries: 0.50 to 1.50 in steps of 0.01."""


@dataclass(frozen=True)
class FrequencyFit:
    """The fitted factor ``scale``, the first mode it gives (Hz), the pendulum's Spearman
    coefficients against the results at it and the number ``n`` of results used."""

    scale: float
    first_mode_hz: float
    rho_H1: float
    rho_H2: float
    n: int


def _spearman(a: np.ndarray, b: np.ndarray) -> float:
    """Spearman coefficient of a and b; -inf where it is not defined (fewer than 3 rows, a constant)."""
    import warnings

    from scipy.stats import ConstantInputWarning, spearmanr

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConstantInputWarning)
        rho = spearmanr(a, b).statistic if len(a) >= 3 else np.nan
    return float(rho) if np.isfinite(rho) else -np.inf


def fit_frequency(samples: np.ndarray, H: np.ndarray, fs: FeatureSettings, scales=SCALES) -> FrequencyFit:
    """Fit the mode factor to results ``H`` (N, 2) = (H1, H2) of curves ``samples`` (N, 4, n).

    Rows with a non-finite or non-positive objective are left out.  Raises
    ValueError when fewer than 3 remain or no factor gives a rank correlation.
    """
    samples, H = np.asarray(samples, float), np.asarray(H, float)
    use = np.isfinite(H).all(axis=1) & (H > 0).all(axis=1)
    if use.sum() < 3:
        raise ValueError(f"{int(use.sum())} usable results, at least 3 are needed to fit the mode's frequency")
    samples, H = samples[use], H[use]
    best, best_score = None, -np.inf
    for s in np.asarray(scales, float):
        fit = replace(fs, frequency_scale=float(s))
        sim = simulate(samples, fit.motion, feature_pendulum(fit), fit.t_r)
        rho = [_spearman(sim.H[sim.finite, j], H[sim.finite, j]) for j in range(2)]
        score = float(np.mean(rho))
        closer = best is not None and abs(s - 1.0) < abs(best.scale - 1.0)
        if score > best_score or (score == best_score and closer):
            best = FrequencyFit(float(s), fit.first_mode_hz, rho[0], rho[1], int(len(H)))
            best_score = score
    if best is None or not np.isfinite(best_score):
        raise ValueError("no factor on the mode's frequency ranks the results (are all the objectives equal?)")
    return best
