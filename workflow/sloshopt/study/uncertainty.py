"""The time-step error of a CFD value, from runs at two (or three) steps: Richardson
extrapolation and Roache's grid convergence index (GCI) applied to the step.

A first-order scheme (implicit Euler) has f(Δt) = f_0 + C Δt^p + ..., p = 1.  From f_1 at
the step Δt and f_2 at Δt / r, the zero-step value is f_0 ≈ f_2 + (f_2 − f_1) / (r^p − 1),
and Roache's GCI bounds the error of f_2: |f_0 − f_2| <= F_s |f_2 − f_1| / (r^p − 1), with the
safety factor F_s = 3 for an order that is assumed (two runs) and 1.25 for one observed
from three runs at a constant ratio.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["ASSUMED_ORDER_SAFETY", "OBSERVED_ORDER_SAFETY", "StepEstimate", "extrapolate", "observed_order"]

ASSUMED_ORDER_SAFETY = 3.0
"""Roache's safety factor when the order is assumed (two solutions)."""
OBSERVED_ORDER_SAFETY = 1.25
"""Roache's safety factor when the order is observed (three solutions)."""


@dataclass(frozen=True)
class StepEstimate:
    """``fine``: the value at the smaller step; ``extrapolated``: its zero-step (Richardson) value;
    ``u``: the GCI, the half-width of the band ``fine`` ± ``u`` that holds the zero-step value.
    Units of the inputs."""

    fine: float
    extrapolated: float
    u: float


def extrapolate(
    coarse: float, fine: float, ratio: float, order: float = 1.0, safety: float = ASSUMED_ORDER_SAFETY
) -> StepEstimate:
    """The zero-step estimate from ``coarse`` at a step ``ratio`` (> 1) times the step of ``fine``,
    for a scheme of ``order`` (> 0)."""
    if not ratio > 1 or not order > 0:
        raise ValueError(f"ratio must be > 1 and order > 0, got ratio {ratio!r}, order {order!r}")
    e = (fine - coarse) / (ratio**order - 1.0)
    return StepEstimate(float(fine), float(fine + e), float(safety * abs(e)))


def observed_order(coarse: float, medium: float, fine: float, ratio: float) -> float:
    """The order p observed from three values at steps r² Δt, r Δt, Δt: ln((f_1 − f_2) / (f_2 − f_3)) / ln r;
    NaN when the differences change sign (no monotone convergence)."""
    d12, d23 = coarse - medium, medium - fine
    if d12 == 0 or d23 == 0 or (d12 > 0) != (d23 > 0):
        return math.nan
    return math.log(d12 / d23) / math.log(ratio)
