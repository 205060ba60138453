"""Pre-screening: which children of a generation's pool get a CFD run.

Exploitation picks are made greedily by the hypervolume the candidate's
optimistic prediction (exp(mean - kappa std) per objective, the lower
confidence bound) would add to the front of every result evaluated so far;
after each pick the front takes the pick's predicted value (the "kriging
believer"), so a batch spreads along the front instead of piling up on one
spot.  A candidate that would add nothing is ranked by how far it is from the
front (the additive epsilon: the smallest step, in units of the reference
point, that makes it non-dominated).  Exploration picks are drawn at random
from the rest of the pool: they keep the model honest where it is unsure, and
give the held-out accuracy an unbiased sample.

Focus picks (with an ``H1_bound``: the optimum rule's H1 margin on the loop
mesh) serve the rule that will choose the optimum, the least H2 within the
bound: a share of the exploitation picks goes to the candidate of least
optimistic H2 among those whose optimistic H1 is within the bound, interleaved
with the hypervolume picks and with the same believer update.  Hypervolume
alone values a point at the bound by the thin strip it adds there, so it
spends most picks on the front's low-H1 end, where such a rule never chooses.

Without a model (too few usable results) the stated fallback rule applies:
NSGA-II rank and crowding of the features ``pendulum_H1``, ``pendulum_H2``
(the pendulum tuned to the bottle's first mode).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .nsga import hypervolume, non_dominated, survive
from .operators import N_CONSTRAINTS

__all__ = ["Selection", "Picks", "select_by_model", "select_by_features"]


@dataclass(frozen=True)
class Selection:
    """Indices into the pool (n,) and why each was picked ('exploit' / 'explore' / 'fallback')."""

    index: np.ndarray
    reason: tuple[str, ...]


def _front(F: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """Non-dominated rows of finite F (m, 2), scaled by ``ref``."""
    F = F[np.isfinite(F).all(axis=1)] / ref
    return F[non_dominated(F, np.ones(len(F), bool))] if len(F) else F.reshape(0, 2)


def _epsilon(points: np.ndarray, front: np.ndarray) -> np.ndarray:
    """Additive epsilon of each point (P, 2) to ``front`` (m, 2): max_j (p_j - f_j), minimised over f."""
    if not len(front):
        return np.zeros(len(points))
    return (points[:, None, :] - front[None, :, :]).max(axis=2).min(axis=1)


def _focus_at(n_exploit: int, n_focus: int) -> set[int]:
    """Positions of ``n_focus`` focus picks among ``n_exploit`` exploitation picks, spread evenly
    (the first pick goes to the hypervolume unless every pick is a focus pick)."""
    return {k for k in range(n_exploit) if (k + 1) * n_focus // n_exploit > k * n_focus // n_exploit}


@dataclass(frozen=True)
class Picks:
    """What ``select_by_model`` picks: ``n`` pool members, ``n_explore`` of them at random, the rest by the
    optimistic prediction exp(mean - ``kappa`` std); with an ``H1_bound`` (objectives' units) a share
    ``focus`` of the exploitation picks goes to the least optimistic H2 within the bound."""

    n: int
    n_explore: int
    kappa: float
    H1_bound: float | None = None
    focus: float = 0.0


def _hypervolume_pick(optimistic: np.ndarray, left: np.ndarray, front: np.ndarray) -> int:
    """The candidate of ``left`` whose optimistic point (rows of ``optimistic``, scaled) adds the most
    hypervolume to ``front`` (m, 2), or, if none adds any, the one nearest it (additive epsilon)."""
    unit = np.ones(2)
    base = hypervolume(front, np.ones(len(front), bool), unit) if len(front) else 0.0
    gain = np.array(
        [hypervolume(np.vstack([front, optimistic[k]]), np.ones(len(front) + 1, bool), unit) - base for k in left]
    )
    if gain.max() > 1e-15:
        return int(left[int(np.argmax(gain))])
    return int(left[int(np.argmin(_epsilon(optimistic[left], front)))])


def select_by_model(
    mean: np.ndarray,
    std: np.ndarray,
    archive_F: np.ndarray,
    ref: np.ndarray,
    eligible: np.ndarray,
    picks: Picks,
    rng: np.random.Generator,
) -> Selection:
    """Pick ``picks.n`` pool members from log predictions ``mean``, ``std`` (P, 2).

    archive_F: objectives of every result so far (m, 2), +inf for failed runs;
    ref: hypervolume reference point (2,), objectives' units; eligible: (P,) bool,
    candidates that may be picked (feasible shape, finite prediction).
    """
    ref = np.asarray(ref, float)
    optimistic = np.exp(mean - picks.kappa * std) / ref
    believed = np.exp(mean) / ref
    front = _front(np.asarray(archive_F, float), ref)
    left = np.flatnonzero(eligible)
    n_select = min(picks.n, len(left))
    n_explore = min(picks.n_explore, n_select)
    chosen, reasons = [], []
    n_exploit = n_select - n_explore
    H1_bound = picks.H1_bound
    focus_at = _focus_at(n_exploit, int(round(picks.focus * n_exploit)) if H1_bound is not None else 0)
    bound = H1_bound / ref[0] if H1_bound is not None else np.nan
    for i in range(n_exploit):
        within = left[optimistic[left, 0] <= bound] if i in focus_at else left[:0]
        if len(within):
            best, reason = int(within[np.argmin(optimistic[within, 1])]), "focus"
        else:
            best, reason = _hypervolume_pick(optimistic, left, front), "exploit"
        chosen.append(best)
        reasons.append(reason)
        left = left[left != best]
        front = np.vstack([front, believed[best]])
    explore = rng.choice(left, size=n_explore, replace=False) if n_explore else np.empty(0, int)
    chosen += [int(k) for k in explore]
    reasons += ["explore"] * len(explore)
    return Selection(np.array(chosen, dtype=int), tuple(reasons))


def select_by_features(
    X: np.ndarray, columns: tuple[int, int], n_select: int, eligible: np.ndarray, rng: np.random.Generator
) -> Selection:
    """The fallback rule: NSGA-II rank and crowding of two feature columns of ``X`` (P, d)."""
    left = np.flatnonzero(eligible)
    F = X[left][:, list(columns)]
    G = np.zeros((len(left), N_CONSTRAINTS))
    idx, _, _ = survive(np.where(np.isfinite(F), F, np.inf), G, min(n_select, len(left)), rng)
    chosen = left[np.asarray(idx, int)]
    return Selection(chosen, ("fallback",) * len(chosen))
