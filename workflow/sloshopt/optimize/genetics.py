"""Whole-curve genetic operations (paper eqs 11-13) as array kernels.

Curves enter as sample arrays of shape ``(..., 4, n)`` (S, V, A, J on the
uniform grid).  Both operations are weighted sums of curves, so the
derivatives of a child follow exactly from the product rule:

crossover (eqs 11-12), with the linear weight f(T) = Rc1 T + Rc2 (1 - T),
    S = S2 + f D,  V = V2 + f' D + f D',  A = A2 + 2 f' D' + f D'',
    J = J2 + 3 f' D'' + f D''',  where D = S1 - S2 and f' = Rc1 - Rc2;
mutation (eq 13), with a constant weight Rm,
    S = Rm Si + (1 - Rm) Sc (and the same for V, A, J).

Both keep S(0) = 0, S(1) = 1 and V = A = 0 at the ends exactly.
Randomness always comes in as a ``numpy.random.Generator``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..curves.curve import grid
from .drive import DriveLimits

__all__ = [
    "crossover",
    "mutate",
    "draw_crossover_weights",
    "draw_mutation",
    "shape_violations",
    "Operators",
    "breed",
    "initial_population",
]

DEFAULT_MAX_END_A = 1e-6
"""Largest |A(0)|, |A(1)| of a dwell-rise-dwell curve (eq 4)."""

MIN_V_ROUNDING = 1e-12
"""min V down to -1e-12 counts as monotone: closed forms round to -3e-16 at a dwell."""


def shape_violations(samples: np.ndarray, max_end_A: float = DEFAULT_MAX_END_A) -> np.ndarray:
    """Constraint values ``(B, 2)``, feasible where <= 0.

    Column 0: -min V - MIN_V_ROUNDING, the monotonicity constraint min S'(T) >= 0
    of eq 24 (rounding below zero forgiven).
    Column 1: max(|A(0)|, |A(1)|) - max_end_A, the dwell-rise-dwell end
    condition of eq 4 (the cubic of Table I and children it passes its end
    accelerations to break it).
    """
    samples = np.asarray(samples, float).reshape(-1, *np.shape(samples)[-2:])
    end_A = np.maximum(np.abs(samples[:, 2, 0]), np.abs(samples[:, 2, -1]))
    return np.column_stack([-samples[:, 1].min(axis=-1) - MIN_V_ROUNDING, end_A - max_end_A])


def crossover(p1: np.ndarray, p2: np.ndarray, rc1, rc2) -> np.ndarray:
    """Child f p1 + (1 - f) p2 with f(T) = rc1 T + rc2 (1 - T) (eqs 11-12).

    ``p1``, ``p2``: samples ``(..., 4, n)``; ``rc1``, ``rc2``: scalars or arrays
    of the leading shape ``(...)``.  Returns samples of the same shape.
    """
    p1, p2 = np.asarray(p1, float), np.asarray(p2, float)
    rc1 = np.asarray(rc1, float)[..., None]
    rc2 = np.asarray(rc2, float)[..., None]
    T = grid(p1.shape[-1])
    f = rc1 * T + rc2 * (1.0 - T)
    df = rc1 - rc2
    D = p1 - p2
    child = np.empty(np.broadcast_shapes(p1.shape, p2.shape))
    child[..., 0, :] = p2[..., 0, :] + f * D[..., 0, :]
    for k in (1, 2, 3):  # d^k/dT^k (f D) = f D^(k) + k f' D^(k-1), since f'' = 0
        child[..., k, :] = p2[..., k, :] + f * D[..., k, :] + k * df * D[..., k - 1, :]
    return child


def mutate(child: np.ndarray, seed: np.ndarray, rm) -> np.ndarray:
    """Rm seed + (1 - Rm) child (eq 13); ``rm`` scalar or of the leading shape."""
    rm = np.asarray(rm, float)[..., None, None]
    return rm * np.asarray(seed, float) + (1.0 - rm) * np.asarray(child, float)


def draw_crossover_weights(rng: np.random.Generator, size, sigma_c: float) -> tuple[np.ndarray, np.ndarray]:
    """Rc1, Rc2 ~ N(0.5, sigma_c), each of shape ``size``."""
    return rng.normal(0.5, sigma_c, size), rng.normal(0.5, sigma_c, size)


def draw_mutation(rng: np.random.Generator, size, n_seeds: int, sigma_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Indices of the seed curves to mix in and Rm ~ N(0, sigma_m), each of shape ``size``."""
    return rng.integers(0, n_seeds, size), rng.normal(0.0, sigma_m, size)


@dataclass(frozen=True)
class Operators:
    """The settings of crossover and mutation and of the redraw of children a survival step would reject.

    sigma_c: std of the crossover weights Rc1, Rc2 (eqs 11-12); sigma_m: std of the mutation weight Rm
    (eq 13); redraws: how many times an infeasible child is drawn again (0: never); max_end_A: the largest
    |A(0)|, |A(1)| of a feasible child (eq 4); drive: the drive limits a feasible child keeps.
    """

    sigma_c: float
    sigma_m: float
    redraws: int = 0
    max_end_A: float = DEFAULT_MAX_END_A
    drive: DriveLimits = DriveLimits()


def breed(
    p1: np.ndarray, p2: np.ndarray, seeds: np.ndarray, operators: Operators, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """Crossover then mutation of parent pairs ``p1[i]``, ``p2[i]`` (each ``(m, 4, n)``).

    ``seeds`` ``(K, 4, n)`` are the initial individuals that mutation mixes in.
    With ``operators.redraws > 0`` a child that violates a ``shape_violations``
    constraint (min V >= 0, eq 24; zero end acceleration, eq 4) or a limit of
    ``operators.drive`` is drawn again, up to ``redraws`` times, so no costly evaluation
    is spent on a curve that the survival step would reject.
    Returns the children ``(m, 4, n)`` and how many draws each took ``(m,)``.
    """
    m = p1.shape[0]
    children = np.empty_like(p1, dtype=float)
    draws = np.zeros(m, dtype=int)
    todo = np.arange(m)
    for _ in range(operators.redraws + 1):
        rc1, rc2 = draw_crossover_weights(rng, todo.size, operators.sigma_c)
        idx, rm = draw_mutation(rng, todo.size, seeds.shape[0], operators.sigma_m)
        children[todo] = mutate(crossover(p1[todo], p2[todo], rc1, rc2), seeds[idx], rm)
        draws[todo] += 1
        shape_bad = np.any(shape_violations(children[todo], operators.max_end_A) > 0, axis=1)
        todo = todo[shape_bad | (operators.drive.violations(children[todo]) > 0)]
        if todo.size == 0 or operators.redraws == 0:
            break
    return children, draws


def initial_population(seeds: np.ndarray, size: int, operators: Operators, rng: np.random.Generator) -> np.ndarray:
    """``size`` curves ``(size, 4, n)``: the seeds (the first ``size`` of them if
    there are more), then children of uniformly drawn distinct seed pairs, bred by ``operators``."""
    K = seeds.shape[0]
    if size <= K:
        return seeds[:size].copy()
    m = size - K
    pairs = np.array([rng.choice(K, 2, replace=False) for _ in range(m)])
    children, _ = breed(seeds[pairs[:, 0]], seeds[pairs[:, 1]], seeds, operators, rng)
    return np.concatenate([seeds, children])
