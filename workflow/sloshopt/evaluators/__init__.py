"""Evaluators: the surrogate (dual pendulum) and the CFD (interFoam) behind one interface."""

from .base import MEASURED, STATUSES, Result, Status, read_result, write_result
from .cfd import CFDEvaluator, CFDSettings
from .surrogate import SurrogateEvaluator

__all__ = [
    "MEASURED",
    "STATUSES",
    "CFDEvaluator",
    "CFDSettings",
    "Result",
    "Status",
    "SurrogateEvaluator",
    "read_result",
    "write_result",
]
