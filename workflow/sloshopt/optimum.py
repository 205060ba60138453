"""Choosing the one curve a machine gets from the Pareto set (config ``optimum``).

Rules (``optimum.rule``), all on the objectives F = (H1, H2) of the Pareto set:

``knee`` (default)
    Normalise the non-dominated points to [0, 1] per objective with the front's
    own extremes (ideal = per-objective minimum, nadir = per-objective maximum).
    The two extreme points (least H1, least H2) then lie at (0, 1) and (1, 0);
    the knee is the point farthest from the line joining them on the side of the
    origin, i.e. the one where giving up a little of one objective buys the most
    of the other.  If no point lies on that side (a front of one or two points,
    or a straight or concave one), the point nearest the ideal point (0, 0) is
    taken.
``min_H2_with_H1_bound``
    The least H2 among points with H1 <= ``optimum.H1_bound`` (in the
    evaluator's units: rad for the surrogate, m for the CFD); needs the bound.
``min_H1`` / ``min_H2``
    The least H1 (or H2).

Ties are broken by the other objective, then by position in F.  Non-finite
rows and dominated rows are never chosen.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

__all__ = ["RULES", "OptimumError", "check_optimum_config", "choose_optimum", "knee_index", "optimum_step"]

RULES = ("knee", "min_H2_with_H1_bound", "min_H1", "min_H2")


class OptimumError(ValueError):
    """The optimum cannot be chosen as configured; the message names the config field."""


def check_optimum_config(optimum: dict) -> tuple[str, float | None]:
    """(rule, H1_bound) of a config ``optimum`` section, or OptimumError naming the field."""
    rule = optimum.get("rule", "knee")
    if rule not in RULES:
        raise OptimumError(f"config field 'optimum.rule': got {rule!r}, allowed: one of {', '.join(RULES)}")
    bound = optimum.get("H1_bound")
    if rule == "min_H2_with_H1_bound":
        if bound is None:
            raise OptimumError("config field 'optimum.H1_bound' is required by optimum.rule = min_H2_with_H1_bound "
                               "(the largest H1 allowed, in the evaluator's units)")
        if not np.isfinite(bound) or bound <= 0:
            raise OptimumError(f"config field 'optimum.H1_bound': got {bound!r}, allowed: number > 0")
    return rule, (None if bound is None else float(bound))


def _candidates(F: np.ndarray) -> np.ndarray:
    """Indices of the finite, non-dominated rows of F."""
    finite = np.flatnonzero(np.all(np.isfinite(F), axis=1))
    keep = []
    for i in finite:
        dominated = np.all(F[finite] <= F[i], axis=1) & np.any(F[finite] < F[i], axis=1)
        if not dominated.any():
            keep.append(i)
    return np.array(keep, dtype=int)


def _least(F: np.ndarray, idx: np.ndarray, first: int) -> int:
    """Index in ``idx`` with the least objective ``first``, ties by the other objective."""
    other = 1 - first
    order = np.lexsort((idx, F[idx, other], F[idx, first]))
    return int(idx[order[0]])


def knee_index(F: np.ndarray) -> int:
    """Index of the knee of the front F (n, 2): see the module docstring."""
    F = np.asarray(F, float)
    idx = _candidates(F)
    if idx.size == 0:
        raise OptimumError("no finite point on the Pareto set to choose from")
    if idx.size == 1:
        return int(idx[0])
    P = F[idx]
    lo, hi = P.min(axis=0), P.max(axis=0)
    span = np.where(hi > lo, hi - lo, 1.0)
    N = (P - lo) / span
    # The extremes sit at (0, 1) (least H1) and (1, 0) (least H2); the line through
    # them is x + y = 1, and the distance of a point below it is (1 - x - y) / sqrt(2).
    distance = (1.0 - N.sum(axis=1)) / np.sqrt(2.0)
    if distance.max() > 1e-12:
        best = np.flatnonzero(distance >= distance.max() - 1e-12)
    else:
        to_ideal = np.hypot(N[:, 0], N[:, 1])
        best = np.flatnonzero(to_ideal <= to_ideal.min() + 1e-12)
    return _least(F, idx[best], 0)


def choose_optimum(F, rule: str = "knee", H1_bound: float | None = None) -> int:
    """Index into F (n, 2) = (H1, H2) of the point the rule picks.

    Parameters
    ----------
    F : array (n, 2)
        H1, H2 of the candidate points (the Pareto set), in the evaluator's units.
    rule : str
        One of ``RULES``.
    H1_bound : float, optional
        Largest admissible H1 for ``min_H2_with_H1_bound``.

    Returns
    -------
    int
        Row of F.  Raises OptimumError (naming the config field) when the rule
        cannot be applied.
    """
    F = np.asarray(F, float).reshape(-1, 2)
    rule, H1_bound = check_optimum_config({"rule": rule, "H1_bound": H1_bound})
    if rule == "knee":
        return knee_index(F)
    idx = _candidates(F)
    if idx.size == 0:
        raise OptimumError("no finite point on the Pareto set to choose from")
    if rule == "min_H1":
        return _least(F, idx, 0)
    if rule == "min_H2":
        return _least(F, idx, 1)
    within = idx[F[idx, 0] <= H1_bound]
    if within.size == 0:
        raise OptimumError(f"config field 'optimum.H1_bound' = {H1_bound:g} is below every H1 of the Pareto set "
                           f"(least H1 = {F[idx, 0].min():.6g}); raise the bound or use optimum.rule = min_H1")
    return _least(F, within, 1)


DESCRIPTIONS = {
    "knee": "knee of the front: farthest point from the line joining its extremes, objectives normalised to [0, 1]",
    "min_H2_with_H1_bound": "least H2 among the Pareto points with H1 <= {bound:g} {units}",
    "min_H1": "least H1 on the Pareto set",
    "min_H2": "least H2 on the Pareto set",
}


def optimum_step(optimum: dict, pareto_csv, history_csv, out_json, log=None) -> dict:
    """Read pareto.csv (or a confirmation's confirmed.csv), apply the configured rule, write the optimum as JSON."""
    with open(pareto_csv, newline="") as fh:
        rows = [r for r in csv.DictReader(fh) if r["curve_csv"]]  # a confirmation's reference row has none
    with open(history_csv, newline="") as fh:
        units = list(csv.DictReader(fh))[-1]["units"]
    if not rows:
        raise OptimumError(f"{pareto_csv}: the Pareto set is empty (no feasible curve); no optimum to report")
    F = np.array([[float(r["H1"]), float(r["H2"])] for r in rows])
    rule, bound = check_optimum_config(optimum)
    k = choose_optimum(F, rule, bound)
    out = {"id": rows[k]["id"], "H1": float(F[k, 0]), "H2": float(F[k, 1]), "units": units, "rule": rule,
           "H1_bound": bound, "description": DESCRIPTIONS[rule].format(bound=bound or 0.0, units=units),
           "pareto_size": len(rows), "pareto_row": k, "curve_csv": rows[k]["curve_csv"],
           "result_json": rows[k].get("result_json", ""), "slot": rows[k].get("slot", "")}
    Path(out_json).write_text(json.dumps(out, indent=2) + "\n")
    if log is not None:
        Path(log).write_text(f"optimum ({rule}): {out['id']}  H1 {out['H1']:.6g} {units}  H2 {out['H2']:.6g} {units}\n")
    return out
