"""The learning model: H1, H2 of a curve predicted from its features, fitted to the study's own results.

One Gaussian process per objective (scikit-learn), on standardised features
(``features.curve_features``) and log objectives, so that predictions come
with an uncertainty for the pre-screening's exploration.  The kernel is a
Matern 5/2 with one length scale per feature (irrelevant features get long
ones), plus a linear term (a constant times a dot product: the physical
features are roughly proportional to the objectives in log, and it lets the
model extrapolate along them instead of falling back to the mean), plus
white noise for the CFD's run-to-run scatter of a few per cent.

Fits are deterministic: the optimiser's restarts come from the given seed and
run on one BLAS thread, so the same data give the same model bit for bit on
any machine and core count.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.stats import spearmanr

__all__ = ["ObjectiveModel", "fit_model", "Prediction", "accuracy"]


@dataclass(frozen=True)
class Prediction:
    """Predicted log objectives: ``mean`` and ``std`` of shape (B, 2), columns (log H1, log H2)."""

    mean: np.ndarray
    std: np.ndarray

    @property
    def H(self) -> np.ndarray:
        """Predicted objectives exp(mean), (B, 2), in the objectives' units."""
        return np.exp(self.mean)


@dataclass
class ObjectiveModel:
    """Two fitted Gaussian processes (log H1, log H2) with their training size and fitted kernels."""

    pipelines: tuple
    n_train: int

    def predict(self, X: np.ndarray) -> Prediction:
        """Predictions for feature rows ``X`` (B, d); rows with NaN get NaN."""
        from threadpoolctl import threadpool_limits

        X = np.asarray(X, float)
        ok = np.isfinite(X).all(axis=1)
        mean = np.full((len(X), 2), np.nan)
        std = np.full((len(X), 2), np.nan)
        if ok.any():
            with threadpool_limits(1):
                for j, pipe in enumerate(self.pipelines):
                    mean[ok, j], std[ok, j] = pipe.predict(X[ok], return_std=True)
        return Prediction(mean, std)

    def kernels(self) -> list[str]:
        """The fitted kernel of each objective, as text (for the logs)."""
        return [str(p[-1].kernel_) for p in self.pipelines]


def _pipeline(n_features: int, seed: int):
    from sklearn.gaussian_process import GaussianProcessRegressor
    from sklearn.gaussian_process.kernels import ConstantKernel, DotProduct, Matern, WhiteKernel
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import StandardScaler

    kernel = (
        ConstantKernel(1.0, (1e-3, 1e2)) * Matern(np.ones(n_features), (1e-2, 1e3), nu=2.5)
        + ConstantKernel(0.1, (1e-4, 1e2)) * DotProduct(1.0, (1e-2, 1e2))
        + WhiteKernel(1e-2, (1e-5, 1.0))
    )
    gp = GaussianProcessRegressor(kernel, normalize_y=True, n_restarts_optimizer=3, random_state=seed)
    return make_pipeline(StandardScaler(), gp)


def fit_model(X: np.ndarray, H: np.ndarray, seed: int) -> ObjectiveModel:
    """Fit log H1, log H2 (``H`` (N, 2), > 0) on features ``X`` (N, d); rows with NaN or H <= 0 are left out.

    Raises ValueError when fewer than 3 usable rows remain.
    """
    import warnings

    from sklearn.exceptions import ConvergenceWarning
    from threadpoolctl import threadpool_limits

    X, H = np.asarray(X, float), np.asarray(H, float)
    use = np.isfinite(X).all(axis=1) & np.isfinite(H).all(axis=1) & (H > 0).all(axis=1)
    if use.sum() < 3:
        raise ValueError(f"{int(use.sum())} usable results, at least 3 are needed")
    pipes = []
    with threadpool_limits(1), warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        for j in range(2):
            pipe = _pipeline(X.shape[1], seed + j)
            pipe.fit(X[use], np.log(H[use, j]))
            pipes.append(pipe)
    return ObjectiveModel(tuple(pipes), int(use.sum()))


def accuracy(predicted: np.ndarray, actual: np.ndarray) -> dict:
    """Spearman rank correlation and median relative error of predicted vs actual (B, 2), ok rows only."""
    out = {}
    for j, name in enumerate(("H1", "H2")):
        use = np.isfinite(predicted[:, j]) & np.isfinite(actual[:, j])
        rho = spearmanr(predicted[use, j], actual[use, j]).statistic if use.sum() >= 3 else np.nan
        out[f"rho_{name}"] = None if not np.isfinite(rho) else float(rho)
        out[f"rel_err_{name}"] = float(np.median(np.abs(predicted[use, j] / actual[use, j] - 1))) if use.any() else None
    return out
