"""An operating envelope: one curve for several index times and fills, judged by its worst case.

The config's ``envelope`` section lists index-time factors ``t_f_scale`` (the move takes
``t_f_scale`` x t_f; the dwell t_c - t_f and the delay t_r - t_f of the residual window
are kept, as in ``speedup.shifted_motion``), bottles ``bottles`` (CFD studies only: formats
that share the curve, by name, each given as ``cfd.geometry`` is) and rest levels
``rest_level`` (m, CFD studies only: the liquid's depth; with ``bottles``, in each of them).
The operating points are every combination of the three.  A curve's objectives are the worst case over the points,
H1 = max_p H1_p and H2 = max_p H2_p (``aggregate: worst``, the only aggregate: a line
that runs at every point must spill at none).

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
    "worst_case",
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


def worst_case(points: list[OperatingPoint], results: list[Result]) -> Result:
    """One curve's result over the envelope from its ``results`` at ``points`` (same order).

    All ``ok``: H1, H2 the maxima over the points.  A point ``stopped`` (its values lower bounds)
    or ``reached_top`` (H1 a lower bound): that status, the maxima then lower bounds of the worst
    case.  Any other status at a point (diverged, failed, ...) is the curve's: its worst case is
    unknown.  ``info.points``: each point with its status, H1 and H2; ``info.worst_point``:
    the points deciding H1 and H2."""
    info = _envelope_info(points, results)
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


def _envelope_info(points: list[OperatingPoint], results: list[Result]) -> RunInfo:
    """The first point's record without what belongs to its run alone (case, time reached, stop, saved
    seconds), with each point's result and the tools' seconds summed over the points."""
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
        points=[_point_result(p, r) for p, r in zip(points, results)],
        extra=dict(first.extra),
    )


def _summed(per_point: list[dict | None]) -> dict | None:
    """Seconds per tool summed over the points (the first point's tools), when every point has them; else
    the first point's as they are."""
    if per_point and all(isinstance(tools, dict) for tools in per_point):
        return {tool: sum(tools.get(tool, 0.0) for tools in per_point) for tool in per_point[0]}
    return per_point[0] if per_point else None


def _point_result(p: OperatingPoint, r: Result) -> PointResult:
    """The record of point ``p``'s result ``r`` (its saved seconds to the ms, when a stop saved any)."""
    return PointResult(
        p.t_f_scale,
        p.rest_level,
        str(r.status),
        _num(r.H1),
        _num(r.H2),
        bottle=p.bottle,
        saved_s=round(r.info.saved_s, 3) if r.info.saved_s else None,
    )


class WorstCaseEvaluator:
    """Evaluators of the operating ``points`` (same order) as one batch evaluator: each curve's result is its
    ``worst_case`` over them."""

    def __init__(self, points: list[OperatingPoint], evaluators: list):
        if len(points) != len(evaluators):
            raise ValueError(f"{len(points)} points but {len(evaluators)} evaluators")
        self.points, self.evaluators = list(points), list(evaluators)

    def evaluate(self, curves) -> list[Result]:
        at_point = [e.evaluate(curves) for e in self.evaluators]
        return [worst_case(self.points, [r[k] for r in at_point]) for k in range(len(curves))]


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
