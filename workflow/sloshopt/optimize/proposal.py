"""The screening model proposes curves: NSGA-II on its optimistic prediction, in silico.

The screened mode's model filters the children one generation breeds.  With ``screening.propose`` it also
searches: starting from those children, NSGA-II (pymoo's survival and tournament of ``optimize.nsga``, the
paper's whole-curve operators of ``optimize.genetics``) runs ``generations`` generations of ``population``
curves on the lower confidence bound of the model's log objectives, mean - kappa x std.  No run is spent;
its last population joins the pool the model then picks the generation's evaluations from, so the picks can
come from many generations of search away from the last real ones.  A child over the drive limits or the
shape constraints is drawn again while breeding and counts as infeasible in the survival (``constraints``).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from .genetics import Operators, breed, shape_violations
from .nsga import select_parents, survive

__all__ = ["Proposal", "propose_by_model"]


class Proposal(NamedTuple):
    """The in-silico search's size: ``generations`` of ``population`` curves, and its optimism ``kappa``
    (log units; the screening's)."""

    generations: int
    population: int
    kappa: float


def constraints(samples: np.ndarray, operators: Operators) -> np.ndarray:
    """pymoo's G ``(B, 3)`` of curves ``samples`` ``(B, 4, n)``: eq 24, eq 4 and the drive limits (<= 0 keeps)."""
    return np.column_stack([shape_violations(samples, operators.max_end_A), operators.drive.violations(samples)])


def _optimistic(predict: Callable, samples: np.ndarray, kappa: float) -> np.ndarray:
    """The lower confidence bound ``(B, 2)`` of the predicted log objectives (inf where none)."""
    mean, std = predict(samples)
    lcb = mean - kappa * std
    return np.where(np.isfinite(lcb), lcb, np.inf)


def propose_by_model(
    predict: Callable, start: np.ndarray, seeds: np.ndarray, operators: Operators, proposal: Proposal, rng
) -> tuple[np.ndarray, np.ndarray]:
    """The last population ``(population, 4, n)`` of an in-silico NSGA-II and each curve's breeding draws.

    ``predict``: curves ``(B, 4, n)`` -> (mean, std) of the model's log objectives, each ``(B, 2)``;
    ``start`` ``(M, 4, n)``: the first population's candidates (the best ``population`` of them by rank
    and crowding start); ``seeds``: the curves mutation mixes in; ``rng``: the search's generator.
    """
    size = min(proposal.population, len(start))
    pop, draws = np.asarray(start, float), np.zeros(len(start), dtype=int)
    F, G = _optimistic(predict, pop, proposal.kappa), constraints(pop, operators)
    keep, rank, crowding = survive(F, G, size, rng)
    pop, draws, F, G = pop[keep], draws[keep], F[keep], G[keep]
    for _ in range(proposal.generations):
        pairs = select_parents(F, G, rank, crowding, size, rng)
        children, child_draws = breed(pop[pairs[:, 0]], pop[pairs[:, 1]], seeds, operators, rng)
        pop, draws = np.concatenate([pop, children]), np.concatenate([draws, child_draws])
        F = np.concatenate([F, _optimistic(predict, children, proposal.kappa)])
        G = np.concatenate([G, constraints(children, operators)])
        keep, rank, crowding = survive(F, G, size, rng)
        pop, draws, F, G = pop[keep], draws[keep], F[keep], G[keep]
    return pop, draws
