"""Thin pymoo wrappers around the curve kernels, usable in any pymoo algorithm.

A pymoo decision vector is a curve's samples flattened: ``x = samples.ravel()``
with ``samples`` of shape ``(4, n)``, so ``n_var = 4 n``.
"""

from __future__ import annotations

import numpy as np
from pymoo.core.crossover import Crossover
from pymoo.core.mutation import Mutation
from pymoo.core.problem import Problem
from pymoo.core.sampling import Sampling

from ..curves.curve import Curve
from ..evaluators.base import BOUNDED
from .drive import DriveLimits
from .genetics import (
    DEFAULT_MAX_END_A,
    Operators,
    crossover,
    draw_crossover_weights,
    draw_mutation,
    initial_population,
    mutate,
    shape_violations,
)

__all__ = [
    "CurveProblem",
    "SeedSampling",
    "CurveCrossover",
    "CurveMutation",
    "to_samples",
    "objectives_and_constraints",
]


def to_samples(X: np.ndarray) -> np.ndarray:
    """Decision vectors ``(..., 4 n)`` as curve samples ``(..., 4, n)``."""
    X = np.asarray(X, float)
    return X.reshape(X.shape[:-1] + (4, X.shape[-1] // 4))


N_CONSTRAINTS = 4


def objectives_and_constraints(
    results, samples: np.ndarray, max_end_A: float = DEFAULT_MAX_END_A, drive: DriveLimits = DriveLimits()
) -> tuple[np.ndarray, np.ndarray]:
    """F ``(B, 2)`` = (H1, H2) and G ``(B, 4)`` for pymoo's constraint domination.

    G[:, :2] are the shape constraints of ``genetics.shape_violations``
    (min V >= 0, eq 24; zero end acceleration, eq 4); G[:, 2] = 1 for an
    evaluation whose status is not ``ok`` or ``stopped`` (its objectives are unknown), else
    0; G[:, 3] the drive limits' relative excess (``DriveLimits.violations``).
    F of a ``stopped`` run is its lower bounds (a known result dominates them, so it ranks
    behind that result, never ahead of it); of any other that is not ``ok``, +inf.
    """
    ok = np.array([r.ok or r.status in BOUNDED for r in results], dtype=bool)
    F = np.array([[r.H1, r.H2] if k else [np.inf, np.inf] for r, k in zip(results, ok)], dtype=float).reshape(-1, 2)
    G = np.column_stack([shape_violations(samples, max_end_A), (~ok).astype(float), drive.violations(samples)])
    return F, G


class CurveProblem(Problem):
    """Minimise (H1, H2) of curves with ``n_points`` samples, subject to min V >= 0, A = 0 at the ends and
    the ``drive`` limits."""

    def __init__(self, evaluator, n_points: int, drive: DriveLimits = DriveLimits()):
        super().__init__(n_var=4 * n_points, n_obj=2, n_ieq_constr=N_CONSTRAINTS, xl=-np.inf, xu=np.inf)
        self.evaluator = evaluator
        self.drive = drive

    def _evaluate(self, X, out, *args, **kwargs):
        samples = to_samples(X)
        results = self.evaluator.evaluate([Curve(s) for s in samples])
        out["F"], out["G"] = objectives_and_constraints(results, samples, drive=self.drive)


class SeedSampling(Sampling):
    """The seed curves first, then children bred from random pairs of them."""

    def __init__(self, seeds: np.ndarray, sigma_c: float = 1.0, sigma_m: float = 0.1, redraws: int = 100):
        super().__init__()
        self.seeds = np.asarray(seeds, float)
        self.sigma_c, self.sigma_m, self.redraws = sigma_c, sigma_m, redraws

    def _do(self, problem, n_samples, *args, random_state=None, **kwargs):
        operators = Operators(self.sigma_c, self.sigma_m, self.redraws)
        return initial_population(self.seeds, n_samples, operators, random_state).reshape(n_samples, -1)


class CurveCrossover(Crossover):
    """Eqs 11-12: one child from two parents, weights Rc1, Rc2 ~ N(0.5, sigma_c)."""

    def __init__(self, sigma_c: float = 1.0, **kwargs):
        super().__init__(n_parents=2, n_offsprings=1, prob=1.0, **kwargs)
        self.sigma_c = sigma_c

    def _do(self, problem, X, *args, random_state=None, **kwargs):
        p1, p2 = to_samples(X[0]), to_samples(X[1])
        rc1, rc2 = draw_crossover_weights(random_state, p1.shape[0], self.sigma_c)
        return crossover(p1, p2, rc1, rc2).reshape(1, p1.shape[0], -1)


class CurveMutation(Mutation):
    """Eq 13: mix in a random seed curve with weight Rm ~ N(0, sigma_m)."""

    def __init__(self, seeds: np.ndarray, sigma_m: float = 0.1, **kwargs):
        super().__init__(prob=1.0, **kwargs)
        self.seeds = np.asarray(seeds, float)
        self.sigma_m = sigma_m

    def _do(self, problem, X, *args, random_state=None, **kwargs):
        S = to_samples(X)
        idx, rm = draw_mutation(random_state, S.shape[0], self.seeds.shape[0], self.sigma_m)
        return mutate(S, self.seeds[idx], rm).reshape(S.shape[0], -1)
