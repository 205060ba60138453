"""The reference curve of ``envelope: {aggregate: worst_ratio}``: run once at every operating point.

Before the loop the reference (a standard curve, by default the modified sine) runs at each point of the
envelope on the loop mesh, whatever the drive limits (``reference/<name>/<point>.json``), and
``reference.csv`` collects its values; every generation's evaluations divide by them
(``envelope.worst_case``).  A ratio needs the reference measured at every point: a point where it is not
``ok`` (a lower bound, diverged, failed) stops the study at ``reference.csv``, naming the point.

``reference.csv`` (under ``results/<study>/``): one row per point, in the envelope's order: ``point`` (its
label), ``t_f_scale``, ``rest_level``, ``bottle``, ``status``, ``H1``, ``H2`` (the evaluator's ``units``)
and ``message``.
"""

from __future__ import annotations

import csv

from ..curves.curve import Curve
from ..evaluators.base import Result, Status, read_result, write_result
from .envelope import OperatingPoint, Reference
from .evaluation import Evaluation
from .records import float_repr, read_population, read_seeds, write_csv, write_log, write_population

__all__ = [
    "REFERENCE_HEADER",
    "ReferenceError",
    "curve_step",
    "point_step",
    "table_step",
    "read_reference",
    "reference_of",
]

REFERENCE_HEADER = ["point", "t_f_scale", "rest_level", "bottle", "status", "H1", "H2", "units", "message"]


class ReferenceError(ValueError):
    """The reference is not measured at every point: no ratio can be formed there."""


def curve_step(name: str, seeds_npz, out_npz, out_csv) -> None:
    """The reference's curve as a one-curve population (id ``name``), its samples the seed's own."""
    names, samples = read_seeds(seeds_npz)
    k = [str(n) for n in names].index(name)
    write_population(out_npz, out_csv, [name], samples[k : k + 1], [(name, "")], [0])


def point_step(evaluation: Evaluation, curve_npz, out_json) -> None:
    """The reference at one point in one job (the surrogate's path; a CFD run goes through the evaluation
    script): ``evaluation`` is the study's at that point (``Evaluation.at_point``)."""
    pop = read_population(curve_npz)
    curve = Curve(pop["samples"][0], str(pop["ids"][0]))
    write_result(evaluation.new_evaluator().evaluate([curve])[0], out_json)


def table_step(name: str, points: list[OperatingPoint], result_jsons, out_csv, log=None) -> Reference:
    """reference.csv from the reference's result at each point (same order), and its values; ReferenceError,
    the log saying why, when a point is not ``ok``."""
    results = [read_result(p) for p in result_jsons]
    try:
        values = _measured(name, [p.label for p in points], results)
    except ReferenceError as exc:
        write_log(log, str(exc))
        raise
    write_csv(out_csv, REFERENCE_HEADER, (_row(p, r) for p, r in zip(points, results)))
    words = ", ".join(f"{label} {h1:.6g} / {h2:.6g}" for label, (h1, h2) in values.items())
    write_log(log, f"reference {name} at {len(values)} points, H1 / H2 ({results[0].units}): {words}", echo=True)
    return values


def _measured(name: str, labels: list[str], results: list[Result]) -> Reference:
    """The reference's (H1, H2) by point label; ReferenceError naming the points where it is not ``ok``."""
    bad = [
        f"{label}: {r.status}" + (f" ({r.message})" if r.message else "")
        for label, r in zip(labels, results)
        if not r.ok
    ]
    if bad:
        raise ReferenceError(
            f"the reference {name} is not measured at every point (a ratio needs it ok): {'; '.join(bad)}"
        )
    return {label: (float(r.H1), float(r.H2)) for label, r in zip(labels, results)}


def _row(p: OperatingPoint, r: Result) -> list:
    """The reference.csv row of the reference's result ``r`` at ``p``."""
    return [
        p.label,
        float_repr(p.t_f_scale),
        "" if p.rest_level is None else float_repr(p.rest_level),
        p.bottle or "",
        str(r.status),
        float_repr(r.H1),
        float_repr(r.H2),
        r.units,
        r.message,
    ]


def read_reference(path) -> Reference:
    """The values of a reference.csv by point label, in the envelope's order."""
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    results = [Result(r["status"], float(r["H1"]), float(r["H2"]), r["units"], message=r["message"]) for r in rows]
    return _measured(str(path), [r["point"] for r in rows], results)


def reference_of(result_json) -> Reference:
    """The reference's values at every point from its own envelope result (the confirmation's reference slot,
    its ``info.points``); ReferenceError naming the points where it is not ``ok``."""
    r = read_result(result_json)
    points = r.info.points or []
    if not points:
        raise ReferenceError(f"{result_json}: the reference has no point measured ({r.status}: {r.message})")
    nan = float("nan")
    at_points = [
        Result(
            Status.STOPPED if q.status == "not run" else q.status,
            nan if q.H1 is None else q.H1,
            nan if q.H2 is None else q.H2,
            r.units,
        )
        for q in points
    ]
    labels = [OperatingPoint(q.t_f_scale, q.rest_level, q.bottle).label for q in points]
    return _measured(str(result_json), labels, at_points)
