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
``min_H2_with_H1_margin``
    The least H2 among points whose H1 is at least ``optimum.H1_margin``
    (a fraction, default 0.25: the paper's margin) below the modified sine's
    H1, measured the same way (the confirmation's run of it, else generation
    0's).  So the rule carries over to any bottle and machine.  When no point
    has that margin, the least H1 is taken and the optimum says so; without a
    measured modified sine (a failed run) the knee is taken instead.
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
from typing import NamedTuple

import numpy as np

__all__ = [
    "value_columns",
    "RULES",
    "MARGIN_RULE",
    "OptimumError",
    "OptimumRule",
    "check_optimum_config",
    "choose_optimum",
    "knee_index",
    "reference_H1",
    "optimum_step",
]

RULES = ("knee", "min_H2_with_H1_margin", "min_H2_with_H1_bound", "min_H1", "min_H2")
MARGIN_RULE = "min_H2_with_H1_margin"
DEFAULT_H1_MARGIN = 0.25


class OptimumError(ValueError):
    """The optimum cannot be chosen as configured; the message names the config field."""


class OptimumRule(NamedTuple):
    """A checked ``optimum`` section: the rule and its bound (evaluator's units) or margin (fraction)."""

    rule: str = "knee"
    H1_bound: float | None = None
    H1_margin: float = DEFAULT_H1_MARGIN

    def as_dict(self) -> dict:
        """The ``optimum`` section of this rule (``check_optimum_config`` gives the rule back)."""
        return {
            "rule": self.rule,
            "H1_margin": self.H1_margin,
            **({} if self.H1_bound is None else {"H1_bound": self.H1_bound}),
        }

    @property
    def needs_reference(self) -> bool:
        """Whether the rule measures H1 against the modified sine's."""
        return self.rule == MARGIN_RULE

    def bound(self, reference_H1: float | None = None) -> float | None:
        """The largest H1 the rule admits: ``H1_bound``, or (1 - margin) x ``reference_H1``; None if none."""
        if self.rule == "min_H2_with_H1_bound":
            return self.H1_bound
        if self.needs_reference and reference_H1 is not None and np.isfinite(reference_H1) and reference_H1 > 0:
            return (1.0 - self.H1_margin) * float(reference_H1)
        return None


def check_optimum_config(optimum: dict | OptimumRule) -> OptimumRule:
    """The checked rule of a config ``optimum`` section (or of a rule), or OptimumError naming the field."""
    if isinstance(optimum, OptimumRule):
        optimum = optimum.as_dict()
    rule = optimum.get("rule", "knee")
    if rule not in RULES:
        raise OptimumError(f"config field 'optimum.rule': got {rule!r}, allowed: one of {', '.join(RULES)}")
    bound = optimum.get("H1_bound")
    if rule == "min_H2_with_H1_bound":
        if bound is None:
            raise OptimumError(
                "config field 'optimum.H1_bound' is required by optimum.rule = min_H2_with_H1_bound "
                "(the largest H1 allowed, in the evaluator's units)"
            )
        if not np.isfinite(bound) or bound <= 0:
            raise OptimumError(f"config field 'optimum.H1_bound': got {bound!r}, allowed: number > 0")
    margin = optimum.get("H1_margin", DEFAULT_H1_MARGIN)
    if isinstance(margin, bool) or not isinstance(margin, (int, float)) or not 0 < margin < 1:
        raise OptimumError(f"config field 'optimum.H1_margin': got {margin!r}, allowed: a fraction in (0, 1)")
    return OptimumRule(rule, None if bound is None else float(bound), float(margin))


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


def choose_optimum(
    F,
    rule: str = "knee",
    H1_bound: float | None = None,
    *,
    H1_margin: float = DEFAULT_H1_MARGIN,
    reference_H1: float | None = None,
) -> int:
    """Index into F (n, 2) = (H1, H2) of the point the rule picks.

    Parameters
    ----------
    F : array (n, 2)
        H1, H2 of the candidate points (the Pareto set), in the evaluator's units.
    rule : str
        One of ``RULES``.
    H1_bound : float, optional
        Largest admissible H1 for ``min_H2_with_H1_bound``.
    H1_margin, reference_H1 : float
        For ``min_H2_with_H1_margin``: the fraction by which H1 must be below
        ``reference_H1``, the modified sine's H1 in the units of F.

    Returns
    -------
    int
        Row of F.  Raises OptimumError (naming the config field) when the rule
        cannot be applied.
    """
    F = np.asarray(F, float).reshape(-1, 2)
    r = check_optimum_config({"rule": rule, "H1_bound": H1_bound, "H1_margin": H1_margin})
    if r.rule == "knee":
        return knee_index(F)
    idx = _candidates(F)
    if idx.size == 0:
        raise OptimumError("no finite point on the Pareto set to choose from")
    if r.rule == "min_H1":
        return _least(F, idx, 0)
    if r.rule == "min_H2":
        return _least(F, idx, 1)
    bound = r.bound(reference_H1)
    if bound is None:
        raise OptimumError(f"optimum.rule = {MARGIN_RULE} needs the modified sine's H1, got {reference_H1!r}")
    within = idx[F[idx, 0] <= bound]
    if within.size == 0:
        field = "optimum.H1_bound" if r.rule == "min_H2_with_H1_bound" else "optimum.H1_margin"
        raise OptimumError(
            f"config field '{field}': the bound H1 <= {bound:.6g} is below every H1 of the Pareto set "
            f"(least H1 = {F[idx, 0].min():.6g}); raise the bound or use optimum.rule = min_H1"
        )
    return _least(F, within, 1)


def value_columns(rows: list[dict]) -> tuple[str, str]:
    """The columns the rule reads: a confirmation's zero-step values when every row has them
    (``confirm.step_ratio`` > 1), else H1, H2."""
    extrapolated = ("H1_extrapolated", "H2_extrapolated")
    return extrapolated if rows and all(r.get(extrapolated[0]) for r in rows) else ("H1", "H2")


def reference_H1(table_csv, ident: str) -> float | None:
    """H1 of the row ``ident`` (its ``slot`` or ``id``) of a verdicts or confirmed table (its zero-step
    value when it has one); None if absent or not ok."""
    with open(table_csv, newline="") as fh:
        for row in csv.DictReader(fh):
            if ident in (row.get("slot"), row.get("id")):
                col = "H1_extrapolated" if row.get("H1_extrapolated") else "H1"
                value = float(row[col]) if row.get(col) not in (None, "") else float("nan")
                return value if row.get("status", "ok") in ("ok", "reached_top") and np.isfinite(value) else None
    return None


DESCRIPTIONS = {
    "knee": "knee of the front: farthest point from the line joining its extremes, objectives normalised to [0, 1]",
    MARGIN_RULE: "least H2 among the Pareto points with H1 at least {margin:.0%} below the modified sine's "
    "({reference:.6g} {units}): H1 <= {bound:.6g} {units}",
    "min_H2_with_H1_bound": "least H2 among the Pareto points with H1 <= {bound:g} {units}",
    "min_H1": "least H1 on the Pareto set",
    "min_H2": "least H2 on the Pareto set",
}


def _read_front(pareto_csv, history_csv) -> tuple[list[dict], str]:
    """The rows of pareto.csv (or confirmed.csv) that have a curve, and the evaluator's units (history.csv)."""
    with open(pareto_csv, newline="") as fh:
        rows = [r for r in csv.DictReader(fh) if r["curve_csv"]]  # a confirmation's reference row has none
    with open(history_csv, newline="") as fh:
        units = list(csv.DictReader(fh))[-1]["units"]
    if not rows:
        raise OptimumError(f"{pareto_csv}: the Pareto set is empty (no feasible curve); no optimum to report")
    return rows, units


def _choose(
    F: np.ndarray, r: OptimumRule, ref: float | None, units: str, reference_csv
) -> tuple[int, bool | None, str]:
    """Row of F (n, 2) the rule picks, whether the margin rule met its margin (None for the other rules) and a
    note of the fallback it took if not (the knee without a measured ``ref``, else the least H1)."""
    if not r.needs_reference:
        return choose_optimum(F, r.rule, r.H1_bound), None, ""
    try:
        return choose_optimum(F, r.rule, H1_margin=r.H1_margin, reference_H1=ref), True, ""
    except OptimumError:
        bound = r.bound(ref)
        k = knee_index(F) if bound is None else choose_optimum(F, "min_H1")
        where = f"in {reference_csv}" if reference_csv else "(this study does not evaluate it)"
        note = (
            f"no measured H1 of the modified sine {where}: the knee is taken"
            if bound is None
            else f"no Pareto point has H1 <= {bound:.6g} {units} ({1 - r.H1_margin:.2f} x the modified sine's "
            f"{ref:.6g}): the least H1 ({F[k, 0]:.6g}) is taken"
        )
        return k, False, note


def _optimum_record(
    rows: list[dict], F: np.ndarray, k: int, cols: tuple[str, str], units: str, r: OptimumRule, ref: float | None
) -> dict:
    """The optimum's JSON record: row ``k`` of ``rows`` (values ``cols``, F (n, 2)), the rule and its bound."""
    bound = r.bound(ref)
    description = DESCRIPTIONS[r.rule].format(bound=bound or 0.0, units=units, margin=r.H1_margin, reference=ref or 0.0)
    out = {
        "id": rows[k]["id"],
        "H1": float(F[k, 0]),
        "H2": float(F[k, 1]),
        "values": cols[0].replace("H1", "").strip("_") or "as run",
        "units": units,
        "rule": r.rule,
        "H1_bound": bound,
        "description": description,
        "pareto_size": len(rows),
        "pareto_row": k,
        "curve_csv": rows[k]["curve_csv"],
        "result_json": rows[k].get("result_json", ""),
        "slot": rows[k].get("slot", ""),
    }
    if cols[0] != "H1":
        out.update(
            {f"{h}_as_run": float(rows[k][h]) for h in ("H1", "H2")},
            **{f"{h}_u": float(rows[k][f"{h}_u"]) for h in ("H1", "H2")},
        )
    return out


def optimum_step(
    optimum: dict, pareto_csv, history_csv, out_json, log=None, reference_csv=None, reference_id: str = "modified-sine"
) -> dict:
    """Read pareto.csv (or a confirmation's confirmed.csv), apply the configured rule, write the optimum as JSON.

    ``reference_csv``, ``reference_id``: the table and row (slot or id) holding the modified sine's H1, which
    ``min_H2_with_H1_margin`` measures against.  That rule never stops the study at its end: without a
    measured reference it takes the knee, and with no point inside the margin the least H1; ``met`` and
    ``note`` in the JSON (and the log) say so.
    """
    rows, units = _read_front(pareto_csv, history_csv)
    cols = value_columns(rows)
    F = np.array([[float(r[cols[0]]), float(r[cols[1]])] for r in rows])
    r = check_optimum_config(optimum)
    ref = reference_H1(reference_csv, reference_id) if r.needs_reference and reference_csv else None
    k, met, note = _choose(F, r, ref, units, reference_csv)
    out = _optimum_record(rows, F, k, cols, units, r, ref)
    if r.needs_reference:
        out.update(H1_margin=r.H1_margin, reference_H1=ref, met=met, note=note)
    Path(out_json).write_text(json.dumps(out, indent=2) + "\n")
    if log is not None:
        Path(log).write_text(
            f"optimum ({r.rule}): {out['id']}  H1 {out['H1']:.6g} {units}  H2 {out['H2']:.6g} {units}"
            + (f"\n{note}" if note else "")
            + "\n"
        )
    return out
