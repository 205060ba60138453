"""The CFD evaluator: interFoam on the castellated bottle top, driven by body acceleration.

For each curve: the lagged wheel motion (``motion.wheel_kinematics``) becomes a
``tabulatedAccelerationSource`` table, a case is written from
``cases/bottle_top`` and run, and h_max(t) (rise of the highest liquid level
above rest, m: the highest column or wall face, ``foam.levels``) comes from the
level monitors.  H1 = max over [0, t_c], H2 = max over [t_r, t_c] (paper eqs 21-23).
A bad run never raises: it comes back with its verdict (``diverged``, ``timeout``,
``failed``; ``reached_top`` when liquid reached the mouth, then H1 is only a lower
bound).  An unexpected error (a bug) is a ``failed`` verdict too: its traceback goes to
the case's ``log.sloshopt`` (which the message names) and to this module's logger.
Given known results (``stop_against``), a run is stopped as soon as they dominate its
running lower bounds (``early_stop``): its verdict is ``stopped``, H1 and H2 are those bounds.
With a store (``settings.store``, ``evaluators.store``) a run whose key is stored is not run: its
result is taken from the store, and a stop is found on its stored monitors as the run would have.
"""

from __future__ import annotations

import hashlib
import logging
import math
import re
import shutil
import traceback
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np

from ..curves.curve import Curve
from ..foam import acceleration, levels
from ..foam.case import CASE_JSON, CaseSpec, RunControl, write_case
from ..foam.field_strings import typed_fields
from ..foam.geometry import DEFAULT_BOTTLE, BottleGeometry, GeometryError
from ..foam.mesh import MeshPreset, castellate, preset
from ..foam.run import run_case, trim_case
from ..physics.liquid import WATER, Liquid, liquid_from_config
from ..physics.motion import MotionParams
from .base import MEASURED, Result, RunInfo, Status
from .early_stop import StopPoint, first_dominated
from .store import STORED_NOTE, ResultStore, StoredRun, case_key, code_version, solver_version, storable

__all__ = ["CFDSettings", "CFDEvaluator", "TOP_ALPHA", "CASE_LOG"]

logger = logging.getLogger(__name__)

DRIVES = ("acceleration", "moving-mesh")

TOP_ALPHA = 0.5
"""Liquid has reached the mouth when a face of the top patch has alpha above this."""

CASE_LOG = "log.sloshopt"
"""The case's file of sloshopt's own: the traceback of an unexpected error (a ``failed`` verdict that names it)."""


@dataclass(frozen=True)
class CFDSettings:
    """Settings of CFD evaluations; each field is validated with its allowed range.

    mesh: preset name (smoke, study, fine) or a ``MeshPreset``.
    geometry: the bottle (``foam.geometry.BottleGeometry``; default body R 25 mm, neck R 12.5 mm).
    motion: machine parameters (R_w, theta_f, t_f, t_c, tau).
    t_r: start of the residual window of H2 (s), in [0, t_c].
    threads: MPI ranks per run (1 = serial; more uses decomposePar, method simple).
    wall_limit_s: wall-time limit of one evaluation (s), in [10, 86400].
    keep_time_dirs: keep the written fields, mesh and plain logs after extraction (else the case is
        trimmed to its dictionaries, monitors and gzipped logs: ~0.5 MB, rerunnable by hand).
    write_interval: write the fields every this many s (None: only the end time). When set,
        h_max is also extracted from the fields (pyvista) and checked against the monitors.
    work_dir: where case directories are made (one per evaluation).
    sample_interval: spacing (s) of the reported h_max series, in (0, 0.01].
    table_dt: spacing (s) of the acceleration table, in [1e-4, 5e-3].
    drive: ``acceleration`` (body acceleration through tabulatedAccelerationSource on a fixed
        mesh: the evaluator's input) or ``moving-mesh`` (the mesh turns with the wheel; only to
        cross-check the first, about 1.5 x the cost).
    liquid: the bottle's liquid (``physics.liquid.Liquid``; a preset name or a dict of its fields in
        ``from_dict``): water at 20 C by default.
    store: the directory of the store of results (``evaluators.store``; None: every case is run).
        A case whose fields are kept (``keep_time_dirs``) is always run.
    """

    mesh: str | MeshPreset = "smoke"
    geometry: BottleGeometry = DEFAULT_BOTTLE
    motion: MotionParams = MotionParams()
    t_r: float = 0.6
    threads: int = 1
    wall_limit_s: float = 900.0
    keep_time_dirs: bool = False
    write_interval: float | None = None
    work_dir: str | Path = "results/cfd"
    sample_interval: float = levels.SAMPLE_INTERVAL
    table_dt: float = 1e-3
    drive: str = "acceleration"
    liquid: Liquid = WATER
    store: str | Path | None = None

    def __post_init__(self):
        try:
            mesh = preset(self.mesh)
        except ValueError as exc:
            raise ValueError(f"mesh: {exc}") from None
        if not isinstance(self.geometry, BottleGeometry):
            raise ValueError(f"geometry must be a BottleGeometry, got {type(self.geometry).__name__}")
        if not isinstance(self.motion, MotionParams):
            raise ValueError(f"motion must be a MotionParams, got {type(self.motion).__name__}")
        try:
            castellate(self.geometry, mesh)
        except GeometryError as exc:
            raise ValueError(f"geometry does not fit mesh {mesh.name!r}: {exc}") from None
        _range("t_r", self.t_r, 0.0, self.motion.t_c)
        if not isinstance(self.threads, int) or isinstance(self.threads, bool) or not 1 <= self.threads <= 1024:
            raise ValueError(f"threads must be an integer in [1, 1024], got {self.threads!r}")
        _range("wall_limit_s", self.wall_limit_s, 10.0, 86400.0)
        if not isinstance(self.keep_time_dirs, bool):
            raise ValueError(f"keep_time_dirs must be true or false, got {self.keep_time_dirs!r}")
        if self.write_interval is not None:
            _range("write_interval", self.write_interval, 1e-3, self.motion.t_c)
        if not isinstance(self.work_dir, (str, Path)) or not str(self.work_dir):
            raise ValueError(f"work_dir must be a non-empty path, got {self.work_dir!r}")
        _range("sample_interval", self.sample_interval, 1e-4, 0.01)
        _range("table_dt", self.table_dt, 1e-4, 5e-3)
        if self.drive not in DRIVES:
            raise ValueError(f"drive must be one of {', '.join(DRIVES)}, got {self.drive!r}")
        if not isinstance(self.liquid, Liquid):
            raise ValueError(f"liquid must be a Liquid, got {type(self.liquid).__name__}")
        if self.store is not None and (not isinstance(self.store, (str, Path)) or not str(self.store)):
            raise ValueError(f"store must be a non-empty path or None, got {self.store!r}")

    @classmethod
    def from_dict(cls, data: dict) -> CFDSettings:
        """Settings from plain data (a config section): ``geometry`` and ``motion`` may be
        dicts of their fields, ``mesh`` a preset name or a dict of ``MeshPreset`` fields."""
        data = typed_fields(cls, data)
        unknown = set(data) - set(cls.__dataclass_fields__)
        if unknown:
            raise ValueError(
                f"unknown CFD setting(s): {', '.join(sorted(unknown))}; allowed: {', '.join(cls.__dataclass_fields__)}"
            )
        if isinstance(data.get("geometry"), dict):
            try:
                data["geometry"] = BottleGeometry.from_dict(data["geometry"])
            except TypeError as exc:
                raise ValueError(f"geometry: {exc}") from None
        if isinstance(data.get("motion"), dict):
            try:
                data["motion"] = MotionParams(**typed_fields(MotionParams, data["motion"]))
            except TypeError as exc:
                raise ValueError(f"motion: {exc}") from None
        if "liquid" in data:
            data["liquid"] = liquid_from_config(data["liquid"])
        if isinstance(data.get("mesh"), dict):
            try:
                data["mesh"] = MeshPreset(**typed_fields(MeshPreset, data["mesh"]))
            except TypeError as exc:
                raise ValueError(f"mesh: {exc}") from None
        return cls(**data)

    @property
    def mesh_preset(self) -> MeshPreset:
        return preset(self.mesh)

    def as_dict(self) -> dict:
        d = asdict(self)
        d["mesh"] = asdict(self.mesh_preset)
        d["work_dir"] = str(self.work_dir)
        if self.store is not None:
            d["store"] = str(self.store)
        return d


def _range(name, value, lo, hi):
    number = isinstance(value, (int, float)) and not isinstance(value, bool)
    if not number or not math.isfinite(value) or not lo <= value <= hi:
        raise ValueError(f"{name} must be a number in [{lo:g}, {hi:g}], got {value!r}")


def _slug(curve: Curve, index: int) -> str:
    digest = hashlib.sha1(np.ascontiguousarray(curve.samples).tobytes()).hexdigest()[:10]
    name = re.sub(r"[^A-Za-z0-9._-]+", "-", curve.name or "curve").strip("-")[:40] or "curve"
    return f"{index:04d}-{name}-{digest}"


@dataclass
class CFDEvaluator:
    """interFoam evaluations, one case directory each under ``settings.work_dir``."""

    settings: CFDSettings = field(default_factory=CFDSettings)
    name: str = "cfd"

    def evaluate(self, curves: Sequence[Curve]) -> list[Result]:
        """Evaluate ``curves`` one after another (one core each run unless ``threads`` > 1).

        Returns
        -------
        list of Result, same order: units "m"; H1, H2 (NaN unless ok or
        reached_top); ``t``, ``series``: h_max(t) every ``sample_interval`` over
        [0, t_c]; ``info`` (``RunInfo``): cells, wall_time_s, case_dir, h1_lower_bound, mesh,
        drive, dx_m, steps (wall seconds per tool), cpu_s (CPU seconds per tool), last_time_s, volume_drift,
        t_top_s (when reached_top), extraction_max_diff_m (with write_interval).
        """
        return [self.evaluate_one(c, index=i) for i, c in enumerate(curves)]

    def evaluate_one(
        self, curve: Curve, case_dir: str | Path | None = None, index: int = 0, stop_against: np.ndarray | None = None
    ) -> Result:
        """Evaluate one curve in ``case_dir``.

        Default: a fresh directory under ``work_dir``.  A given ``case_dir`` must be
        new or empty, or a sloshopt case (it holds ``sloshopt-case.json``): that one is
        removed and rewritten, so a workflow can rerun an interrupted evaluation.

        ``stop_against`` (k, 2): (H1, H2) in m of known results on the same mesh; the run stops at
        the first time step where one of them dominates its running lower bounds
        (``early_stop.first_dominated``).  The verdict is then ``stopped``: H1, H2 are the bounds
        at that step, the series ends there, ``info`` has ``stopped_at_s`` and ``stopped_by``.
        """
        s = self.settings
        info = RunInfo(
            evaluator=self.name, mesh=s.mesh_preset.name, drive=s.drive, wall_time_s=0.0, h1_lower_bound=False
        )
        check = curve.check()
        if not check.ok:
            return Result(Status.INVALID, math.nan, math.nan, "m", message="; ".join(check.errors), info=info)
        case_dir = self._case_dir(curve, case_dir, index)
        info.case_dir = str(case_dir)
        try:
            spec = self.write_case(curve, case_dir)
        except (OSError, ValueError) as exc:
            return Result(Status.FAILED, math.nan, math.nan, "m", message=f"could not write the case: {exc}", info=info)
        info.cells = spec.cells
        info.dx_m = spec.dx
        try:
            return self._stored_or_run(case_dir, spec, stop_against, info)
        except Exception as exc:  # a study must go on past one broken evaluation; the traceback is kept
            return Result(Status.FAILED, math.nan, math.nan, "m", message=_unexpected(exc, case_dir), info=info)

    def _case_dir(self, curve: Curve, case_dir: str | Path | None, index: int) -> Path:
        """Where the evaluation runs: ``case_dir`` (a sloshopt case there is removed first), or by
        default a new directory under ``work_dir`` named after the curve (``.1``, ``.2``, ... when taken)."""
        if case_dir is None:
            base, slug = Path(self.settings.work_dir), _slug(curve, index)
            found, k = base / slug, 1
            while found.exists():
                found, k = base / f"{slug}.{k}", k + 1
            return found
        case_dir = Path(case_dir)
        if case_dir.exists() and (case_dir / CASE_JSON).is_file():
            # A case of ours left by an interrupted run (e.g. a workflow rerun): start afresh.
            shutil.rmtree(case_dir)
        return case_dir

    def write_case(self, curve: Curve, case_dir: str | Path) -> CaseSpec:
        """Write the case of ``curve``'s drive over [0, t_c] in ``case_dir`` (new or empty; ``foam.case.write_case``),
        the case a run or ``store_key`` reads."""
        s = self.settings
        t_c = s.motion.t_c
        drive = acceleration.from_curve if s.drive == "acceleration" else acceleration.wheel_angle
        table = drive(curve.samples, s.motion, t_end=t_c, dt=s.table_dt)
        control = RunControl(end_time=t_c, write_interval=s.write_interval, threads=s.threads)
        return write_case(case_dir, s.geometry, s.mesh_preset, table, control, liquid=s.liquid)

    @property
    def store(self) -> ResultStore | None:
        """The store of results runs are taken from and kept in (None: none, or the fields are kept)."""
        s = self.settings
        return None if s.store is None or s.keep_time_dirs else ResultStore(Path(s.store))

    def store_key(self, case_dir: str | Path) -> str:
        """The store's key of the run of the case just written in ``case_dir`` (``store.case_key``): its
        files, the residual window and series spacing, the code and the OpenFOAM release."""
        s = self.settings
        outside = {"evaluator": self.name, "t_r": s.t_r, "sample_interval": s.sample_interval, "foam": solver_version()}
        return case_key(case_dir, outside=outside, code=code_version())

    def _stored_or_run(self, case_dir: Path, spec: CaseSpec, stop_against: np.ndarray | None, info: RunInfo) -> Result:
        """The stored result of the written case (``_from_store``), or its run's (kept when ``storable``)."""
        store = self.store
        if store is None:
            return self._run(case_dir, spec, stop_against, info)
        key = self.store_key(case_dir)
        stored = store.get(key)
        if stored is not None:
            return self._from_store(stored, case_dir, stop_against, info)
        result = self._run(case_dir, spec, stop_against, info)
        if storable(result) and store.put(key, result, self._monitors(case_dir, spec)):
            logger.info("kept as stored result %s in %s", key[:8], store.root)
        return result

    def _from_store(self, stored: StoredRun, case_dir: Path, stop_against: np.ndarray | None, info: RunInfo) -> Result:
        """The result a run of the case would give, from ``stored`` (a note in the case names the entry);
        with ``stop_against`` the stop is found on the stored monitors as ``_stop_watch`` would find it.
        No solver ran: ``wall_time_s`` 0, no ``steps``, ``cpu_s``; ``info.stored`` is the key."""
        logger.info("stored result %s for %s (no run)", stored.key[:8], case_dir)
        (case_dir / STORED_NOTE).write_text(f"{stored.key}\n{stored.entry}\n")
        info.stored = stored.key
        known = np.empty((0, 2)) if stop_against is None else np.asarray(stop_against, float).reshape(-1, 2)
        mon = stored.monitors
        if mon is not None and len(known) and first_dominated(mon.t, mon.h, self.settings.t_r, known) is not None:
            result = self._stopped_on(mon, known, info)
            info.last_time_s = info.stopped_at_s
            return result
        result = stored.result
        result.info = replace(
            result.info, case_dir=str(case_dir), wall_time_s=0.0, steps=None, cpu_s=None, stored=stored.key
        )
        return result

    @staticmethod
    def _monitors(case_dir: Path, spec) -> levels.LevelSeries | None:
        """h_max at every time step the monitors of ``case_dir`` have so far (None: none written yet)."""
        try:
            return levels.monitor_series(case_dir, spec, running=True)
        except (levels.MonitorMissing, OSError, ValueError):
            return None

    def _run(self, case_dir: Path, spec: CaseSpec, stop_against: np.ndarray | None, info: RunInfo) -> Result:
        """Run the written case (stopped early against ``stop_against`` when given) and read its result;
        ``info`` gets the run's times."""
        s = self.settings
        known = None if stop_against is None else np.asarray(stop_against, float).reshape(-1, 2)
        stop = None if known is None or not len(known) else self._stop_watch(case_dir, spec, known)
        outcome = run_case(case_dir, threads=s.threads, wall_limit_s=s.wall_limit_s, end_time=s.motion.t_c, stop=stop)
        info.wall_time_s = round(outcome.wall_time_s, 2)
        info.steps = outcome.steps
        info.cpu_s = outcome.cpu
        info.last_time_s = outcome.last_time if math.isfinite(outcome.last_time) else None
        if outcome.status == Status.STOPPED:
            return self._stopped(case_dir, spec, known, info)
        return self._extract(case_dir, spec, outcome, info)

    def _stop_watch(self, case_dir: Path, spec, known: np.ndarray):
        """run_case's ``stop``: the reason to stop once the monitors so far are dominated by ``known``."""

        def watch(_log: Path) -> str | None:
            mon = self._monitors(case_dir, spec)
            point = None if mon is None else first_dominated(mon.t, mon.h, self.settings.t_r, known)
            return None if point is None else _stop_reason(point)

        return watch

    def _stopped(self, case_dir: Path, spec, known: np.ndarray, info: RunInfo) -> Result:
        """The ``stopped`` result of the run in ``case_dir`` (``_stopped_on``), from the monitors as the stop
        left them (the same step the running check found: the series is the solver's)."""
        try:
            mon = levels.monitor_series(case_dir, spec, running=True)
        except (levels.MonitorMissing, OSError, ValueError) as exc:
            return _unshown_stop(str(exc), info)
        result = self._stopped_on(mon, known, info)
        if result.status == Status.STOPPED and not self.settings.keep_time_dirs:
            info.trimmed_bytes = trim_case(case_dir)
        return result

    def _stopped_on(self, mon: levels.LevelSeries, known: np.ndarray, info: RunInfo) -> Result:
        """The ``stopped`` result of a run's monitors ``mon``: the lower bounds at the first step ``known``
        dominates, the series up to there."""
        s = self.settings
        point = first_dominated(mon.t, mon.h, s.t_r, known)
        if point is None:
            return _unshown_stop("no dominated step", info)
        keep = mon.t <= point.t_s
        t, series = levels.resample(levels.LevelSeries(mon.t[keep], mon.h[keep], {}), point.t_s, s.sample_interval)
        info.stopped_at_s, info.stopped_by, info.h1_lower_bound = point.t_s, list(point.by), True
        return Result(Status.STOPPED, point.H1, point.H2, "m", t, series, _stop_reason(point), info)

    def _extract(self, case_dir: Path, spec, outcome, info: RunInfo) -> Result:
        s = self.settings
        t_c = s.motion.t_c
        status, message = outcome.status, outcome.message
        t = series = np.empty(0)
        H1 = H2 = math.nan
        try:
            mon = levels.monitor_series(case_dir, spec)
        except levels.MonitorMissing as exc:
            mon = None
            if status == Status.OK:
                status, message = Status.FAILED, str(exc)
        except (OSError, ValueError) as exc:
            mon = None
            if status == Status.OK:
                status, message = Status.FAILED, f"could not read the level monitors: {exc}"
        if mon is not None and mon.t.size:
            t, series = levels.resample(mon, min(t_c, float(mon.t[-1])), s.sample_interval)
            vol = mon.extra.get("liquid_volume")
            if vol is not None and vol.size:
                drift = float(vol[-1] / spec.liquid_volume - 1.0)
                info.volume_drift = drift
            top = mon.extra.get("top_alpha")
            if top is not None and np.any(top > TOP_ALPHA):
                info.t_top_s = float(mon.t[np.argmax(top > TOP_ALPHA)])
                if status == Status.OK:
                    status = Status.REACHED_TOP
                    message = f"liquid reached the mouth at t = {info.t_top_s:.4g} s: H1 is a lower bound"
                info.h1_lower_bound = True
            if status in MEASURED:
                H1, H2 = levels.objectives(mon, t_c, s.t_r)
        if status in MEASURED and s.write_interval is not None:
            try:
                fld = levels.field_series(case_dir, spec)
                common = [
                    (i, j)
                    for j, tv in enumerate(fld.t)
                    if tv > 0
                    for i in [int(np.argmin(np.abs(mon.t - tv)))]
                    if abs(mon.t[i] - tv) < 1e-6
                ]
                if common:
                    diff = max(abs(mon.h[i] - fld.h[j]) for i, j in common)
                    info.extraction_max_diff_m = float(diff)
                    info.extraction_times = len(common)
                    if diff > levels.AGREEMENT_TOL:
                        message = (message + "; " if message else "") + (
                            f"monitor and field extraction differ by {diff:.3g} m (> {levels.AGREEMENT_TOL:g})"
                        )
            except (levels.MonitorMissing, OSError, ValueError, KeyError) as exc:
                info.extraction_error = str(exc)
        if not s.keep_time_dirs:
            info.trimmed_bytes = trim_case(case_dir)
        return Result(status, H1, H2, "m", t, series, message, info)


def _unexpected(exc: Exception, case_dir: Path) -> str:
    """The message of the ``failed`` verdict an unexpected exception (a bug) gives: its type and text, and
    where its traceback is, the case's ``CASE_LOG`` (also logged, so it reaches the run's log)."""
    logger.error("evaluation in %s failed with an unexpected error", case_dir, exc_info=exc)
    log = case_dir / CASE_LOG
    try:
        log.write_text("".join(traceback.format_exception(exc)))
    except OSError:
        where = "the run's log"
    else:
        where = str(log)
    return f"{type(exc).__name__}: {exc} (traceback in {where})"


def _unshown_stop(why: str, info: RunInfo) -> Result:
    """The ``failed`` verdict of a run stopped early whose monitors do not show it dominated, and ``why``."""
    message = f"stopped early, but its monitors do not show it dominated: {why}"
    return Result(Status.FAILED, math.nan, math.nan, "m", message=message, info=info)


def _stop_reason(point: StopPoint) -> str:
    return (
        f"dominated at t = {point.t_s:.4g} s: H1 >= {1e3 * point.H1:.2f} mm, H2 >= {1e3 * point.H2:.2f} mm "
        f"against the known {1e3 * point.by[0]:.2f} / {1e3 * point.by[1]:.2f} mm"
    )
