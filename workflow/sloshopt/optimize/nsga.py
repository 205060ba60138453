"""NSGA-II survival and parent selection on plain arrays, through pymoo.

The study runs one generation per set of jobs, so the state between steps is
arrays on disk, not a pymoo algorithm object.  These functions rebuild the
pymoo populations they need, run pymoo's rank-and-crowding survival and the
crowded binary tournament of pymoo's NSGA-II, and hand plain arrays back.
"""

from __future__ import annotations

import numpy as np
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.core.population import Population
from pymoo.core.problem import Problem
from pymoo.indicators.hv import HV
from pymoo.operators.survival.rank_and_crowding import RankAndCrowding
from pymoo.util.nds.non_dominated_sorting import NonDominatedSorting

from .operators import N_CONSTRAINTS

__all__ = ["survive", "select_parents", "hypervolume", "non_dominated", "constraint_violation"]

_PROBLEM = Problem(n_var=1, n_obj=2, n_ieq_constr=N_CONSTRAINTS)


def constraint_violation(G: np.ndarray) -> np.ndarray:
    """pymoo's CV: the sum of positive constraint values, shape (B,)."""
    return np.maximum(np.asarray(G, float), 0.0).sum(axis=1)


def _population(F, G, rank=None, crowding=None) -> Population:
    """A pymoo population of F and G (pymoo derives CV and feasibility from G)."""
    pop = Population.new("F", np.asarray(F, float), "G", np.asarray(G, float))
    if rank is not None:
        pop.set("rank", rank, "crowding", crowding)
    return pop


def survive(F: np.ndarray, G: np.ndarray, n_survive: int, rng: np.random.Generator):
    """Indices of the NSGA-II survivors with their rank and crowding distance.

    Feasible individuals compete by non-domination rank, then crowding;
    infeasible ones (CV > 0) only fill up, least violating first.
    Returns (indices (n,), rank (n,), crowding (n,)); infeasible survivors
    get rank = large and crowding = 0.
    """
    pop = _population(F, G)
    idx = RankAndCrowding().do(_PROBLEM, pop, n_survive=n_survive, random_state=rng, return_indices=True)
    idx = np.asarray(idx, dtype=int)
    rank = np.array([pop[i].get("rank") if pop[i].get("rank") is not None else len(pop) for i in idx], dtype=int)
    crowding = np.array(
        [pop[i].get("crowding") if pop[i].get("crowding") is not None else 0.0 for i in idx], dtype=float
    )
    return idx, rank, crowding


def _nsga2(rng: np.random.Generator) -> NSGA2:
    """pymoo's NSGA-II drawing from ``rng``: the algorithm its tournament compares for (it reads the
    tournament type and the generator from it), as ``NSGA2.setup`` would leave it for a run."""
    algorithm = NSGA2()
    algorithm.random_state = rng
    return algorithm


def select_parents(F, G, rank, crowding, n_matings: int, rng: np.random.Generator) -> np.ndarray:
    """Crowded binary tournament (NSGA-II): parent index pairs, shape (n_matings, 2).

    Feasible pairs are decided by domination, then larger crowding; a pair with an infeasible member by
    smaller CV; remaining ties at random from ``rng``.
    """
    pop = _population(F, G, rank, crowding)
    algorithm = _nsga2(rng)
    selection = algorithm.mating.selection
    return np.asarray(
        selection.do(_PROBLEM, pop, n_matings, n_parents=2, to_pop=False, algorithm=algorithm, random_state=rng),
        dtype=int,
    )


def non_dominated(F: np.ndarray, feasible: np.ndarray) -> np.ndarray:
    """Indices of the non-dominated feasible rows of F."""
    idx = np.flatnonzero(feasible)
    if idx.size == 0:
        return idx
    front = NonDominatedSorting().do(F[idx], only_non_dominated_front=True)
    return idx[np.sort(front)]


def hypervolume(F: np.ndarray, feasible: np.ndarray, ref_point: np.ndarray) -> float:
    """Hypervolume of the feasible points of F below ``ref_point`` (objective units squared)."""
    pts = F[feasible]
    pts = pts[np.all(pts < ref_point, axis=1)]
    return float(HV(ref_point=np.asarray(ref_point, float))(pts)) if len(pts) else 0.0
