"""What every evaluator gives back, and the one status type of a verdict.

An evaluator (``SurrogateEvaluator``, ``CFDEvaluator``) has a ``name`` and
``evaluate(curves) -> list[Result]``, one result per curve in the same order.
It never raises for a bad run: divergence, time-outs and the like come back as
a ``Status``, so a study goes on past one bad individual.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field, fields
from enum import StrEnum
from pathlib import Path

import numpy as np

__all__ = [
    "Status",
    "STATUSES",
    "MEASURED",
    "BOUNDED",
    "PointResult",
    "RunInfo",
    "Result",
    "read_result",
    "write_result",
]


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


def _number(x: float | None) -> float | None:
    """``x`` as JSON writes it: None for None, NaN or an infinity."""
    return None if x is None or not math.isfinite(x) else float(x)


@dataclass(frozen=True)
class PointResult:
    """One operating point of an envelope's worst case (``envelope.worst_case``).

    ``t_f_scale`` (x the design t_f), ``rest_level`` (m; None: the bottle's) and ``bottle`` (None: the
    study's) name the point; ``status`` its verdict's value, or ``"not run"`` for a point left out once
    the curve was dominated; ``H1``, ``H2`` its objectives (None when unknown); ``saved_s`` the solver
    seconds its early stop saved (s; None when nothing was saved); ``H1_ratio``, ``H2_ratio`` its H1, H2
    divided by the reference curve's at the same point (``aggregate: worst_ratio``; None otherwise or when
    unknown); ``stored`` whether it was taken from the store of results instead of a run (written only then).
    """

    t_f_scale: float
    rest_level: float | None
    status: str
    H1: float | None
    H2: float | None
    bottle: str | None = None
    saved_s: float | None = None
    H1_ratio: float | None = None
    H2_ratio: float | None = None
    stored: bool = False

    def as_dict(self) -> dict:
        """Plain data in the order written: the point (``bottle`` only when named), status, H1, H2, the ratios
        and ``saved_s`` when given, ``stored`` when true."""
        return {
            "t_f_scale": self.t_f_scale,
            "rest_level": self.rest_level,
            **({} if self.bottle is None else {"bottle": self.bottle}),
            "status": self.status,
            "H1": self.H1,
            "H2": self.H2,
            **{k: getattr(self, k) for k in ("H1_ratio", "H2_ratio") if getattr(self, k) is not None},
            **({} if self.saved_s is None else {"saved_s": self.saved_s}),
            **({"stored": True} if self.stored else {}),
        }

    @classmethod
    def from_dict(cls, d: dict) -> PointResult:
        return cls(**d)


@dataclass
class RunInfo:
    """What an evaluation records beside its objectives; None: not measured (or not this evaluator's).

    Filled in as a run goes (so not frozen).  ``as_dict`` writes the fields in this order, those that are
    None left out, except: a CFD result (``mesh`` set) always has ``cells``, a single CFD run (no
    ``points``) always has ``case_dir``, and one that ran (``steps`` set) ``last_time_s``, null when
    unknown; a NaN ``volume_drift`` is written null.

    Attributes
    ----------
    evaluator : "surrogate" or "cfd"
    reading : the surrogate's reading of the pendulum (``PendulumParams.reading``)
    attempt, attempts : the workflow's CFD attempt that wrote a ``failed`` verdict, of how many
    mesh : the CFD mesh preset's name
    drive : the CFD case's drive, "acceleration" or "wheel_angle"
    cells : cells of the CFD mesh (None until the case is written)
    wall_time_s : wall seconds of the run's tools (0.0 before it ran)
    case_dir : the case directory (None for a curve rejected before any case)
    h1_lower_bound : whether H1 is only a lower bound (the liquid reached the top, or the run was stopped)
    dx_m : the background mesh's cell size, m
    steps : wall seconds per tool log, e.g. ``{"log.interFoam": 9.8}`` (an envelope: summed over its points)
    cpu_s : CPU seconds per tool log (user + system, its MPI ranks included; an envelope: summed)
    last_time_s : the last simulated time the solver wrote, s (None when not finite)
    stopped_at_s : simulated time of the early stop, s
    stopped_by : the known (H1, H2), m, that dominated the stopped run
    volume_drift : relative change of the liquid volume over the run (NaN when not finite)
    t_top_s : first time the liquid reached the top of the domain, s
    extraction_max_diff_m : largest difference of the monitor and field extractions of h_max, m
    extraction_times : the times both extractions have
    extraction_error : why the field extraction could not be compared
    trimmed_bytes : bytes the time directories took that were removed after the run
    wall_s : wall seconds of the whole evaluation as its caller timed it (benchmarks)
    saved_s : solver seconds an envelope point's early stop saved, s (``steps.evaluate_envelope``)
    points : an envelope's worst case: each point's result (``PointResult``)
    worst_point : an envelope's worst case: the labels of the points deciding H1 and H2, ``{"H1": .., "H2": ..}``
    aggregates : an envelope's worst case against a reference curve: both aggregates,
        ``{"worst": {"H1", "H2", "units", "worst_point"}, "worst_ratio": {"H1", "H2", "worst_point"}}``
    id : the individual's id (a verdicts.csv row read back)
    solver_s : the CFD solver's wall seconds (a verdicts.csv row read back)
    solved_to_s : the simulated time the solver reached, s (a verdicts.csv row read back)
    stored : the key of the store entry the result was taken from instead of a run (``evaluators.store``)
    extra : keys of an older result file this record does not know, kept as read (written last)
    """

    evaluator: str | None = None
    reading: str | None = None
    attempt: int | None = None
    attempts: int | None = None
    mesh: str | None = None
    drive: str | None = None
    cells: int | None = None
    wall_time_s: float | None = None
    case_dir: str | None = None
    h1_lower_bound: bool | None = None
    dx_m: float | None = None
    steps: dict[str, float] | None = None
    cpu_s: dict[str, float] | None = None
    last_time_s: float | None = None
    stopped_at_s: float | None = None
    stopped_by: list[float] | None = None
    volume_drift: float | None = None
    t_top_s: float | None = None
    extraction_max_diff_m: float | None = None
    extraction_times: int | None = None
    extraction_error: str | None = None
    trimmed_bytes: int | None = None
    wall_s: float | None = None
    saved_s: float | None = None
    points: list[PointResult] | None = None
    worst_point: dict[str, str] | None = None
    aggregates: dict[str, dict] | None = None
    id: str | None = None
    solver_s: float | None = None
    solved_to_s: float | None = None
    stored: str | None = None
    extra: dict = field(default_factory=dict)

    def _always(self) -> set[str]:
        """The fields written even when None (see the class docstring)."""
        single_cfd = self.mesh is not None and self.points is None
        return (
            ({"cells"} if self.mesh is not None else set())
            | ({"case_dir"} if single_cfd else set())
            | ({"last_time_s"} if self.steps is not None and self.points is None else set())
        )

    def as_dict(self) -> dict:
        """JSON-ready data in field order (``points`` as plain data, a NaN ``volume_drift`` as None), then
        ``extra``."""
        always = self._always()
        out = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name == "extra" or (value is None and f.name not in always):
                continue
            if f.name == "points":
                value = [p.as_dict() for p in value]
            elif f.name == "volume_drift":
                value = _number(value)
            out[f.name] = value
        return {**out, **self.extra}

    @classmethod
    def from_dict(cls, d: dict) -> RunInfo:
        """The record of ``as_dict`` data; keys it does not know go to ``extra`` (a null ``volume_drift``
        reads as NaN)."""
        known = {f.name for f in fields(cls)} - {"extra"}
        values = {k: v for k, v in d.items() if k in known}
        if values.get("points") is not None:
            values["points"] = [PointResult.from_dict(p) for p in values["points"]]
        if "volume_drift" in values and values["volume_drift"] is None:
            values["volume_drift"] = math.nan
        return cls(**values, extra={k: v for k, v in d.items() if k not in known})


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
    info: RunInfo = field(default_factory=RunInfo)

    def __post_init__(self):
        if self.status not in STATUSES:
            raise ValueError(f"status must be one of {', '.join(STATUSES)}, got {self.status!r}")
        self.status = Status(self.status)

    @property
    def ok(self) -> bool:
        return self.status == Status.OK

    def summary(self) -> dict:
        """JSON-ready summary without the series: status, H1, H2, units, message, then ``info``."""
        return {
            "status": self.status,
            "H1": _number(self.H1),
            "H2": _number(self.H2),
            "units": self.units,
            "message": self.message,
            **self.info.as_dict(),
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
    """Read a result JSON written by ``write_result`` (with its series if present); keys ``RunInfo`` does not
    know (an older file's) are kept in ``info.extra``."""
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
        RunInfo.from_dict({k: v for k, v in data.items() if k not in core}),
    )
