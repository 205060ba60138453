"""Run a written case: mesh, fill, solve; keep the logs; give a verdict.

``run_case`` runs blockMesh, topoSet, subsetMesh (bottle, exposed faces to
``walls``), topoSet (column groups), setFields and interFoam, serial or
decomposed (``method simple``) on N MPI ranks, under one wall-time limit.
It never raises for a bad run: the verdict is ``ok``, ``diverged`` (floating
point exception, NaN, or solver abort mid-run), ``timeout`` (wall limit),
``failed`` (a tool failed, e.g. a meshing error) or ``stopped`` (the caller's
``stop`` watch ended the solver early: the run cannot matter).  ``reached_top`` is decided
later from the level monitors (``levels``), since the run itself goes on.
"""

from __future__ import annotations

import gzip
import logging
import os
import re
import resource
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from .case import read_end_time
from .environment import FoamNotFound, foam_env

logger = logging.getLogger(__name__)

__all__ = ["RunOutcome", "run_case", "solver_verdict", "remove_time_dirs", "MESH_STEPS"]

MESH_STEPS = (
    ("blockMesh", ()),
    ("topoSet", ()),
    ("subsetMesh", ("bottle", "-patch", "walls", "-overwrite")),
    ("topoSet", ("-dict", "system/topoSetDict.groups")),
    ("setFields", ()),
)

# The banner says "Floating point exception trapping enabled": match the trap itself.
_DIVERGED = re.compile(r"Floating point exception(?! trapping)|sigFpe::sigHandler|\bnan\b|\b-?inf\b", re.IGNORECASE)
_FATAL = re.compile(r"FOAM FATAL (IO )?ERROR")
_TIME = re.compile(r"^Time = ([0-9.eE+-]+)\s*$", re.MULTILINE)


@dataclass
class RunOutcome:
    """Verdict of one run: ``status`` in ok / diverged / timeout / failed."""

    status: str
    message: str = ""
    wall_time_s: float = 0.0
    last_time: float = float("nan")
    logs: list = field(default_factory=list)
    steps: dict = field(default_factory=dict)  # tool -> wall seconds
    cpu: dict = field(default_factory=dict)  # tool -> CPU seconds (user + system, its MPI ranks included)


_PDEATHSIG = ["setpriv", "--pdeathsig", "TERM", "--"] if shutil.which("setpriv") else []
"""Prefix that gives each tool SIGTERM when sloshopt dies without cleaning up (kill -9)."""


def _python_handled() -> set[int]:
    """The signals with a Python handler (SIGINT's KeyboardInterrupt, sloshopt's stop signals,
    a caller's SIGALRM): the only ones whose handler can raise in the middle of the run path."""
    return {s for s in signal.valid_signals() if callable(signal.getsignal(s))}


def _unblocking(held: set[int]) -> list[str]:
    """Prefix that unblocks ``held`` in the tool (a child inherits its parent's blocked signals).
    coreutils ``env --default-signal`` also sets them to their default action, which a handled
    signal gets on exec anyway."""
    return ["env", "--default-signal=" + ",".join(str(int(s)) for s in sorted(held)), "--"] if held else []


def _stop(proc: subprocess.Popen) -> None:
    """Stop the tool's whole process group: SIGTERM, up to 10 s, then SIGKILL for
    anything left (MPI ranks included).  Handled signals wait until it is done."""
    old = signal.pthread_sigmask(signal.SIG_BLOCK, _python_handled())
    try:
        for sig in (signal.SIGTERM, signal.SIGKILL):
            try:
                os.killpg(proc.pid, sig)
            except ProcessLookupError:
                break
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                continue
        proc.wait()
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def _run(
    cmd: list[str],
    cwd: Path,
    log: Path,
    env: dict,
    timeout: float,
    watch: Callable[[Path], str | None] | None = None,
    poll_s: float = 1.0,
) -> tuple[int | None, float, str]:
    """Run ``cmd`` in its own session with output to ``log``.

    Returns (returncode, seconds, reason): returncode None when it was stopped,
    reason "" (finished), "timeout" (wall limit) or what ``watch(log)`` returned
    (polled every ``poll_s`` s) to stop it early.  However this returns or raises
    (an exception, Ctrl-C, a stop signal), the tool is stopped first.  Handled signals
    are held while the tool starts, so a handler that raises runs only once the
    tool is under the ``finally`` that stops it, never between its fork and that.
    """
    t0 = time.monotonic()
    deadline = t0 + max(timeout, 1.0)
    held = _python_handled()
    mask = signal.pthread_sigmask(signal.SIG_BLOCK, held)
    try:
        with open(log, "w") as out:
            proc = subprocess.Popen(
                [*_unblocking(held), *_PDEATHSIG, *cmd],
                cwd=cwd,
                stdout=out,
                stderr=subprocess.STDOUT,
                stdin=subprocess.DEVNULL,
                env=env,
                start_new_session=True,
            )
            try:
                signal.pthread_sigmask(signal.SIG_SETMASK, mask)  # a signal held during the start runs here
                return _watch(proc, t0, deadline, log, watch, poll_s)
            finally:  # an exception or a stop signal (KeyboardInterrupt, Interrupted) included
                if proc.poll() is None:
                    _stop(proc)
    finally:  # the start itself failed (no such tool) or was left by the return or a raise
        signal.pthread_sigmask(signal.SIG_SETMASK, mask)


def _watch(proc, t0, deadline, log, watch, poll_s) -> tuple[int | None, float, str]:
    while True:
        try:
            rc = proc.wait(timeout=max(min(poll_s, deadline - time.monotonic()), 0.01))
            return rc, time.monotonic() - t0, ""
        except subprocess.TimeoutExpired:
            pass
        if time.monotonic() >= deadline:
            return None, time.monotonic() - t0, "timeout"
        reason = watch(log) if watch is not None else None
        if reason:
            return None, time.monotonic() - t0, reason


_DELTA_T = re.compile(r"^deltaT = ([0-9.eE+-]+)\s*$", re.MULTILINE)


def _log_tail(log: Path, nbytes: int = 200_000) -> str | None:
    """The last ``nbytes`` of a growing log, or None when it cannot be read."""
    try:
        with open(log, "rb") as fh:
            fh.seek(0, os.SEEK_END)
            fh.seek(max(fh.tell() - nbytes, 0))
            return fh.read().decode(errors="replace")
    except OSError:
        return None


def stall_watch(min_delta_t: float, steps: int = 20) -> Callable[[Path], str | None]:
    """A ``watch`` that stops interFoam once its last ``steps`` time steps were all
    below ``min_delta_t`` (a collapsing time step: the run would only end at the wall limit)."""

    def watch(log: Path) -> str | None:
        tail = _log_tail(log)
        values = [float(v) for v in _DELTA_T.findall(tail or "")[-steps:]]
        if len(values) == steps and max(values) < min_delta_t:
            return f"time step collapsed: the last {steps} steps were below {min_delta_t:g} s"
        return None

    return watch


PROGRESS_INTERVAL_S = 5.0
"""s: at most one progress line of the solver this often."""


def _to_stderr(line: str) -> None:
    """The default way out of the progress line: a report to the user (the terminal, or a study job's
    log, its stderr), printed as it is whatever logging is configured."""
    print(line, file=sys.stderr, flush=True)


def progress_watch(
    end_time: float, emit: Callable[[str], None] = _to_stderr, interval_s: float = PROGRESS_INTERVAL_S
) -> Callable[[Path], None]:
    """A ``watch`` that never stops the run: every ``interval_s`` s it emits the solver's
    simulated time from its log, ``interFoam: t = 0.84 / 1.50 s (56 %), 12 s elapsed``."""
    start = last = time.monotonic()

    def watch(log: Path) -> None:
        nonlocal last
        now = time.monotonic()
        if now - last < interval_s:
            return None
        last = now
        times = _TIME.findall(_log_tail(log, 20_000) or "")
        if times:
            t = float(times[-1])
            emit(f"interFoam: t = {t:.2f} / {end_time:.2f} s ({100 * t / end_time:.0f} %), {now - start:.0f} s elapsed")
        return None

    return watch


def _log_name(case_dir: Path, tool: str) -> Path:
    log = case_dir / f"log.{tool}"
    i = 1
    while log.exists():
        log = case_dir / f"log.{tool}.{i}"
        i += 1
    return log


def _last_time(text: str) -> float:
    times = _TIME.findall(text)
    return float(times[-1]) if times else float("nan")


def _tail(text: str, n: int = 6) -> str:
    lines = [ln.strip() for ln in text.strip().splitlines() if ln.strip()]
    return " | ".join(lines[-n:])


def solver_verdict(text: str, rc: int | None, end_time: float) -> tuple[str, str]:
    last = _last_time(text)
    if rc is None:
        return "timeout", f"wall-time limit hit at t = {last:g} s"
    finished = re.search(r"^End\s*$", text, re.MULTILINE) is not None and abs(last - end_time) < 1e-6
    m = _DIVERGED.search(text)
    if rc == 0 and finished and not m:
        return "ok", ""
    if m or rc in (-signal.SIGFPE, 128 + signal.SIGFPE, 136):
        return "diverged", f"solver diverged at t = {last:g} s ({m.group(0) if m else f'exit {rc}'})"
    if _FATAL.search(text):
        return "failed", f"interFoam fatal error at t = {last:g} s: {_tail(text[_FATAL.search(text).start() :], 8)}"
    return "failed", f"interFoam exited {rc} at t = {last:g} s: {_tail(text)}"


MIN_DELTA_T = 1e-6
"""s: a run whose time step stays below this (20 steps running) is stopped as diverged."""


@dataclass(frozen=True)
class SolverWatch:
    """What may end interFoam before its end time, set once per run.

    end_time : the run's end time (s), the progress line's 100 %.
    min_delta_t : a time step that stays below this (s, 20 steps running) stops it as ``diverged``.
    progress : gets the progress line (``progress_watch``); None: no progress.
    stop : the caller's watch; a non-empty reason stops the solver as ``stopped``.
    """

    end_time: float
    min_delta_t: float = MIN_DELTA_T
    progress: Callable[[str], None] | None = None
    stop: Callable[[Path], str | None] | None = None

    def start(self) -> SolverStop:
        """The stop record of one solver run; its progress clock starts now."""
        watches = [stall_watch(self.min_delta_t)]
        if self.progress is not None:
            watches.append(progress_watch(self.end_time, self.progress))
        return SolverStop(self, tuple(watches))


@dataclass
class SolverStop:
    """Who stopped one solver run: ``watch`` is ``_run``'s watch; ``verdict`` reads the run's end."""

    settings: SolverWatch
    watches: tuple[Callable[[Path], str | None], ...]
    caller_reason: str | None = None
    """The reason the caller's ``stop`` gave, once it gave one."""

    def watch(self, log: Path) -> str | None:
        """The first reason to stop: a collapsing time step, then the caller's (remembered)."""
        for w in self.watches:
            reason = w(log)
            if reason:
                return reason
        if self.settings.stop is None:
            return None
        reason = self.settings.stop(log)
        if reason:
            self.caller_reason = reason
            return reason
        return None

    def verdict(self, text: str, rc: int | None, reason: str) -> tuple[str, str]:
        """(status, message) of the solver from its log ``text``, exit code ``rc`` (None when stopped)
        and the ``reason`` ``_run`` stopped it for ("" when it finished)."""
        at = f"(stopped at t = {_last_time(text):g} s)"
        if self.caller_reason is not None and reason == self.caller_reason:
            return "stopped", f"{reason} {at}"
        if reason and reason != "timeout":
            return "diverged", f"{reason} {at}"
        return solver_verdict(text, rc, self.settings.end_time)


@dataclass(frozen=True)
class _Tools:
    """How one case's tools run: in ``case_dir`` with ``env``, all within the wall-time limit."""

    case_dir: Path
    env: dict
    wall_limit_s: float
    t_start: float

    def run(
        self,
        outcome: RunOutcome,
        tool: str,
        args: tuple[str, ...],
        label: str | None = None,
        watch: Callable[[Path], str | None] | None = None,
    ) -> tuple[int | None, Path, str]:
        """Run one tool to its ``log.<label>``, its wall and CPU seconds into ``outcome``;
        returns (returncode, log, reason) as ``_run`` gives them."""
        log = _log_name(self.case_dir, label or tool)
        outcome.logs.append(log.name)
        before = _children_cpu()
        remaining = self.wall_limit_s - (time.monotonic() - self.t_start)
        logger.debug("%s: %s %s (log %s, %.0f s left)", self.case_dir, tool, " ".join(args), log.name, remaining)
        rc, dt, reason = _run([tool, *args], self.case_dir, log, self.env, remaining, watch)
        logger.debug(
            "%s: %s ended, return code %s in %.2f s%s", self.case_dir, tool, rc, dt, f" ({reason})" if reason else ""
        )
        outcome.steps[log.name] = round(dt, 3)
        outcome.cpu[log.name] = round(_children_cpu() - before, 3)
        return rc, log, reason

    def done(self, outcome: RunOutcome, status: str | None = None, message: str = "") -> RunOutcome:
        """``outcome`` with its wall time, and ``status`` and ``message`` when given."""
        if status is not None:
            outcome.status, outcome.message = status, message
        outcome.wall_time_s = time.monotonic() - self.t_start
        logger.info(
            "%s: %s in %.1f s%s", self.case_dir, outcome.status, outcome.wall_time_s, f": {message}" if message else ""
        )
        return outcome


def run_case(
    case_dir: str | Path,
    threads: int = 1,
    wall_limit_s: float = 600.0,
    end_time: float | None = None,
    env: dict | None = None,
    min_delta_t: float = MIN_DELTA_T,
    progress: Callable[[str], None] | None = _to_stderr,
    stop: Callable[[Path], str | None] | None = None,
) -> RunOutcome:
    """Mesh and solve ``case_dir`` (written by ``case.write_case``).

    Parameters
    ----------
    threads : 1 for serial, N > 1 for decomposePar (method simple) and ``mpirun -np N``.
    wall_limit_s : limit for the whole run, meshing included; past it: ``timeout``.
    end_time : the run's endTime (default: read from system/caseParameters).
    min_delta_t : interFoam is stopped as ``diverged`` once its time step stays below this.
    progress : gets a line of the solver's simulated time every PROGRESS_INTERVAL_S s
        (default: stderr, which a study's job writes to its log); None: no progress.
    stop : polled with the solver's log every second while interFoam runs; a non-empty reason
        stops it, and the verdict is ``stopped`` with that reason.

    Returns
    -------
    RunOutcome; the logs stay in the case as log.<tool>.
    """
    case_dir = Path(case_dir)
    t_start = time.monotonic()
    try:
        env = env or foam_env()
    except FoamNotFound as exc:
        return RunOutcome("failed", str(exc))
    if end_time is None:
        end_time = read_end_time(case_dir)
    tools = _Tools(case_dir, env, wall_limit_s, t_start)
    outcome = _mesh(tools, threads)
    if outcome.status != "ok":
        return outcome
    watch = SolverWatch(end_time, min_delta_t, progress, stop)
    return tools.done(_solve(tools, threads, watch, outcome))


def _mesh(tools: _Tools, threads: int) -> RunOutcome:
    """Mesh and fill the case (``MESH_STEPS``), decomposed for ``threads`` > 1; the outcome is
    ``ok`` so far, or the ``failed`` / ``timeout`` of the tool that did not finish."""
    outcome = RunOutcome("ok")
    for tool, args in MESH_STEPS:
        if tool == "setFields":
            zero = tools.case_dir / "0"
            if zero.exists():
                shutil.rmtree(zero)
            shutil.copytree(tools.case_dir / "0.orig", zero)
        rc, log, _ = tools.run(outcome, tool, args)
        if rc != 0:
            text = log.read_text(errors="replace")
            what = "hit the wall-time limit" if rc is None else f"failed (exit {rc})"
            return tools.done(outcome, "timeout" if rc is None else "failed", f"{tool} {what}: {_tail(text)}")
    if threads > 1:
        rc, log, _ = tools.run(outcome, "decomposePar", ("-force",))
        if rc != 0:
            return tools.done(outcome, "timeout" if rc is None else "failed", f"decomposePar: {_tail(log.read_text())}")
    return outcome


def _solve(tools: _Tools, threads: int, watch: SolverWatch, outcome: RunOutcome) -> RunOutcome:
    """Run interFoam (under ``mpirun`` for ``threads`` > 1, then reconstructPar) on the meshed case;
    ``outcome`` gets its last time and verdict."""
    stop = watch.start()
    if threads > 1:
        command = ("mpirun", ("--oversubscribe", "-np", str(threads), "interFoam", "-parallel"))
    else:
        command = ("interFoam", ())
    rc, log, reason = tools.run(outcome, *command, label="interFoam", watch=stop.watch)
    text = log.read_text(errors="replace")
    outcome.last_time = _last_time(text)
    outcome.status, outcome.message = stop.verdict(text, rc, reason)
    if threads > 1 and outcome.status == "ok":
        rc, log, _ = tools.run(outcome, "reconstructPar", ())
        if rc != 0:
            outcome.status, outcome.message = "failed", f"reconstructPar: {_tail(log.read_text())}"
    return outcome


def _children_cpu() -> float:
    """CPU seconds of this process's finished children: a tool's own, as its difference across the run,
    whatever else shares the cores (a job runs its tools one at a time)."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def remove_time_dirs(case_dir: str | Path, keep_zero: bool = True) -> int:
    """Delete the written time directories (and processor*); returns how many went."""
    case_dir = Path(case_dir)
    n = 0
    for p in case_dir.iterdir():
        if p.is_dir() and (p.name.startswith("processor") or _is_time(p.name, keep_zero)):
            shutil.rmtree(p)
            n += 1
    return n


def trim_case(case_dir: str | Path) -> int:
    """Shrink a finished case to what re-running it by hand needs, plus its results.

    Removes every time directory (the initial fields come back from ``0.orig``
    by setFields), processor directories and ``constant/polyMesh`` (blockMesh,
    topoSet and subsetMesh remake it from ``system/``) and gzips the logs;
    keeps the dictionaries, the acceleration table, ``postProcessing/`` (the
    level monitors) and ``sloshopt-case.json``.  Returns the bytes freed.
    """
    case_dir = Path(case_dir)
    before = _size(case_dir)
    remove_time_dirs(case_dir, keep_zero=False)
    shutil.rmtree(case_dir / "constant" / "polyMesh", ignore_errors=True)
    for log in case_dir.glob("log.*"):
        if log.suffix != ".gz":
            with log.open("rb") as src, gzip.open(log.with_name(log.name + ".gz"), "wb") as dst:
                shutil.copyfileobj(src, dst)
            log.unlink()
    return before - _size(case_dir)


def _size(path: Path) -> int:
    return sum(p.stat().st_size for p in path.rglob("*") if p.is_file())


def _is_time(name: str, keep_zero: bool) -> bool:
    try:
        value = float(name)
    except ValueError:
        return False
    return not (keep_zero and value == 0.0)
