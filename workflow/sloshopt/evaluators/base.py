"""What every evaluator gives back, and the one status type of a verdict.

An evaluator (``SurrogateEvaluator``, ``CFDEvaluator``) has a ``name`` and
``evaluate(curves) -> list[Result]``, one result per curve in the same order.
It never raises for a bad run: divergence, time-outs and the like come back as
a ``Status``, so a study goes on past one bad individual.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path

import numpy as np

__all__ = ["Status", "STATUSES", "MEASURED", "BOUNDED", "Result", "read_result", "write_result"]


class Status(StrEnum):
    """The verdict of one evaluation; a ``str``, so it is written and compared as its value."""

    OK = "ok"  # H1, H2 valid
    DIVERGED = "diverged"  # the run blew up (or its time step collapsed)
    TIMEOUT = "timeout"  # the wall-time limit stopped it
    REACHED_TOP = "reached_top"  # the liquid hit the top of the domain: H1 is a lower bound
    INVALID = "invalid"  # the curve was rejected before any run
    STOPPED = "stopped"  # stopped once dominated by a known result: H1, H2 are lower bounds
    FAILED = "failed"  # a tool, a file or the run itself failed


STATUSES = tuple(s.value for s in Status)
"""Every status value, in the order of ``Status``."""
MEASURED = (Status.OK, Status.REACHED_TOP)
"""The statuses whose H1, H2 are known (for reached_top, H1 as a lower bound)."""
BOUNDED = (Status.STOPPED,)
"""The statuses whose H1, H2 are lower bounds of a run that was not finished (``early_stop``)."""


@dataclass
class Result:
    """What one evaluation gives.

    ``H1`` (max over [0, t_c]) and ``H2`` (max over [t_r, t_c]) are in
    ``units`` (``rad`` for the pendulum tilt, ``m`` for a liquid level rise),
    NaN when the status says they are unknown.  ``t`` and ``series`` (shape
    ``(m,)``) are the monitored quantity over time: phi(t) or h_max(t).
    """

    status: Status  # or its value, e.g. "ok"
    H1: float
    H2: float
    units: str
    t: np.ndarray = field(default_factory=lambda: np.empty(0))
    series: np.ndarray = field(default_factory=lambda: np.empty(0))
    message: str = ""
    info: dict = field(default_factory=dict)

    def __post_init__(self):
        if self.status not in STATUSES:
            raise ValueError(f"status must be one of {', '.join(STATUSES)}, got {self.status!r}")
        self.status = Status(self.status)

    @property
    def ok(self) -> bool:
        return self.status == Status.OK

    def summary(self) -> dict:
        """JSON-ready summary without the series."""

        def num(x):
            return None if x is None or not math.isfinite(x) else float(x)

        return {
            "status": self.status,
            "H1": num(self.H1),
            "H2": num(self.H2),
            "units": self.units,
            "message": self.message,
            **self.info,
        }


def write_result(result: Result, path: str | Path) -> Path:
    """Write the summary JSON to ``path`` and the series beside it as ``.csv``."""
    path = Path(path)
    data = result.summary()
    if result.series.size:
        series_path = path.with_suffix(".series.csv")
        np.savetxt(
            series_path,
            np.column_stack([result.t, result.series]),
            delimiter=",",
            header=f"t_s,value_{result.units}",
            comments="",
            fmt="%.10g",
        )
        data["series"] = series_path.name
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(data, indent=2) + "\n")
    tmp.replace(path)
    return path


def read_result(path: str | Path) -> Result:
    """Read a result JSON written by ``write_result`` (with its series if present)."""
    path = Path(path)
    data = json.loads(path.read_text())
    t = series = np.empty(0)
    if data.get("series"):
        arr = np.loadtxt(path.parent / data["series"], delimiter=",", skiprows=1, ndmin=2)
        t, series = arr[:, 0], arr[:, 1]
    core = {"status", "H1", "H2", "units", "message", "series"}
    nan = float("nan")
    return Result(
        data["status"],
        nan if data["H1"] is None else data["H1"],
        nan if data["H2"] is None else data["H2"],
        data["units"],
        t,
        series,
        data.get("message", ""),
        {k: v for k, v in data.items() if k not in core},
    )
