"""Confirmation: the final Pareto set re-evaluated on a finer CFD mesh (config ``confirm``).

A study's loop may run on a cheap mesh; ``confirm.count`` curves of the final
survivors and the modified sine as the reference are evaluated again on
``confirm.mesh``, and the optimum is then chosen from the confirmed values.
Which survivors depends on ``optimum.rule``:

- ``min_H2_vs_best_standard``: the curves that can win under it (``winning_picks``):
  the front's point of least H2, the rule's own pick on the loop values and every
  survivor that beats the best standard curve in both H1 and H2 on the loop mesh
  (those within the modified sine's H1 margin first), the rest spread along the
  front.  The slot ``standard`` confirms the best standard curve beside the
  modified sine (the best other standard curve when the modified sine is the best:
  it is not run twice).
- ``min_H2_with_H1_margin``: the front's points of least H2 among those within the
  H1 margin on the loop mesh (plus ``H1_SLACK``, since the finer mesh moves H1 a
  little), so the pick is made among several confirmed candidates.
- any other rule: spread along the front, the loop's own optimum among them,
  filled up by rank when the front is smaller.

Slots have fixed ids (``c00`` .., ``modified-sine`` and ``standard``) so the
workflow's DAG stays static.

Files (under ``results/<study>/confirm/``): ``population.npz``/``.csv`` (the
slots' curves, ``parent1`` = the study id), ``eval/<slot>.json`` (results),
``curves/<slot>.csv``, ``verdicts.csv`` and ``confirmed.csv`` (loop and
confirmed H1, H2 side by side; the standard curves' rows have no ``curve_csv``
and are never the optimum).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np

from ..curves.curve import Curve, write_curve_csv
from ..curves.standard import STANDARD_CURVES
from ..evaluators.base import MEASURED
from ..optimize.nsga import constraint_violation, non_dominated
from ..optimize.optimum import BestStandard, OptimumRule, choose_optimum, optimum_step
from .records import float_repr, read_population, read_seeds, read_verdicts, seed_result, write_csv, write_population
from .settings import ConfirmSettings
from .uncertainty import extrapolate

__all__ = [
    "REFERENCE",
    "STANDARD",
    "slot_ids",
    "LoopValues",
    "loop_standards",
    "best_standard_name",
    "standard_slot_curve",
    "best_standard",
    "report_optimum_step",
    "spread_along_front",
    "winning_picks",
    "SelectFiles",
    "select_step",
    "table_step",
]

REFERENCE = "modified-sine"
STANDARD = "standard"
TABLE_I = list(STANDARD_CURVES)


def slot_ids(count: int, standard: bool = False) -> list[str]:
    """Ids of the confirmation runs: ``count`` Pareto slots, the reference curve and, with ``standard``
    (``optimum.rule = min_H2_vs_best_standard``), the slot of the best standard curve other than it."""
    return [f"c{k:02d}" for k in range(count)] + [REFERENCE] + ([STANDARD] if standard else [])


H1_SLACK = 0.05
"""Fraction beyond the loop's H1 bound still confirmed under the margin rule: from the smoke to the
study mesh H1 moved by -9 % to +2 % on the fronts of the default study's last two runs and by -4.4 %
for the modified sine (two curves 1 % beyond the bound on smoke came 4 % inside it on study)."""


class LoopValues(NamedTuple):
    """A curve's study id and H1, H2 on the loop mesh (evaluator's units)."""

    id: str
    H1: float
    H2: float


def loop_standards(gen0_population_npz, gen0_verdicts_csv) -> dict[str, LoopValues]:
    """Generation 0's standard curves with an ``ok`` run and finite H1, H2: name -> their values, in Table I
    order."""
    pop = read_population(gen0_population_npz)
    results = {r.info.id: r for r in read_verdicts(gen0_verdicts_csv)}
    values = {}
    for ident, name in zip(pop["ids"], pop["parents"][:, 0]):
        r = results.get(str(ident))
        if str(name) in STANDARD_CURVES and r is not None and r.ok and np.isfinite([r.H1, r.H2]).all():
            values[str(name)] = LoopValues(str(ident), float(r.H1), float(r.H2))
    return dict(sorted(values.items(), key=lambda item: TABLE_I.index(item[0])))


def _by_H2_within(values: dict[str, LoopValues], H1_bound: float) -> list[str]:
    """Names of ``values`` with H1 <= ``H1_bound``, by H2, then H1, then Table I order."""
    inside = [n for n, v in values.items() if v.H1 <= H1_bound]
    return sorted(inside, key=lambda n: (values[n].H2, values[n].H1, TABLE_I.index(n)))


def best_standard_name(values: dict[str, LoopValues]) -> str | None:
    """The best standard curve on the loop mesh: the one of least H2 among ``values`` (``loop_standards``)
    with H1 no higher than the modified sine's (ties: H1, then Table I order), the modified sine itself
    when no other is lower in H2; None without a measured modified sine."""
    return _by_H2_within(values, values[REFERENCE].H1)[0] if REFERENCE in values else None


def standard_slot_curve(values: dict[str, LoopValues]) -> str:
    """The curve of the slot ``standard``: the best standard curve other than the modified sine (as
    ``best_standard_name`` without it), so the best standard curve itself unless that is the modified sine,
    which has its own slot.  With no other curve that low in H1, the other of least H2; with no other
    measured, Table I's first but the modified sine."""
    others = {n: v for n, v in values.items() if n != REFERENCE}
    ms_H1 = values[REFERENCE].H1 if REFERENCE in values else np.inf
    order = _by_H2_within(others, ms_H1) or _by_H2_within(others, np.inf)
    return order[0] if order else next(n for n in TABLE_I if n != REFERENCE)


def best_standard(gen0_population_npz, gen0_verdicts_csv, confirmed_csv=None) -> BestStandard | None:
    """The best standard curve (``best_standard_name``) and where the optimum rule reads its values: its slot
    in a confirmation's ``confirmed_csv``, else its row of generation 0's verdicts; None if there is none."""
    values = loop_standards(gen0_population_npz, gen0_verdicts_csv)
    name = best_standard_name(values)
    if name is None:
        return None
    v = values[name]
    table, row = (gen0_verdicts_csv, v.id) if confirmed_csv is None else (confirmed_csv, _slot_of(name))
    return BestStandard(name, v.id, v.H1, v.H2, str(table), row)


def report_optimum_step(
    optimum: dict,
    front_csv,
    history_csv,
    out_json,
    *,
    log=None,
    reference: Sequence[str] = (),
    reference_id: str = REFERENCE,
    standard: Sequence[str] = (),
) -> dict:
    """The report's optimum: ``optimize.optimum.optimum_step`` on the front ``front_csv`` (pareto.csv or a
    confirmation's confirmed.csv), with the modified sine's H1 from the table ``reference`` (none or one
    path), row ``reference_id``, and the best standard curve (``best_standard``) from ``standard``: none,
    or generation 0's population.npz and verdicts.csv and, in a confirmed study, the confirmed.csv that
    holds its confirmed values."""
    best = best_standard(*standard) if standard else None
    ref_csv = next(iter(reference), None)
    return optimum_step(optimum, front_csv, history_csv, out_json, log, ref_csv, reference_id, best)


def _slot_of(name: str) -> str:
    """The confirmation slot of the best standard curve ``name``."""
    return REFERENCE if name == REFERENCE else STANDARD


def spread_along_front(
    F: np.ndarray, G: np.ndarray, rank: np.ndarray, count: int, must: int | None = None, H1_bound: float | None = None
) -> np.ndarray:
    """Rows of survivors F (m, 2) to confirm, shape (min(count, m),).

    Without ``H1_bound``: ``count`` spread evenly by H1 along the feasible front (its two ends and
    ``must`` included), filled up with the next ranks.  With it: the front's ``count`` points of least H2
    among those with H1 <= (1 + H1_SLACK) ``H1_bound``, then the front's points beyond, nearest first,
    then the next ranks.
    """
    front = non_dominated(F, constraint_violation(G) <= 0)
    front = front[np.argsort(F[front, 0], kind="stable")]
    if H1_bound is not None:
        inside = front[F[front, 0] <= (1.0 + H1_SLACK) * H1_bound]
        order = list(inside[np.argsort(F[inside, 1], kind="stable")])
        order += [k for k in front if k not in set(order)]
        order += [k for k in np.lexsort((F[:, 0], rank)) if k not in set(order)]
        return np.array(sorted(order[:count], key=lambda k: F[k, 0]), dtype=int)
    if len(front) > count:
        picks = list(front[np.unique(np.round(np.linspace(0, len(front) - 1, count)).astype(int))])
        if must is not None and must not in picks:
            nearest = min(range(1, len(picks) - 1), key=lambda k: abs(F[picks[k], 0] - F[must, 0]), default=None)
            picks[nearest if nearest is not None else -1] = must
        return np.array(sorted(picks, key=lambda k: F[k, 0]), dtype=int)
    rest = [k for k in np.lexsort((F[:, 0], rank)) if k not in set(front)]
    return np.concatenate([front, np.array(rest[: count - len(front)], dtype=int)]).astype(int)


def winning_picks(
    F: np.ndarray,
    G: np.ndarray,
    rank: np.ndarray,
    count: int,
    *,
    standard: tuple[float, float] | None,
    margin_bound: float | None = None,
    must: int | None = None,
) -> np.ndarray:
    """Rows of survivors F (m, 2) to confirm under ``min_H2_vs_best_standard``, shape (min(count, m),), by H1.

    The curves that can win under that rule, in this order until ``count`` are taken: the feasible front's
    point of least H2; ``must`` (the rule's own pick on the loop values); every feasible survivor that beats
    the best standard curve's loop ``standard`` (H1, H2) in both, those with H1 <= (1 + H1_SLACK)
    ``margin_bound`` (the modified sine's margin) first, then those on the front, each group by H2.  Any
    slot left is filled as ``spread_along_front`` does.
    """
    feasible = constraint_violation(G) <= 0
    front = non_dominated(F, feasible)
    order = [int(front[np.lexsort((front, F[front, 0], F[front, 1]))[0]])] if len(front) else []
    order += [] if must is None else [int(must)]
    if standard is not None:
        beats = np.flatnonzero(feasible & (F[:, 0] < standard[0]) & (F[:, 1] < standard[1]))
        outside = F[beats, 0] > (1.0 + H1_SLACK) * (np.inf if margin_bound is None else margin_bound)
        order += [int(k) for k in beats[np.lexsort((beats, F[beats, 0], F[beats, 1], ~np.isin(beats, front), outside))]]
    order += [int(k) for k in spread_along_front(F, G, rank, count, must)]
    order += [int(k) for k in spread_along_front(F, G, rank, len(F))]
    picks = list(dict.fromkeys(order))[:count]
    return np.array(sorted(picks, key=lambda k: (F[k, 0], k)), dtype=int)


@dataclass(frozen=True)
class SelectFiles:
    """The confirmation's selection reads the last ``survivors`` (npz), the ``seeds`` (npz) and generation
    0's population (npz) and verdicts (CSV), where the modified sine and the other standard curves ran on
    the loop mesh; it writes the slots' curves (``npz``, ``csv``) and one curve CSV each in the folder
    ``curves``."""

    survivors: str | Path
    seeds: str | Path
    gen0_population: str | Path
    gen0_verdicts: str | Path
    npz: str | Path
    csv: str | Path
    curves: str | Path


def _loop_pick(F: np.ndarray, front: np.ndarray, rule: OptimumRule, ms_H1, standard) -> int | None:
    """Row of F the optimum ``rule`` picks on the loop's front (``standard``: the best standard curve's loop
    (H1, H2), or None); None if it cannot pick."""
    if not len(front):
        return None
    H1, H2 = (None, None) if standard is None else standard
    try:
        k = choose_optimum(
            F[front],
            rule.rule,
            rule.H1_bound,
            H1_margin=rule.H1_margin,
            reference_H1=ms_H1,
            standard_H1=H1,
            standard_H2=H2,
            H2_margin=rule.H2_margin,
        )
    except ValueError:
        return None
    return int(front[k])


def _pareto_rows(F, G, rank, count: int, rule: OptimumRule, ms_H1, standards: dict) -> np.ndarray:
    """Rows of the survivors F (m, 2) (constraints G, ranks) for the ``count`` Pareto slots under ``rule``:
    ``winning_picks`` against the best standard curve of ``standards`` (``loop_standards``) for
    ``min_H2_vs_best_standard``, else ``spread_along_front`` (near the margin for the margin rule)."""
    front = non_dominated(F, constraint_violation(G) <= 0)
    best = best_standard_name(standards) if rule.needs_best_standard else None
    standard = (standards[best].H1, standards[best].H2) if best is not None else None
    must = _loop_pick(F, front, rule, ms_H1, standard)
    if rule.needs_best_standard:
        return winning_picks(F, G, rank, count, standard=standard, margin_bound=rule.bound(ms_H1), must=must)
    return spread_along_front(F, G, rank, count, must, rule.bound(ms_H1) if rule.needs_reference else None)


def select_step(confirm: ConfirmSettings, optimum: OptimumRule, files: SelectFiles, log=None):
    """Write the confirmation slots: ``confirm.count`` curves of the front where the ``optimum`` rule can
    choose (``_pareto_rows``), the modified sine and, for ``min_H2_vs_best_standard`` when generation 0
    holds the modified sine (a population beyond its Table I place, as ``StudySettings.confirms_best_standard``
    says), the standard curve of the slot ``standard`` (``standard_slot_curve``), with the study ids and
    their loop values."""
    surv = read_population(files.survivors)
    F, G, rank = surv["F"], surv["G"].copy(), surv["rank"]
    stopped = surv.get("stopped", np.zeros(len(F), bool))
    # A stopped run's F is a lower bound: never on the front, and behind every measured curve
    # when the front is filled up by rank.
    G[stopped, 2] = np.maximum(G[stopped, 2], 1.0)
    rank = rank + stopped * (int(rank.max(initial=0)) + 1)
    ms_id, ms_loop = seed_result(files.gen0_population, files.gen0_verdicts, REFERENCE)
    ms_H1 = ms_loop.H1 if ms_loop is not None and ms_loop.ok else None
    standards = loop_standards(files.gen0_population, files.gen0_verdicts)
    rows = _pareto_rows(F, G, rank, confirm.count, optimum, ms_H1, standards)
    standard = optimum.needs_best_standard and ms_id is not None
    references = [REFERENCE] + ([standard_slot_curve(standards)] if standard else [])
    names, seeds = read_seeds(files.seeds)
    ids = slot_ids(confirm.count)[: len(rows)] + [REFERENCE, STANDARD][: len(references)]
    samples = np.concatenate([surv["samples"][rows], seeds[[list(names).index(n) for n in references]]])
    sources = [str(surv["ids"][k]) for k in rows] + [ms_id or REFERENCE]
    sources += [standards[n].id if n in standards else n for n in references[1:]]
    ms_F = [[ms_loop.H1, ms_loop.H2]] if ms_loop is not None and ms_loop.ok else [[np.nan, np.nan]]
    other_F = [[standards[n].H1, standards[n].H2] if n in standards else [np.nan, np.nan] for n in references[1:]]
    loop_F = np.vstack([F[rows], ms_F, *([other_F] if other_F else [])])
    write_population(files.npz, files.csv, ids, samples, [(s, "") for s in sources], [0] * len(ids), loop_F=loop_F)
    Path(files.curves).mkdir(parents=True, exist_ok=True)
    for ident, x in zip(ids, samples):
        write_curve_csv(Curve(x, ident), Path(files.curves) / f"{ident}.csv")
    if log is not None:
        front = non_dominated(F, constraint_violation(G) <= 0)
        Path(log).write_text(
            f"confirming {len(rows)} of {len(front)} Pareto curves and {' and '.join(references)} "
            f"on mesh {confirm.mesh}: {', '.join(sources)}\n" + _standard_line(optimum, standards)
        )


def _standard_line(optimum: OptimumRule, standards: dict) -> str:
    """What the selection's log says of the best standard curve (``min_H2_vs_best_standard`` only)."""
    if not optimum.needs_best_standard:
        return ""
    best = best_standard_name(standards)
    if best is None:
        return f"no best standard curve: generation 0 has no measured {REFERENCE}\n"
    v = standards[best]
    return (
        f"best standard curve on the loop mesh: {best} {v.id} (H1 {v.H1:.6g}, H2 {v.H2:.6g}), slot {_slot_of(best)}\n"
    )


TABLE_HEADER = [
    "slot",
    "id",
    "status",
    "loop_H1",
    "loop_H2",
    "H1",
    "H2",
    "units",
    "curve_csv",
    "result_json",
    "H1_refined",
    "H2_refined",
    "H1_extrapolated",
    "H2_extrapolated",
    "H1_u",
    "H2_u",
]
"""``H1``, ``H2``: at the confirmation mesh's own step; with ``confirm.step_ratio`` > 1 also at the refined
step, extrapolated to zero step, and ``*_u``: the GCI of the refined value (``study.uncertainty``)."""


def _step_columns(confirm: ConfirmSettings, shipped, refined) -> list[str]:
    """H1/H2 refined, extrapolated and their GCI for one slot (empty strings where not both measured)."""
    if refined is None or shipped.status not in MEASURED or refined.status not in MEASURED:
        return [""] * 6
    r, p = confirm.step_ratio, confirm.step_order
    e1, e2 = extrapolate(shipped.H1, refined.H1, r, p), extrapolate(shipped.H2, refined.H2, r, p)
    return [float_repr(v) for v in (refined.H1, refined.H2, e1.extrapolated, e2.extrapolated, e1.u, e2.u)]


def table_step(
    confirm: ConfirmSettings, population_npz, verdicts_csv, out_csv, log=None, refined_csv=None
) -> list[dict]:
    """confirmed.csv: per slot the loop's and the confirmation's H1, H2 and, given the runs at the refined
    step (``refined_csv``), the zero-step values and their band (the optimum rule reads those, else H1, H2)."""
    pop = read_population(population_npz)
    results = {r.info.id: r for r in read_verdicts(verdicts_csv)}
    refined = {r.info.id: r for r in read_verdicts(refined_csv)} if refined_csv else {}
    rows = []
    for slot, source, (l1, l2) in zip(pop["ids"], pop["parents"][:, 0], pop["loop_F"]):
        r = results[str(slot)]
        curve_csv = "" if slot in (REFERENCE, STANDARD) else f"confirm/curves/{slot}.csv"
        rows.append(
            [
                str(slot),
                str(source),
                r.status,
                float_repr(l1),
                float_repr(l2),
                float_repr(r.H1),
                float_repr(r.H2),
                r.units,
                curve_csv,
                f"confirm/eval/{slot}.json",
                *_step_columns(confirm, r, refined.get(str(slot)) if refined else None),
            ]
        )
    write_csv(out_csv, TABLE_HEADER, rows)
    if log is not None:
        Path(log).write_text(
            "".join(
                f"{r[0]} {r[1]}: loop {r[3]} / {r[4]}, confirmed {r[5]} / {r[6]} {r[7]} ({r[2]})"
                + (f", refined {r[10]} / {r[11]}, zero step {r[12]} / {r[13]} (GCI {r[14]} / {r[15]})" if r[12] else "")
                + "\n"
                for r in rows
            )
        )
    return [dict(zip(TABLE_HEADER, r)) for r in rows]
