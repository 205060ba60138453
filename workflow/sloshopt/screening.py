"""Pre-screening: which children of a generation's pool get a CFD run.

Exploitation picks are made greedily by the hypervolume the candidate's
optimistic prediction (mean - kappa std of the log objective, the lower
confidence bound) would add to the front of every result evaluated so far.
The hypervolume is taken over log(H / ref): a ratio counts the same on either
objective and at any level.  Sloshing levels span an order of magnitude
(2-25 mm on the default bottle) and margins are stated as ratios; over the
objectives themselves, a millimetre off H1 where H1 is 10 mm would weigh as
much as a millimetre off H2 where H2 is 2.5 mm, and the batch would go to the
low-H1 end of the front whose H2 is worse than the modified sine's.
After each pick the front takes the pick's predicted value (the "kriging
believer"), so a batch spreads along the front instead of piling up on one
spot.  A candidate that would add nothing is ranked by how far it is from the
front (the additive epsilon of the log objectives: the log of the smallest
factor that makes it non-dominated).  Exploration picks are drawn at random
from the rest of the pool: they keep the model honest where it is unsure, and
give the held-out accuracy an unbiased sample.

Without a model (too few usable results) the stated fallback rule applies:
NSGA-II rank and crowding of the features ``pendulum_H1``, ``pendulum_H2``
(the pendulum tuned to the bottle's first mode).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .nsga import hypervolume, non_dominated, survive
from .pymoo_ops import N_CONSTRAINTS

__all__ = ["Selection", "select_by_model", "select_by_features"]


@dataclass(frozen=True)
class Selection:
    """Indices into the pool (n,) and why each was picked ('exploit' / 'explore' / 'fallback')."""

    index: np.ndarray
    reason: tuple[str, ...]


def _front(F: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """Non-dominated rows of log(F / ref) over the finite, positive rows of F (m, 2)."""
    F = F[np.isfinite(F).all(axis=1) & (F > 0).all(axis=1)]
    q = np.log(F / ref)
    return q[non_dominated(q, np.ones(len(q), bool))] if len(q) else q.reshape(0, 2)


def _epsilon(points: np.ndarray, front: np.ndarray) -> np.ndarray:
    """Additive epsilon of each point (P, 2) to ``front`` (m, 2): max_j (p_j - f_j), minimised over f."""
    if not len(front):
        return np.zeros(len(points))
    return (points[:, None, :] - front[None, :, :]).max(axis=2).min(axis=1)


def select_by_model(mean: np.ndarray, std: np.ndarray, archive_F: np.ndarray, ref: np.ndarray, n_select: int,
                    n_explore: int, kappa: float, eligible: np.ndarray, rng: np.random.Generator) -> Selection:
    """Pick ``n_select`` pool members from log predictions ``mean``, ``std`` (P, 2).

    archive_F: objectives of every result so far (m, 2), +inf for failed runs;
    ref: hypervolume reference point (2,), objectives' units (an infinite entry: 1.1 x the
    largest prediction); eligible: (P,) bool,
    candidates that may be picked (feasible shape, finite prediction).
    """
    log_ref = np.log(np.asarray(ref, float))
    if not np.isfinite(log_ref).all():  # no feasible result in generation 0: 1.1 x the worst prediction
        log_ref = np.where(np.isfinite(log_ref), log_ref, np.nanmax(np.where(np.isfinite(mean), mean, np.nan), axis=0)
                           + np.log(1.1))
    optimistic = mean - kappa * std - log_ref
    believed = mean - log_ref
    front = _front(np.asarray(archive_F, float), np.exp(log_ref))
    left = np.flatnonzero(eligible)
    n_select = min(n_select, len(left))
    n_explore = min(n_explore, n_select)
    picks, reasons = [], []
    origin = np.zeros(2)
    for _ in range(n_select - n_explore):
        base = hypervolume(front, np.ones(len(front), bool), origin) if len(front) else 0.0
        gain = np.array([hypervolume(np.vstack([front, optimistic[k]]), np.ones(len(front) + 1, bool), origin) - base
                         for k in left])
        if gain.max() > 1e-15:
            best = left[int(np.argmax(gain))]
        else:
            best = left[int(np.argmin(_epsilon(optimistic[left], front)))]
        picks.append(int(best))
        reasons.append("exploit")
        left = left[left != best]
        front = np.vstack([front, believed[best]])
    explore = rng.choice(left, size=n_explore, replace=False) if n_explore else np.empty(0, int)
    picks += [int(k) for k in explore]
    reasons += ["explore"] * len(explore)
    return Selection(np.array(picks, dtype=int), tuple(reasons))


def select_by_features(X: np.ndarray, columns: tuple[int, int], n_select: int, eligible: np.ndarray,
                       rng: np.random.Generator) -> Selection:
    """The fallback rule: NSGA-II rank and crowding of two feature columns of ``X`` (P, d)."""
    left = np.flatnonzero(eligible)
    F = X[left][:, list(columns)]
    G = np.zeros((len(left), N_CONSTRAINTS))
    idx, _, _ = survive(np.where(np.isfinite(F), F, np.inf), G, min(n_select, len(left)), rng)
    chosen = left[np.asarray(idx, int)]
    return Selection(chosen, ("fallback",) * len(chosen))
