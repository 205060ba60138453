"""Every way out of a CFD evaluation stops the tools it started (real interFoam runs).

SIGTERM and SIGINT end ``sloshopt evaluate`` with one line, exit 128 + signal
and no result file; SIGKILL of sloshopt itself still stops interFoam (the tools
get SIGTERM when their parent dies); an exception raised in the run path stops
the solver and comes back as a ``failed`` verdict.  A process counts as started
by a test when its working directory is under the test's tmp_path (interFoam,
mpirun and the meshing tools run in the case directory).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from sloshopt.curves.standard import standard_curve
from sloshopt.evaluators.cfd import CFDEvaluator, CFDSettings
from sloshopt.foam import INSTALL_HINT, have_interfoam

pytestmark = pytest.mark.cfd

SLOSHOPT = Path(sys.executable).with_name("sloshopt")
SOLVER_START_S = 120.0
"""Longest wait for interFoam to start on the smoke mesh (meshing takes ~3 s unloaded)."""
GONE_S = 2.0
"""Longest wait for the tools to be gone once sloshopt has exited (it waits for them itself; a
killed sloshopt's tools get SIGTERM at once).  Far below the ~10 s interFoam still has to run
on the smoke mesh when the tests stop it at its start, so a surviving solver is seen."""


@pytest.fixture(scope="module", autouse=True)
def foam():
    if not have_interfoam():
        pytest.skip(f"interFoam is not installed; {INSTALL_HINT}")


def procs_under(root: Path) -> list[tuple[int, str]]:
    """(pid, name) of the live processes whose working directory is under ``root``."""
    root = str(root.resolve())
    found = []
    for d in Path("/proc").glob("[0-9]*"):
        try:
            cwd = os.readlink(d / "cwd")
            name = (d / "comm").read_text().strip()
            state = (d / "stat").read_text().rsplit(")", 1)[1].split()[0]
        except OSError:
            continue
        if state != "Z" and (cwd == root or cwd.startswith(root + os.sep)):
            found.append((int(d.name), name))
    return found


def wait_for_solver(root: Path, proc: subprocess.Popen | None = None) -> None:
    deadline = time.monotonic() + SOLVER_START_S
    while not any(name == "interFoam" for _, name in procs_under(root)):
        if proc is not None and proc.poll() is not None:
            pytest.fail(f"sloshopt exited ({proc.returncode}) before interFoam started: {proc.stderr.read()}")
        if time.monotonic() > deadline:
            pytest.fail(f"interFoam did not start within {SOLVER_START_S:g} s")
        time.sleep(0.2)


def survivors(root: Path) -> list[tuple[int, str]]:
    """The processes still under ``root`` after up to GONE_S s; killed afterwards so none outlives the test."""
    deadline = time.monotonic() + GONE_S
    while (left := procs_under(root)) and time.monotonic() < deadline:
        time.sleep(0.2)
    for pid, _ in left:
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    return left


def _as_from_a_terminal() -> None:
    # A test run started in the background of a non-interactive shell (`bash .ci/run &`) inherits
    # SIGINT ignored, and Python then never turns it into KeyboardInterrupt; a user's Ctrl-C in a
    # terminal reaches a process whose SIGINT has its default disposition, as here.
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def start_cli(tmp_path: Path) -> subprocess.Popen:
    cmd = [
        str(SLOSHOPT),
        "evaluate",
        "modified-sine",
        "--evaluator",
        "cfd",
        "--mesh",
        "smoke",
        "--out",
        str(tmp_path / "out"),
    ]
    return subprocess.Popen(
        cmd, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, preexec_fn=_as_from_a_terminal
    )


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
def test_stop_signal_stops_the_solver_and_writes_no_result(tmp_path, sig):
    proc = start_cli(tmp_path)
    try:
        wait_for_solver(tmp_path, proc)
        proc.send_signal(sig)
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        proc.kill()
        left = survivors(tmp_path)
    assert left == []
    assert proc.returncode == 128 + sig
    assert "Traceback" not in stderr
    assert stderr.strip().splitlines()[-1] == f"sloshopt: interrupted ({sig.name}); no result written"
    assert stdout == ""
    assert not list((tmp_path / "out").glob("*.json")) and not list((tmp_path / "out").glob("*.png"))


def test_killed_sloshopt_still_stops_the_solver(tmp_path):
    proc = start_cli(tmp_path)
    try:
        wait_for_solver(tmp_path, proc)
        proc.kill()  # SIGKILL: no cleanup runs in sloshopt
        proc.communicate(timeout=60)
    finally:
        left = survivors(tmp_path)
    assert left == []
    assert not list((tmp_path / "out").glob("*.json"))


class Boom(Exception):
    pass


def test_exception_in_the_run_stops_the_solver_and_gives_a_failed_verdict(tmp_path):
    """A Python exception raised while interFoam runs (from a timer signal, in the run's wait loop)."""

    def alarm(signum, frame):
        if any(name == "interFoam" for _, name in procs_under(tmp_path)):
            raise Boom("raised while interFoam runs")
        signal.setitimer(signal.ITIMER_REAL, 0.2)

    previous = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, 0.2)
    try:
        result = CFDEvaluator(CFDSettings(mesh="smoke", work_dir=tmp_path)).evaluate_one(
            standard_curve("modified-sine")
        )
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
        left = survivors(tmp_path)
    assert left == []
    assert result.status == "failed" and "Boom: raised while interFoam runs" in result.message


def test_signal_at_the_solver_start_still_stops_it(tmp_path, monkeypatch):
    """A handler that raises for a signal which comes while interFoam is being started, before
    sloshopt holds it under the ``finally`` that stops it: the signal is sent as soon as the
    solver's process exists, from inside the start (Popen)."""
    import threading

    from sloshopt.foam import run

    start = run.subprocess.Popen

    def start_then_signal(cmd, *args, **kwargs):
        proc = start(cmd, *args, **kwargs)
        if "interFoam" in cmd:
            signal.pthread_kill(threading.main_thread().ident, signal.SIGUSR1)
        return proc

    def boom(signum, frame):
        raise Boom("signal at the solver's start")

    monkeypatch.setattr(run.subprocess, "Popen", start_then_signal)
    previous = signal.signal(signal.SIGUSR1, boom)
    try:
        result = CFDEvaluator(CFDSettings(mesh="smoke", work_dir=tmp_path)).evaluate_one(
            standard_curve("modified-sine")
        )
    finally:
        signal.signal(signal.SIGUSR1, previous)
        left = survivors(tmp_path)
    assert left == []
    assert result.status == "failed" and "Boom: signal at the solver's start" in result.message
