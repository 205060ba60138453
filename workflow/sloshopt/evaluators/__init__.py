"""Evaluators: the surrogate (dual pendulum) and the CFD (interFoam) behind one interface."""

from .base import MEASURED, STATUSES, PointResult, Result, RunInfo, Status, read_result, write_result
from .cfd import CFDEvaluator, CFDSettings
from .surrogate import SurrogateEvaluator

__all__ = [
    "MEASURED",
    "STATUSES",
    "CFDEvaluator",
    "CFDSettings",
    "PointResult",
    "Result",
    "RunInfo",
    "Status",
    "SurrogateEvaluator",
    "read_result",
    "write_result",
]
