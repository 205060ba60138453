"""An operating envelope: one curve for several index times and fills, judged by its worst case.

The config's ``envelope`` section lists index-time factors ``t_f_scale`` (the move takes
``t_f_scale`` x t_f; the dwell t_c - t_f and the delay t_r - t_f of the residual window
are kept, as in ``speedup.shifted_motion``), bottles ``bottles`` (CFD studies only: formats
that share the curve, by name, each given as ``cfd.geometry`` is) and rest levels
``rest_level`` (m, CFD studies only: the liquid's depth; with ``bottles``, in each of them).
The operating points are every combination of the three.  A curve's objectives are the worst case over the points,
H1 = max_p H1_p and H2 = max_p H2_p (``aggregate: worst``: a line that runs at every point must spill at
none), or the worst ratio to a reference curve run at the same points, H1 = max_p H1_p / H1_ref,p and
H2 = max_p H2_p / H2_ref,p (``aggregate: worst_ratio``, ``reference``: a standard curve, by default the
modified sine: a curve that beats what the line runs today at every point has both below 1).

The drive limits (``drive``) are the drive's, given in the curve's units at the design
t_f; on the wheel a peak scales as 1 / t_f² (A), 1 / t_f³ (J, A·V), so they bind hardest
at the fastest point, and the study holds the curve to ``drive_at_fastest``: the limits
times s², s³, s³ for the smallest factor s.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, replace

from ..evaluators.base import BOUNDED, MEASURED, PointResult, Result, RunInfo, Status
from ..optimize.drive import DriveLimits
from .speedup import shifted_motion

__all__ = [
    "OperatingPoint",
    "operating_points",
    "point_feature_settings",
    "AGGREGATES",
    "Reference",
    "worst_case",
    "as_ratio",
    "WorstCaseEvaluator",
    "drive_at_fastest",
]


@dataclass(frozen=True)
class OperatingPoint:
    """One point of the envelope: index time ``t_f_scale`` x the design t_f, bottle (the name of one of the
    envelope's ``bottles``; None: the study's ``cfd.geometry``), rest level (m; None: the bottle's)."""

    t_f_scale: float = 1.0
    rest_level: float | None = None
    bottle: str | None = None

    @property
    def label(self) -> str:
        """A short name, e.g. ``tf0.9-h0.02`` or ``tf1.1-narrow`` (``tf1`` for the design point)."""
        return (
            f"tf{self.t_f_scale:g}"
            + ("" if self.bottle is None else f"-{self.bottle}")
            + ("" if self.rest_level is None else f"-h{self.rest_level:g}")
        )

    def as_dict(self) -> dict:
        """Plain data (``OperatingPoint(**d)`` gives it back); ``bottle`` only when the point names one."""
        return {
            "t_f_scale": self.t_f_scale,
            "rest_level": self.rest_level,
            **({} if self.bottle is None else {"bottle": self.bottle}),
        }


def operating_points(envelope: dict | None) -> list[OperatingPoint]:
    """Every combination of the section's ``t_f_scale`` list, ``bottles`` names and ``rest_level`` list
    (the design point alone for an empty section), in the order t_f_scale-major, then bottles."""
    envelope = envelope or {}
    scales = envelope.get("t_f_scale") or [1.0]
    bottles = list(envelope.get("bottles") or {}) or [None]
    levels = envelope.get("rest_level") or [None]
    return [
        OperatingPoint(float(s), None if h is None else float(h), b)
        for s, b, h in itertools.product(scales, bottles, levels)
    ]


def point_feature_settings(fs, point: OperatingPoint, bottle):
    """The learning model's ``FeatureSettings`` at one point: its motion and t_r, its liquid depth and the
    radius there of its bottle (``bottle``: the point's ``foam.geometry.BottleGeometry``)."""
    motion, t_r = shifted_motion(fs.motion, fs.t_r, point.t_f_scale * fs.motion.t_f)
    depth = bottle.rest_level if point.rest_level is None else point.rest_level
    return replace(fs, motion=motion, t_r=t_r, depth=depth, radius=float(bottle.radius(depth)))


AGGREGATES = ("worst", "worst_ratio")
"""The config's ``envelope.aggregate`` values: the worst case of H1, H2, or of their ratios to a reference."""

Reference = dict[str, tuple[float, float]]
"""The reference curve's (H1, H2) at each operating point, by the point's label (the evaluator's units)."""


def worst_case(points: list[OperatingPoint], results: list[Result], reference: Reference | None = None) -> Result:
    """One curve's result over the envelope from its ``results`` at ``points`` (same order).

    All ``ok``: H1, H2 the maxima over the points.  A point ``stopped`` (its values lower bounds)
    or ``reached_top`` (H1 a lower bound): that status, the maxima then lower bounds of the worst
    case.  Any other status at a point (diverged, failed, ...) is the curve's: its worst case is
    unknown.  ``info.points``: each point with its status, H1 and H2; ``info.worst_point``:
    the points deciding H1 and H2.

    With a ``reference`` (the reference curve's values at every point, all measured): H1, H2 are the
    maxima of the ratios H1_p / H1_ref,p and H2_p / H2_ref,p (units ``ratio``; the statuses mean the
    same, a lower bound staying one), ``info.points`` carry the ratios too and ``info.aggregates`` both
    aggregates, the absolute worst case beside the worst ratio."""
    info = _envelope_info(points, results, reference)
    if reference is None:
        return _worst(points, results, info)
    absolute = _worst(points, results, RunInfo())
    ratios = [_ratio_result(r, reference[p.label]) for p, r in zip(points, results)]
    out = _worst(points, ratios, info)
    info.aggregates = {
        "worst": {**_aggregate(absolute), "units": absolute.units},
        "worst_ratio": _aggregate(out),
    }
    return out


def as_ratio(result: Result, reference: Reference) -> Result:
    """An envelope's absolute ``result`` (its ``info.points`` as ``worst_case`` gave them) made its worst
    ratio to ``reference``, each point's record given its ratios; a result without points (rejected or
    failed before any point) as it is."""
    if result.info.points is None:
        return result
    run = [q for q in result.info.points if q.status != "not run"]
    out = worst_case(
        [OperatingPoint(q.t_f_scale, q.rest_level, q.bottle) for q in run],
        [Result(q.status, _nan_if_none(q.H1), _nan_if_none(q.H2), result.units) for q in run],
        reference,
    )
    ratios = {id(q): r for q, r in zip(run, out.info.points)}
    points = [
        replace(q, H1_ratio=ratios[id(q)].H1_ratio, H2_ratio=ratios[id(q)].H2_ratio) if id(q) in ratios else q
        for q in result.info.points
    ]
    info = replace(result.info, points=points, worst_point=out.info.worst_point, aggregates=out.info.aggregates)
    skipped = len(run) < len(points) and out.status == Status.OK  # a curve left unfinished stays a lower bound
    return Result(
        Status.STOPPED if skipped else out.status, out.H1, out.H2, out.units, message=result.message, info=info
    )


def _nan_if_none(x: float | None) -> float:
    return math.nan if x is None else x


def _ratio_result(r: Result, ref: tuple[float, float]) -> Result:
    """Point result ``r`` with H1, H2 divided by the reference's ``ref`` there (units ``ratio``)."""
    return Result(r.status, r.H1 / ref[0], r.H2 / ref[1], "ratio", message=r.message, info=r.info)


def _aggregate(r: Result) -> dict:
    """An aggregate's H1, H2 (None when unknown) and the points deciding them."""
    return {"H1": _num(r.H1), "H2": _num(r.H2), "worst_point": r.info.worst_point}


def _worst(points: list[OperatingPoint], results: list[Result], info: RunInfo) -> Result:
    """The worst case of ``results`` at ``points`` (``worst_case``), recorded in ``info``."""
    units = results[0].units if results else ""
    unknown = [(p, r) for p, r in zip(points, results) if r.status not in MEASURED + BOUNDED]
    if unknown:
        p, r = unknown[0]
        return Result(r.status, math.nan, math.nan, units, message=f"at {p.label}: {r.message}".strip(), info=info)
    H1 = max(r.H1 for r in results)
    H2 = max(r.H2 for r in results)
    info.worst_point = {
        "H1": points[[r.H1 for r in results].index(H1)].label,
        "H2": points[[r.H2 for r in results].index(H2)].label,
    }
    status = next((s for s in (Status.STOPPED, Status.REACHED_TOP) if any(r.status == s for r in results)), Status.OK)
    message = "; ".join(f"{p.label}: {r.message}" for p, r in zip(points, results) if r.message)
    return Result(status, H1, H2, units, message=message, info=info)


def _envelope_info(points: list[OperatingPoint], results: list[Result], reference: Reference | None) -> RunInfo:
    """The first point's record without what belongs to its run alone (case, time reached, stop, saved
    seconds), with each point's result (and ratio to ``reference``) and the tools' seconds summed over the
    points."""
    first = results[0].info if results else RunInfo()
    return replace(
        first,
        case_dir=None,
        last_time_s=None,
        stopped_at_s=None,
        stopped_by=None,
        saved_s=None,
        steps=_summed([r.info.steps for r in results]),
        cpu_s=_summed([r.info.cpu_s for r in results]),
        points=[
            _point_result(p, r, None if reference is None else reference[p.label]) for p, r in zip(points, results)
        ],
        extra=dict(first.extra),
    )


def _summed(per_point: list[dict | None]) -> dict | None:
    """Seconds per tool summed over the points (the first point's tools), when every point has them; else
    the first point's as they are."""
    if per_point and all(isinstance(tools, dict) for tools in per_point):
        return {tool: sum(tools.get(tool, 0.0) for tools in per_point) for tool in per_point[0]}
    return per_point[0] if per_point else None


def _point_result(p: OperatingPoint, r: Result, ref: tuple[float, float] | None = None) -> PointResult:
    """The record of point ``p``'s result ``r`` (its saved seconds to the ms, when a stop saved any; its
    ratios to the reference's ``ref`` there, when given; whether it came from the store)."""
    return PointResult(
        p.t_f_scale,
        p.rest_level,
        str(r.status),
        _num(r.H1),
        _num(r.H2),
        bottle=p.bottle,
        saved_s=round(r.info.saved_s, 3) if r.info.saved_s else None,
        H1_ratio=None if ref is None else _num(r.H1 / ref[0]),
        H2_ratio=None if ref is None else _num(r.H2 / ref[1]),
        stored=r.info.stored is not None,
    )


class WorstCaseEvaluator:
    """Evaluators of the operating ``points`` (same order) as one batch evaluator: each curve's result is its
    ``worst_case`` over them (against ``reference``, when given: the worst ratio)."""

    def __init__(self, points: list[OperatingPoint], evaluators: list, reference: Reference | None = None):
        if len(points) != len(evaluators):
            raise ValueError(f"{len(points)} points but {len(evaluators)} evaluators")
        self.points, self.evaluators, self.reference = list(points), list(evaluators), reference

    def evaluate(self, curves) -> list[Result]:
        at_point = [e.evaluate(curves) for e in self.evaluators]
        return [worst_case(self.points, [r[k] for r in at_point], self.reference) for k in range(len(curves))]


def _num(x: float) -> float | None:
    return None if x is None or not math.isfinite(x) else float(x)


def drive_at_fastest(drive: DriveLimits, points: list[OperatingPoint]) -> DriveLimits:
    """The limits a curve's dimensionless peaks must keep so that the drive follows it at the fastest point
    (smallest ``t_f_scale`` s): A <= max_abs_A s², J <= max_abs_J s³, A·V <= max_AV s³; unchanged when
    no point is faster than the design t_f."""
    s = min((p.t_f_scale for p in points), default=1.0)
    if s >= 1.0 or not drive.active:
        return drive
    scaled = {"max_abs_A": 2, "max_abs_J": 3, "max_AV": 3}
    return DriveLimits(**{k: v * s ** scaled[k] for k, v in drive.as_dict().items()})
