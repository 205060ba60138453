"""Snakemake adapter: evaluate one individual of a generation (CFD path).

Attempts (``retries: resources.retries + 1`` on the rule, attempt number from the
rule's ``attempt`` resource; Snakemake 9 gives scripts no ``snakemake.attempt``):

* 1 .. retries+1 run the CFD.  A SIGTERM (``scancel``, Slurm's time limit or
  preemption, a local Snakemake stopping its jobs) or an unexpected error stops
  the solver (``foam.run`` stops its tools on every way out), then:

  - before the last CFD attempt: note it, exit non-zero, so
    Snakemake submits the job again;
  - on the last CFD attempt: write a ``failed`` verdict and exit 0.

* retries+2 exists because a cancelled Slurm job counts as failed whatever its
  script did (its state is CANCELLED, and Snakemake removes its output); so does
  a job whose node is lost when the cluster does not requeue it (NODE_FAIL;
  with Slurm's default JobRequeue=1 the batch job is requeued under the same id
  and simply runs this attempt again).  This attempt runs no CFD: it writes the
  ``failed`` verdict with the notes of the lost attempts, so the study completes.

MPI inside a Slurm job (``resources.threads`` > 1): the plugin starts the job's
Snakemake with the allocation's SLURM_* variables stripped (only SLURM_JOB_ID and
a few more are kept), and Open MPI's Slurm support then aborts in
ras_base_allocate ("ORTE_ERROR_LOG: Not found").  The job is one node
(``nodes=1``), so mpirun is told to ignore Slurm and start its ranks locally
(``OMPI_MCA_ras=^slurm``, ``OMPI_MCA_plm=^slurm``), inside the allocation's
``tasks`` cpus.

The notes of every attempt are kept beside the result as ``<id>.attempts``
(not a declared output: Snakemake leaves it alone between attempts).
"""

import datetime
import logging
import math
import os
import signal
import socket
import sys
from pathlib import Path

from sloshopt.evaluators.base import Result, RunInfo, Status, write_result
from sloshopt.study.signals import STOP_SIGNALS, Interrupted, raising_stop_signals, signal_name
from sloshopt.study.steps import evaluate_one_step

sm = snakemake  # noqa: F821 (injected by Snakemake)
ATTEMPT = int(sm.resources.get("attempt", 1))
RESOURCES = sm.params.resources
CFD_ATTEMPTS = RESOURCES.retries + 1
OUT = Path(sm.output.result)
NOTES = OUT.with_suffix(".attempts")
EXIT_RETRY = 128 + signal.SIGTERM


def note(text: str) -> None:
    stamp = datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds")
    where = (
        f"{socket.gethostname()} slurm job {os.environ['SLURM_JOB_ID']}"
        if os.environ.get("SLURM_JOB_ID")
        else socket.gethostname()
    )
    with NOTES.open("a") as fh:
        fh.write(f"{stamp} attempt {ATTEMPT}/{CFD_ATTEMPTS + 1} ({where}): {text}\n")


def notes_text(last: int = 8) -> str:
    """The latest notes on one line (the file keeps every attempt of every run, Slurm's
    own requeues after a node failure included: those rerun the same attempt)."""
    lines = NOTES.read_text().strip().splitlines() if NOTES.exists() else []
    return " | ".join(lines[-last:])


def write_failed(message: str) -> None:
    info = RunInfo(evaluator="cfd", attempt=ATTEMPT, attempts=CFD_ATTEMPTS)
    write_result(Result(Status.FAILED, math.nan, math.nan, "m", message=message, info=info), OUT)


def stopped(signum: int) -> int:
    """The exit code of an attempt a stop signal ended (the solver is already stopped:
    ``foam.run`` stops its tools on the way out).  A terminated attempt is never a
    verdict unless it is the last CFD attempt."""
    for sig in STOP_SIGNALS:  # a second stop signal must not cut the note or the verdict short
        signal.signal(sig, signal.SIG_IGN)
    note(f"terminated by signal {signum} ({signal_name(signum)})")
    if ATTEMPT >= CFD_ATTEMPTS:
        write_failed(
            f"terminated by signal {signum} ({signal_name(signum)}) on the last attempt; attempts: {notes_text()}"
        )
        return 0
    return EXIT_RETRY


with open(sm.log[0], "w") as log:
    sys.stdout = sys.stderr = log
    logging.basicConfig(stream=log, level=logging.INFO)
    logging.info("attempt %d of %d (the last one only records a failed verdict)", ATTEMPT, CFD_ATTEMPTS + 1)
    if ATTEMPT > CFD_ATTEMPTS:
        lost = notes_text() or "lost without a note (killed or node lost)"
        msg = f"no CFD attempt finished ({CFD_ATTEMPTS} tried); attempts: {lost}"
        logging.info(msg)
        write_failed(msg)
        sys.exit(0)
    if os.environ.get("SLURM_JOB_ID") and RESOURCES.threads > 1:
        os.environ.setdefault("OMPI_MCA_ras", "^slurm")
        os.environ.setdefault("OMPI_MCA_plm", "^slurm")
    note("started")
    try:
        # SIGTERM/SIGHUP raise Interrupted; Ctrl-C of a local run stays a KeyboardInterrupt
        # (a stop, never a verdict).  Either way the solver is stopped before this exits.
        with raising_stop_signals():
            evaluate_one_step(
                sm.params.evaluation,
                sm.input.population,
                sm.wildcards.ident,
                sm.output.result,
                list(getattr(sm.input, "known", [])),
                (list(getattr(sm.input, "reference", [])) or [None])[0],
            )  # the confirmation's and the reference's runs have neither
    except Interrupted as exc:
        code = stopped(exc.signum)
        sys.stdout.flush()
        sys.exit(code)
    except Exception as exc:
        logging.exception("evaluation raised")
        note(f"raised {type(exc).__name__}: {exc}")
        if ATTEMPT < CFD_ATTEMPTS:
            raise
        write_failed(f"{type(exc).__name__}: {exc} (traceback in {sm.log[0]}); attempts: {notes_text()}")
    else:
        note("finished")
