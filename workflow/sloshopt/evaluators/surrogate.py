"""The dual-pendulum surrogate behind the evaluator interface."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..curves.curve import Curve
from ..physics.motion import MotionParams
from ..physics.pendulum import PendulumParams, simulate
from .base import Result, RunInfo, Status

__all__ = ["SurrogateEvaluator"]


@dataclass(frozen=True)
class SurrogateEvaluator:
    """Objectives H1, H2 = max tilt phi (rad) over [0, t_c] and [t_r, t_c]."""

    motion: MotionParams = MotionParams()
    pendulum: PendulumParams = PendulumParams()
    t_r: float = 0.6
    name: str = "surrogate"

    def evaluate(self, curves: Sequence[Curve], with_series: bool = True) -> list[Result]:
        if not curves:
            return []
        sim = simulate(np.stack([c.samples for c in curves]), self.motion, self.pendulum, self.t_r)
        results = []
        for b in range(len(curves)):
            info = RunInfo(evaluator=self.name, reading=self.pendulum.reading)
            if not sim.finite[b]:
                results.append(
                    Result(Status.DIVERGED, np.nan, np.nan, "rad", message="pendulum state not finite", info=info)
                )
                continue
            t, series = (sim.t, sim.phi[b]) if with_series else (np.empty(0), np.empty(0))
            results.append(Result(Status.OK, float(sim.H[b, 0]), float(sim.H[b, 1]), "rad", t, series, info=info))
        return results
