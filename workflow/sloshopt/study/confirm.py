"""Confirmation: the final Pareto set re-evaluated on a finer CFD mesh (config ``confirm``).

A study's loop may run on a cheap mesh; ``confirm.count`` curves of the final
survivors (spread along the front, the loop's own optimum among them, filled up
by rank when the front is smaller) and the modified sine as the reference are
evaluated again on ``confirm.mesh``.  With ``optimum.rule = min_H2_with_H1_margin``
the slots go where that rule can choose: the front's points of least H2 among
those within the H1 margin on the loop mesh (plus ``H1_SLACK``, since the finer
mesh moves H1 a little), so the pick is made among several confirmed
candidates instead of one or two.  The optimum is then chosen from the
confirmed values.  Slots have fixed ids (``c00`` .. and ``modified-sine``) so
the workflow's DAG stays static.

Files (under ``results/<study>/confirm/``): ``population.npz``/``.csv`` (the
slots' curves, ``parent1`` = the study id), ``eval/<slot>.json`` (results),
``curves/<slot>.csv``, ``verdicts.csv`` and ``confirmed.csv`` (loop and
confirmed H1, H2 side by side; the reference row has no ``curve_csv`` and is
never the optimum).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..curves.curve import Curve, write_curve_csv
from ..evaluators.base import MEASURED
from ..optimize.nsga import constraint_violation, non_dominated
from ..optimize.optimum import OptimumRule, choose_optimum
from .records import float_repr, read_population, read_seeds, read_verdicts, seed_result, write_csv, write_population
from .settings import ConfirmSettings
from .uncertainty import extrapolate

__all__ = ["REFERENCE", "slot_ids", "spread_along_front", "SelectFiles", "select_step", "table_step"]

REFERENCE = "modified-sine"


def slot_ids(count: int) -> list[str]:
    """Ids of the confirmation runs: ``count`` Pareto slots and the reference curve."""
    return [f"c{k:02d}" for k in range(count)] + [REFERENCE]


H1_SLACK = 0.05
"""Fraction beyond the loop's H1 bound still confirmed under the margin rule: from the smoke to the
study mesh H1 moved by -9 % to +2 % on the fronts of the default study's last two runs and by -4.4 %
for the modified sine (two curves 1 % beyond the bound on smoke came 4 % inside it on study)."""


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


@dataclass(frozen=True)
class SelectFiles:
    """The confirmation's selection reads the last ``survivors`` (npz), the ``seeds`` (npz) and generation
    0's population (npz) and verdicts (CSV), where the modified sine ran on the loop mesh; it writes the
    slots' curves (``npz``, ``csv``) and one curve CSV each in the folder ``curves``."""

    survivors: str | Path
    seeds: str | Path
    gen0_population: str | Path
    gen0_verdicts: str | Path
    npz: str | Path
    csv: str | Path
    curves: str | Path


def select_step(confirm: ConfirmSettings, optimum: OptimumRule, files: SelectFiles, log=None):
    """Write the confirmation slots: ``confirm.count`` curves spread along the front (the ``optimum``
    rule's pick among them) and the modified sine, with the study ids and their loop values."""
    surv = read_population(files.survivors)
    F, G, rank = surv["F"], surv["G"].copy(), surv["rank"]
    stopped = surv.get("stopped", np.zeros(len(F), bool))
    # A stopped run's F is a lower bound: never on the front, and behind every measured curve
    # when the front is filled up by rank.
    G[stopped, 2] = np.maximum(G[stopped, 2], 1.0)
    rank = rank + stopped * (int(rank.max(initial=0)) + 1)
    feasible = constraint_violation(G) <= 0
    front = non_dominated(F, feasible)
    ms_id, ms_loop = seed_result(files.gen0_population, files.gen0_verdicts, REFERENCE)
    rule = optimum
    ms_H1 = ms_loop.H1 if ms_loop is not None and ms_loop.ok else None
    try:
        must = (
            int(front[choose_optimum(F[front], rule.rule, rule.H1_bound, H1_margin=rule.H1_margin, reference_H1=ms_H1)])
            if len(front)
            else None
        )
    except ValueError:
        must = None
    rows = spread_along_front(F, G, rank, confirm.count, must, rule.bound(ms_H1) if rule.needs_reference else None)
    names, seeds = read_seeds(files.seeds)
    ids = slot_ids(confirm.count)[: len(rows)] + [REFERENCE]
    samples = np.concatenate([surv["samples"][rows], seeds[list(names).index(REFERENCE)][None]])
    sources = [str(surv["ids"][k]) for k in rows] + [ms_id or REFERENCE]
    loop_F = np.vstack(
        [F[rows], [[ms_loop.H1, ms_loop.H2]] if ms_loop is not None and ms_loop.ok else [[np.nan, np.nan]]]
    )
    write_population(files.npz, files.csv, ids, samples, [(s, "") for s in sources], [0] * len(ids), loop_F=loop_F)
    Path(files.curves).mkdir(parents=True, exist_ok=True)
    for ident, x in zip(ids, samples):
        write_curve_csv(Curve(x, ident), Path(files.curves) / f"{ident}.csv")
    if log is not None:
        Path(log).write_text(
            f"confirming {len(rows)} of {len(front)} Pareto curves and {REFERENCE} "
            f"on mesh {confirm.mesh}: {', '.join(sources)}\n"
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
        curve_csv = "" if slot == REFERENCE else f"confirm/curves/{slot}.csv"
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
