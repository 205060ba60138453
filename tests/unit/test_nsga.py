"""The crowded binary tournament of ``optimize.nsga`` against the rules of NSGA-II (Deb et al. 2002).

Two individuals make every tournament the same pair, so the winner of each is known in advance.
"""

import numpy as np
import pytest
from sloshopt.optimize.nsga import select_parents
from sloshopt.optimize.operators import N_CONSTRAINTS

FEASIBLE = np.full(N_CONSTRAINTS, -1.0)
SEEDS = range(5)


def _parents(F, G, crowding, seed, n_matings=20):
    F, G = np.asarray(F, float), np.asarray(G, float)
    return select_parents(
        F, G, np.zeros(len(F), int), np.asarray(crowding, float), n_matings, np.random.default_rng(seed)
    )


@pytest.mark.parametrize("seed", SEEDS)
def test_a_dominated_individual_never_beats_its_dominator(seed):
    # The dominated one has the larger crowding distance: domination decides before crowding.
    parents = _parents([[0.1, 0.1], [0.2, 0.2]], [FEASIBLE, FEASIBLE], [0.0, np.inf], seed)
    assert parents.shape == (20, 2)
    assert np.all(parents == 0)


@pytest.mark.parametrize("seed", SEEDS)
def test_crowding_breaks_ties_between_non_dominated_individuals(seed):
    parents = _parents([[0.1, 0.3], [0.3, 0.1]], [FEASIBLE, FEASIBLE], [0.5, 2.0], seed)
    assert np.all(parents == 1)


def test_equal_crowding_is_decided_at_random():
    parents = _parents([[0.1, 0.3], [0.3, 0.1]], [FEASIBLE, FEASIBLE], [1.0, 1.0], 0, n_matings=200)
    assert 0.3 < np.mean(parents) < 0.7


@pytest.mark.parametrize("seed", SEEDS)
def test_a_feasible_individual_beats_an_infeasible_one(seed):
    # The infeasible one dominates in the objectives and is more crowded: feasibility decides first.
    G_bad = FEASIBLE.copy()
    G_bad[0] = 0.1
    parents = _parents([[0.1, 0.1], [0.2, 0.2]], [G_bad, FEASIBLE], [np.inf, 0.0], seed)
    assert np.all(parents == 1)


@pytest.mark.parametrize("seed", SEEDS)
def test_the_less_violating_of_two_infeasible_individuals_wins(seed):
    G_little, G_much = FEASIBLE.copy(), FEASIBLE.copy()
    G_little[1], G_much[1] = 0.1, 3.0
    parents = _parents([[0.1, 0.1], [0.2, 0.2]], [G_much, G_little], [np.inf, 0.0], seed)
    assert np.all(parents == 1)


def test_the_seed_reproduces_the_parents():
    gen = np.random.default_rng(3)
    F, G, crowding = gen.random((10, 2)), gen.normal(size=(10, N_CONSTRAINTS)) - 1.0, gen.random(10)
    a, b, c = (_parents(F, G, crowding, seed) for seed in (7, 7, 8))
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    assert a.dtype.kind == "i" and a.min() >= 0 and a.max() < 10
