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
``min_H2_vs_best_standard``
    Against the best standard curve: the standard curve of least H2 on the
    loop mesh among those with H1 no higher than the modified sine's there
    (the modified sine itself when no other is lower in H2).  The least H2 among points
    whose H1 is at most that curve's, measured the same way as the points;
    among them, the ones that also keep the ``optimum.H1_margin`` below the
    modified sine's H1 when the least H2 of those is ``optimum.H2_margin``
    (default 0.30) below the best standard curve's H2, or when no point within
    its H1 is.  So the H1 margin is kept where it costs no clear win in H2.
    When no point is within the best standard curve's H1, the least H1 is
    taken and the optimum says so; without a measured best standard curve the
    margin rule is applied.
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
    "STANDARD_RULE",
    "BestStandard",
    "OptimumError",
    "OptimumRule",
    "check_optimum_config",
    "choose_optimum",
    "knee_index",
    "reference_H1",
    "reference_values",
    "standard_stages",
    "optimum_step",
]

RULES = ("knee", "min_H2_with_H1_margin", "min_H2_vs_best_standard", "min_H2_with_H1_bound", "min_H1", "min_H2")
MARGIN_RULE = "min_H2_with_H1_margin"
STANDARD_RULE = "min_H2_vs_best_standard"
DEFAULT_H1_MARGIN = 0.25
DEFAULT_H2_MARGIN = 0.30


class OptimumError(ValueError):
    """The optimum cannot be chosen as configured; the message names the config field."""


class OptimumRule(NamedTuple):
    """A checked ``optimum`` section: the rule and its bound (evaluator's units) or margins (fractions);
    ``H2_margin``: of ``min_H2_vs_best_standard`` only (the H2 win below the best standard curve's that the H1
    margin must leave)."""

    rule: str = "knee"
    H1_bound: float | None = None
    H1_margin: float = DEFAULT_H1_MARGIN
    H2_margin: float = DEFAULT_H2_MARGIN

    def as_dict(self) -> dict:
        """The ``optimum`` section of this rule (``check_optimum_config`` gives the rule back)."""
        return {
            "rule": self.rule,
            "H1_margin": self.H1_margin,
            **({} if self.H1_bound is None else {"H1_bound": self.H1_bound}),
            **({"H2_margin": self.H2_margin} if self.rule == STANDARD_RULE else {}),
        }

    @property
    def needs_reference(self) -> bool:
        """Whether the rule measures H1 against the modified sine's."""
        return self.rule in (MARGIN_RULE, STANDARD_RULE)

    @property
    def needs_best_standard(self) -> bool:
        """Whether the rule measures H1 against the best standard curve's (which a confirmation then runs)."""
        return self.rule == STANDARD_RULE

    @property
    def screening_rule(self) -> OptimumRule:
        """The rule as the loop's screening sees it: the best-standard rule screens as the margin rule (focus
        picks within the margin), so the loop does not depend on which of the two chooses the optimum."""
        return OptimumRule(MARGIN_RULE, None, self.H1_margin) if self.needs_best_standard else self

    def h2_bar(self, standard_H2: float | None) -> float:
        """The largest H2 that counts as a clear win over the best standard curve's ``standard_H2``:
        (1 - ``H2_margin``) x it (infinite when it is not measured)."""
        if standard_H2 is None or not np.isfinite(standard_H2):
            return np.inf
        return (1.0 - self.H2_margin) * float(standard_H2)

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
    h2_margin = optimum.get("H2_margin", DEFAULT_H2_MARGIN)
    if isinstance(h2_margin, bool) or not isinstance(h2_margin, (int, float)) or not 0 <= h2_margin < 1:
        raise OptimumError(f"config field 'optimum.H2_margin': got {h2_margin!r}, allowed: a fraction in [0, 1)")
    return OptimumRule(rule, None if bound is None else float(bound), float(margin), float(h2_margin))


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


def standard_stages(margin_bound: float | None, standard_H1: float | None) -> list[tuple[str, float]]:
    """The bounds ``min_H2_vs_best_standard`` weighs, as (name, largest H1 admitted): the best standard
    curve's H1 with the modified sine's margin (``H1_margin``: the lesser of the two bounds), then the best
    standard curve's H1 alone; none without ``standard_H1``."""
    if standard_H1 is None:
        return []
    both = [] if margin_bound is None else [("H1_margin", min(margin_bound, standard_H1))]
    return [*both, ("best_standard", standard_H1)]


def _least_H2_within(
    F: np.ndarray, idx: np.ndarray, stages: list[tuple[str, float]], h2_bar: float = np.inf
) -> tuple[int, str] | None:
    """Row of F of the least H2 among ``idx`` within the first of ``stages`` whose pick has H2 <= ``h2_bar``,
    else (no stage's pick reaches it) within the first stage any row meets; and the stage's name.  None if
    no row meets any stage."""
    picks = [(_least(F, idx[F[idx, 0] <= bound], 1), name) for name, bound in stages if (F[idx, 0] <= bound).any()]
    return next((p for p in picks if F[p[0], 1] <= h2_bar), picks[0] if picks else None)


def choose_optimum(
    F,
    rule: str = "knee",
    H1_bound: float | None = None,
    *,
    H1_margin: float = DEFAULT_H1_MARGIN,
    reference_H1: float | None = None,
    standard_H1: float | None = None,
    standard_H2: float | None = None,
    H2_margin: float = DEFAULT_H2_MARGIN,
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
        For ``min_H2_with_H1_margin`` and ``min_H2_vs_best_standard``: the fraction by which H1 must be below
        ``reference_H1``, the modified sine's H1 in the units of F.
    standard_H1, standard_H2 : float, optional
        For ``min_H2_vs_best_standard``: the best standard curve's H1 and H2 in the units of F (without
        ``standard_H2`` the H1 margin is kept wherever a point has it).
    H2_margin : float
        For ``min_H2_vs_best_standard``: the fraction below ``standard_H2`` the H1 margin's pick must reach.

    Returns
    -------
    int
        Row of F.  Raises OptimumError (naming the config field) when the rule
        cannot be applied.
    """
    F = np.asarray(F, float).reshape(-1, 2)
    r = check_optimum_config({"rule": rule, "H1_bound": H1_bound, "H1_margin": H1_margin, "H2_margin": H2_margin})
    if r.rule == "knee":
        return knee_index(F)
    idx = _candidates(F)
    if idx.size == 0:
        raise OptimumError("no finite point on the Pareto set to choose from")
    if r.rule == "min_H1":
        return _least(F, idx, 0)
    if r.rule == "min_H2":
        return _least(F, idx, 1)
    if r.rule == STANDARD_RULE:
        return _pick_vs_standard(F, idx, r.bound(reference_H1), standard_H1, r.h2_bar(standard_H2))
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


def _pick_vs_standard(F: np.ndarray, idx: np.ndarray, margin_bound: float | None, standard_H1, h2_bar: float) -> int:
    """``min_H2_vs_best_standard`` on the finite, non-dominated rows ``idx`` of F (``h2_bar``: the H2 the H1
    margin's pick must reach), or OptimumError."""
    if standard_H1 is None or not np.isfinite(standard_H1):
        raise OptimumError(f"optimum.rule = {STANDARD_RULE} needs the best standard curve's H1, got {standard_H1!r}")
    picked = _least_H2_within(F, idx, standard_stages(margin_bound, float(standard_H1)), h2_bar)
    if picked is None:
        raise OptimumError(
            f"optimum.rule = {STANDARD_RULE}: the best standard curve's H1 {standard_H1:.6g} is below every H1 "
            f"of the Pareto set (least H1 = {F[idx, 0].min():.6g})"
        )
    return picked[0]


def value_columns(rows: list[dict]) -> tuple[str, str]:
    """The columns the rule reads: a confirmation's zero-step values when every row has them
    (``confirm.step_ratio`` > 1), else H1, H2."""
    extrapolated = ("H1_extrapolated", "H2_extrapolated")
    return extrapolated if rows and all(r.get(extrapolated[0]) for r in rows) else ("H1", "H2")


def _number(text) -> float:
    """A table cell as a float (NaN when empty)."""
    return float(text) if text not in (None, "") else float("nan")


def reference_values(table_csv, ident: str) -> tuple[float, float] | None:
    """H1, H2 of the row ``ident`` (its ``slot`` or ``id``) of a verdicts or confirmed table (its zero-step
    values when it has them); None if absent, not ok or without a finite H1."""
    with open(table_csv, newline="") as fh:
        for row in csv.DictReader(fh):
            if ident in (row.get("slot"), row.get("id")):
                suffix = "_extrapolated" if row.get("H1_extrapolated") else ""
                h1, h2 = _number(row.get(f"H1{suffix}")), _number(row.get(f"H2{suffix}"))
                return (h1, h2) if row.get("status", "ok") in ("ok", "reached_top") and np.isfinite(h1) else None
    return None


def reference_H1(table_csv, ident: str) -> float | None:
    """H1 of the row ``ident`` of a verdicts or confirmed table (``reference_values``); None if absent or not ok."""
    values = reference_values(table_csv, ident)
    return None if values is None else values[0]


class BestStandard(NamedTuple):
    """The best standard curve of ``min_H2_vs_best_standard``: its ``name``, generation 0's ``id`` of it and
    its H1, H2 there (loop mesh, evaluator's units), and the table and row (slot or id) that hold the
    values the rule reads (a confirmation's confirmed.csv, else generation 0's verdicts.csv)."""

    name: str
    id: str
    loop_H1: float
    loop_H2: float
    table_csv: str
    row: str


DESCRIPTIONS = {
    "knee": "knee of the front: farthest point from the line joining its extremes, objectives normalised to [0, 1]",
    MARGIN_RULE: "least H2 among the Pareto points with H1 at least {margin:.0%} below the modified sine's "
    "({reference:.6g} {units}): H1 <= {bound:.6g} {units}",
    "min_H2_with_H1_bound": "least H2 among the Pareto points with H1 <= {bound:g} {units}",
    "min_H1": "least H1 on the Pareto set",
    "min_H2": "least H2 on the Pareto set",
}
STANDARD_DESCRIPTION = (
    "least H2 among the Pareto points with H1 at most the best standard curve's ({name}: {standard:.6g} {units})"
)
STANDARD_MARGIN = (
    ", and among those, where the least H2 of them is at least {h2_margin:.0%} below the best standard curve's "
    "(H2 <= {bar:.6g} {units}) or no point is, H1 at least {margin:.0%} below the modified sine's "
    "({reference:.6g} {units}): H1 <= {bound:.6g} {units}"
)


def _read_front(pareto_csv, history_csv) -> tuple[list[dict], str]:
    """The rows of pareto.csv (or confirmed.csv) that have a curve, and the evaluator's units (history.csv)."""
    with open(pareto_csv, newline="") as fh:
        rows = [r for r in csv.DictReader(fh) if r["curve_csv"]]  # a confirmation's reference rows have none
    with open(history_csv, newline="") as fh:
        units = list(csv.DictReader(fh))[-1]["units"]
    if not rows:
        raise OptimumError(f"{pareto_csv}: the Pareto set is empty (no feasible curve); no optimum to report")
    return rows, units


class Choice(NamedTuple):
    """A rule's pick: the row, whether the rule's margin held (None for rules without one), the note of the
    fallback it took (empty if none) and the H1 bound it was made under (None for rules without one)."""

    row: int
    met: bool | None = None
    note: str = ""
    bound: float | None = None


def _choose(F: np.ndarray, r: OptimumRule, ref: float | None, units: str, reference_csv) -> Choice:
    """The pick of F (n, 2) under rule ``r``; the margin rule falls back to the knee without a measured
    ``ref``, else to the least H1."""
    if not r.needs_reference:
        return Choice(choose_optimum(F, r.rule, r.H1_bound), bound=r.bound())
    bound = r.bound(ref)
    try:
        return Choice(choose_optimum(F, MARGIN_RULE, H1_margin=r.H1_margin, reference_H1=ref), True, "", bound)
    except OptimumError:
        k = knee_index(F) if bound is None else choose_optimum(F, "min_H1")
        where = f"in {reference_csv}" if reference_csv else "(this study does not evaluate it)"
        note = (
            f"no measured H1 of the modified sine {where}: the knee is taken"
            if bound is None
            else f"no Pareto point has H1 <= {bound:.6g} {units} ({1 - r.H1_margin:.2f} x the modified sine's "
            f"{ref:.6g}): the least H1 ({F[k, 0]:.6g}) is taken"
        )
        return Choice(k, False, note, bound)


def _choose_vs_standard(
    F: np.ndarray,
    r: OptimumRule,
    ref: float | None,
    units: str,
    standard: tuple[str, float, float] | None,
    reference_csv,
) -> Choice:
    """The pick of F (n, 2) under ``min_H2_vs_best_standard``; ``standard``: the best standard curve's name, H1
    and H2 (None if not measured: the margin rule is taken, with the modified sine of ``reference_csv``).  Falls
    back to the least H1 when no point is within the best standard curve's H1; the note says which bound held."""
    if standard is None:
        choice = _choose(F, OptimumRule(MARGIN_RULE, None, r.H1_margin), ref, units, reference_csv)
        return choice._replace(
            note="no measured best standard curve: the modified sine's margin alone"
            + (f"; {choice.note}" if choice.note else "")
        )
    name, standard_H1, standard_H2 = standard
    margin_bound = r.bound(ref)
    bar = r.h2_bar(standard_H2)
    idx, stages = _candidates(F), standard_stages(margin_bound, standard_H1)
    picked = _least_H2_within(F, idx, stages, bar)
    if picked is None:
        k = choose_optimum(F, "min_H1")
        note = (
            f"no Pareto point has H1 <= {standard_H1:.6g} {units} (the best standard curve {name}'s): "
            f"the least H1 ({F[k, 0]:.6g}) is taken"
        )
        return Choice(k, False, note, standard_H1)
    k, stage = picked
    if stage == "H1_margin":
        return Choice(k, True, "", min(margin_bound, standard_H1))
    margin_pick = _least_H2_within(F, idx, stages[:1])
    if margin_bound is None:
        why = "no measured H1 of the modified sine, so no margin"
    elif margin_pick is None or margin_pick[1] != "H1_margin":
        why = (
            f"none of them keeps the modified sine's margin (H1 <= {margin_bound:.6g} {units}, "
            f"{1 - r.H1_margin:.2f} x its {ref:.6g})"
        )
    else:
        why = (
            f"the least H2 that keeps the modified sine's margin (H1 <= {margin_bound:.6g} {units}), "
            f"{F[margin_pick[0], 1]:.6g} {units}, is not {r.H2_margin:.0%} below {name}'s {standard_H2:.6g} "
            f"(H2 <= {bar:.6g} {units})"
        )
    return Choice(
        k, False, f"the least H2 with H1 <= {standard_H1:.6g} {units} ({name}'s) is taken: {why}", standard_H1
    )


def _description(r: OptimumRule, bound: float | None, units: str, ref: float | None, standard=None) -> str:
    """The rule in plain words, with its values; ``standard``: the best standard curve's name, H1 and H2 (None
    if not measured: the best-standard rule is then the margin rule)."""
    if r.needs_best_standard and standard is not None:
        name, standard_H1, standard_H2 = standard
        against = STANDARD_DESCRIPTION.format(name=name, standard=standard_H1, units=units)
        margin_bound = r.bound(ref)
        if margin_bound is None:
            return f"{against} (no measured H1 of the modified sine, so no margin)"
        return against + STANDARD_MARGIN.format(
            margin=r.H1_margin,
            reference=ref,
            bound=margin_bound,
            units=units,
            h2_margin=r.H2_margin,
            bar=r.h2_bar(standard_H2),
        )
    rule = MARGIN_RULE if r.needs_best_standard else r.rule
    return DESCRIPTIONS[rule].format(bound=bound or 0.0, units=units, margin=r.H1_margin, reference=ref or 0.0)


def _optimum_record(
    rows: list[dict], F: np.ndarray, cols: tuple[str, str], units: str, rule: str, choice: Choice, description: str
) -> dict:
    """The optimum's JSON record: row ``choice.row`` of ``rows`` (values ``cols``, F (n, 2)), the rule and
    its bound."""
    k = choice.row
    out = {
        "id": rows[k]["id"],
        "H1": float(F[k, 0]),
        "H2": float(F[k, 1]),
        "values": cols[0].replace("H1", "").strip("_") or "as run",
        "units": units,
        "rule": rule,
        "H1_bound": choice.bound,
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


def _standard_record(best: BestStandard | None, values: tuple[float, float] | None, r: OptimumRule, ref) -> dict:
    """What ``optimum.json`` says of the best standard curve (``best``, the ``values`` the rule read), the
    two H1 bounds of ``min_H2_vs_best_standard`` and the H2 the margin's pick must reach (``bounds.H2_margin``)."""
    entry = None
    if best is not None:
        H1, H2 = (float(v) if np.isfinite(v) else None for v in values) if values is not None else (None, None)
        entry = {"name": best.name, "id": best.id, "row": best.row, "H1": H1, "H2": H2}
        entry.update(loop_H1=best.loop_H1, loop_H2=best.loop_H2)
    bar = r.h2_bar(None if values is None else values[1])
    bounds = {
        "H1_margin": r.bound(ref),
        "best_standard": None if values is None else values[0],
        "H2_margin": float(bar) if np.isfinite(bar) else None,
    }
    return {"best_standard": entry, "bounds": bounds, "H2_margin": r.H2_margin}


def optimum_step(
    optimum: dict,
    pareto_csv,
    history_csv,
    out_json,
    log=None,
    reference_csv=None,
    reference_id: str = "modified-sine",
    best_standard: BestStandard | None = None,
) -> dict:
    """Read pareto.csv (or a confirmation's confirmed.csv), apply the configured rule, write the optimum as JSON.

    ``reference_csv``, ``reference_id``: the table and row (slot or id) holding the modified sine's H1, which
    ``min_H2_with_H1_margin`` and ``min_H2_vs_best_standard`` measure against; ``best_standard``: the best
    standard curve and where its values are (``min_H2_vs_best_standard``).  These rules never stop the study
    at its end: without a measured reference they take a fallback (the knee, the least H1, the margin rule
    alone); ``met`` and ``note`` in the JSON (and the log) say so.
    """
    rows, units = _read_front(pareto_csv, history_csv)
    cols = value_columns(rows)
    F = np.array([[float(r[cols[0]]), float(r[cols[1]])] for r in rows])
    r = check_optimum_config(optimum)
    ref = reference_H1(reference_csv, reference_id) if r.needs_reference and reference_csv else None
    values = reference_values(best_standard.table_csv, best_standard.row) if best_standard else None
    standard = (best_standard.name, *values) if r.needs_best_standard and values is not None else None
    if r.needs_best_standard:
        choice = _choose_vs_standard(F, r, ref, units, standard, reference_csv)
    else:
        choice = _choose(F, r, ref, units, reference_csv)
    out = _optimum_record(rows, F, cols, units, r.rule, choice, _description(r, choice.bound, units, ref, standard))
    if r.needs_reference:
        out.update(H1_margin=r.H1_margin, reference_H1=ref, met=choice.met, note=choice.note)
    if r.needs_best_standard:
        out.update(_standard_record(best_standard, values, r, ref))
        out["within_best_standard"] = standard is not None and out["H1"] <= standard[1]
    Path(out_json).write_text(json.dumps(out, indent=2) + "\n")
    if log is not None:
        Path(log).write_text(
            f"optimum ({r.rule}): {out['id']}  H1 {out['H1']:.6g} {units}  H2 {out['H2']:.6g} {units}"
            + (f"\n{choice.note}" if choice.note else "")
            + "\n"
        )
    return out
