"""How much faster the machine may run with a curve: the shortest index time t_f at which the curve's
sloshing is no worse than a reference curve's at the design t_f.

A faster move (t_f' < t_f) keeps the dwell t_c - t_f and the delay t_r - t_f of the
residual window, so the cycle becomes t_c' = t_f' + (t_c - t_f) and the throughput grows
by t_c / t_c' - 1.  "No worse" is H1 <= the reference's H1 and H2 <= its H2, both at the
design point.

The search is a bracketing one: from the design t_f it steps down by a factor ``step``
while the curve still meets the reference (up if it does not at the design t_f), and
bisects the bracket of the first change until it is at most ``rel_tol`` of t_f wide.  Its
answer is the shortest index time of the interval, reached from the design point, in which
the curve meets the reference at every probe; sloshing need not be monotone in t_f
(a resonance can make a shorter move calmer), so a faster t_f beyond a failing probe is
not looked for, and a failing stretch narrower than one step may be stepped over.  A probe
whose run failed or timed out (``NOT_AN_ANSWER``) ends the search as ``failed``.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass, field, replace

from ..curves.curve import Curve
from ..evaluators.base import Result, Status
from ..physics.motion import MotionParams

__all__ = ["Probe", "Speedup", "SpeedupSearch", "shifted_motion", "find_speedup"]

logger = logging.getLogger(__name__)

NOT_AN_ANSWER = (Status.FAILED, Status.TIMEOUT)
"""Probe statuses that end the search as ``failed``: the run says nothing of the sloshing (a
diverged run or liquid at the mouth counts as not meeting the reference: it sloshes too hard)."""

Evaluate = Callable[[Curve, MotionParams, float], Result]
"""(curve, motion, t_r) -> Result: one evaluation at one operating point."""


@dataclass(frozen=True)
class Probe:
    """One evaluation of the search: index time t_f (s), H1, H2 (evaluator units), status, whether it meets."""

    t_f: float
    H1: float
    H2: float
    status: str
    meets: bool


@dataclass(frozen=True)
class Speedup:
    """The search's answer, scipy-style: ``status`` ``found`` / ``none`` / ``failed`` and a ``message``.

    ``t_f_s``: the shortest index time found (s; None when none up to ``max_t_f_scale`` times the
    design t_f meets the reference); ``index_time_reduction`` = 1 - t_f_s / t_f; ``throughput_gain``
    = t_c / (t_f_s + t_c - t_f) - 1 (negative when the curve must run slower); ``evaluations``: every
    run, the reference's included; ``tolerance_s``: the bracket's final width.
    """

    status: str
    message: str
    design_t_f_s: float
    cycle_s: float
    reference_H1: float
    reference_H2: float
    units: str
    t_f_s: float | None = None
    index_time_reduction: float | None = None
    throughput_gain: float | None = None
    tolerance_s: float | None = None
    evaluations: int = 0
    probes: list[Probe] = field(default_factory=list)

    def as_dict(self) -> dict:
        out = {
            k: getattr(self, k)
            for k in (
                "status",
                "message",
                "t_f_s",
                "index_time_reduction",
                "throughput_gain",
                "evaluations",
                "tolerance_s",
                "design_t_f_s",
                "cycle_s",
                "reference_H1",
                "reference_H2",
                "units",
            )
        }
        out["probes"] = [vars(p) for p in self.probes]
        return out


def shifted_motion(motion: MotionParams, t_r: float, t_f: float) -> tuple[MotionParams, float]:
    """The machine with index time ``t_f`` (s), its dwell t_c - t_f and the residual window's delay t_r - t_f kept."""
    shift = t_f - motion.t_f
    return replace(motion, t_f=t_f, t_c=motion.t_c + shift), t_r + shift


@dataclass(frozen=True)
class SpeedupSearch:
    """The design point (``motion``, residual window start ``t_r`` in s) and how the search walks from it: by
    the factor ``step`` per probe, between ``min_t_f_scale`` and ``max_t_f_scale`` times the design t_f, until
    the bracket is at most ``rel_tol`` of t_f wide.  ``rel_tol``, ``step`` in (0, 1)."""

    motion: MotionParams
    t_r: float
    rel_tol: float = 0.005
    step: float = 0.9
    min_t_f_scale: float = 0.3
    max_t_f_scale: float = 2.0


def find_speedup(evaluate: Evaluate, curve: Curve, reference: Curve, search: SpeedupSearch) -> Speedup:
    """Bracketing search of the shortest t_f at which ``curve`` meets ``reference`` at the design point
    of ``search``; see the module docstring."""
    if not 0 < search.rel_tol < 1 or not 0 < search.step < 1:
        raise ValueError(f"rel_tol and step must be in (0, 1), got {search.rel_tol!r}, {search.step!r}")
    motion, t_r = search.motion, search.t_r
    t_f, probes = motion.t_f, []
    ref = evaluate(reference, motion, t_r)
    base = dict(design_t_f_s=t_f, cycle_s=motion.t_c, reference_H1=ref.H1, reference_H2=ref.H2, units=ref.units)
    if not ref.ok:
        return Speedup(
            "failed",
            f"the reference {reference.name} did not evaluate at the design point: {ref.status} {ref.message}".strip(),
            evaluations=1,
            **base,
        )

    def probe(t: float) -> bool:
        m, tr = shifted_motion(motion, t_r, t)
        r = evaluate(curve, m, tr)
        meets = bool(r.ok and r.H1 <= ref.H1 and r.H2 <= ref.H2)
        probes.append(Probe(t, r.H1, r.H2, str(r.status), meets))
        logger.info(
            "%s at t_f = %.4g s: %s, H1 %.5g H2 %.5g, %s",
            curve.name,
            t,
            r.status,
            r.H1,
            r.H2,
            "meets the reference" if meets else "does not meet the reference",
        )
        if r.status in NOT_AN_ANSWER:
            raise _ProbeFailed(f"{curve.name} at t_f = {t:.4g} s: {r.status} {r.message}".strip())
        return meets

    try:
        return _search(probe, curve, reference, search, probes, base)
    except _ProbeFailed as exc:
        return Speedup(
            "failed",
            f"the search stopped: {exc} (a run that says nothing of the sloshing)",
            evaluations=1 + len(probes),
            probes=probes,
            **base,
        )


class _ProbeFailed(RuntimeError):
    """A probe's run ended without a verdict on the sloshing (``NOT_AN_ANSWER``)."""


def _search(probe, curve: Curve, reference: Curve, search: SpeedupSearch, probes: list, base: dict) -> Speedup:
    """The bracketing walk and bisection of ``find_speedup`` over ``probe(t_f) -> meets``."""
    t_f, step = search.motion.t_f, search.step
    good, bad = (t_f, None) if probe(t_f) else (None, t_f)
    if good is not None:  # walk down until it fails (or the floor)
        while bad is None and good * step >= search.min_t_f_scale * t_f:
            t = good * step
            good, bad = (t, None) if probe(t) else (good, t)
    else:  # walk up until it meets (or the ceiling)
        while good is None and bad / step <= search.max_t_f_scale * t_f:
            t = bad / step
            good, bad = (t, bad) if probe(t) else (None, t)
    if good is None:
        return Speedup(
            "none",
            f"{curve.name} does not meet {reference.name}'s H1 and H2 at any t_f up to "
            f"{search.max_t_f_scale:g} x {t_f:g} s",
            evaluations=1 + len(probes),
            probes=probes,
            **base,
        )
    while bad is not None and good - bad > search.rel_tol * t_f:
        t = 0.5 * (good + bad)
        good, bad = (t, bad) if probe(t) else (good, t)
    width = None if bad is None else good - bad
    at_floor = bad is None
    message = f"{curve.name} meets {reference.name} down to t_f = {good:.4g} s" + (
        f" (the search's floor, {search.min_t_f_scale:g} x t_f)" if at_floor else f" (+{width:.2g} s)"
    )
    return Speedup(
        "found",
        message,
        t_f_s=good,
        index_time_reduction=1.0 - good / t_f,
        throughput_gain=search.motion.t_c / (good + search.motion.t_c - t_f) - 1.0,
        tolerance_s=width,
        evaluations=1 + len(probes),
        probes=probes,
        **base,
    )
