"""Studies through Snakemake's Slurm executor on the real one-node cluster of
scripts/slurm/ (issue 5): the same results as a local run, CFD evaluations as
Slurm jobs (serial and 2-rank MPI), and a cancelled evaluation job (CFD or the
surrogate's batch) that is retried or, after its last attempt, recorded as a
``failed`` verdict without stopping the study; and a node lost under a running
evaluation (it sets the test node DOWN, killing every job on it, and waits out
Slurm's requeue delay, the test cluster's 30 s cred_expire).

The cluster fixture is the one of tests/test_slurm_cluster.py (imported, so a
running cluster is reused and left running; one it started is stopped).  Runs
use the workflow profile profiles/slurm plus profiles/slurm-local (the flags
this cluster needs) and are wrapped in ``timeout -k 10``.  Without the Slurm
binaries or interFoam the tests skip loudly.

Studies are small: a Slurm DAG level costs ~10-15 s (job start-up of the
in-job Snakemake plus status polling), a CFD smoke evaluation ~15 s on one
core with t_c = 0.7 s.  Serial interFoam is deterministic here (local and
Slurm verdicts agree byte for byte); 2 MPI ranks differ from serial by up to
3.5e-4 relative in H2 (1e-4 in H1), measured.
"""

from __future__ import annotations

import csv
import filecmp
import json
import math
import os
import re
import signal
import subprocess
import time
from pathlib import Path

import pytest
from conftest import SNAKEMAKE, loud_skip, run_cmd

pytestmark = pytest.mark.slurm

REPO = Path(__file__).resolve().parents[2]
SNAKEFILE = REPO / "Snakefile"
SLURM_PROFILES = [
    "--workflow-profile",
    str(REPO / "profiles" / "slurm"),
    "--profile",
    str(REPO / "profiles" / "slurm-local"),
]
SURROGATE = ["evaluator=surrogate", "mode=plain", "generations=2", "population=4", "study=s"]
# One generation of four serial CFD smoke evaluations; a shorter cycle (t_c 0.7 s
# instead of 1.5 s: H2 over [0.6, 0.7] s) keeps each one near 15 s.
CFD = [
    "evaluator=cfd",
    "mode=plain",
    "confirm={mesh: none}",
    "render=false",
    "speedup={mesh: none}",
    "generations=1",
    "population=4",
    "study=c",
    "t_c=0.7",
    "cfd={mesh: smoke}",
    "surrogate_seeds={count: 0}",
]
TIMEOUT = 400


def _study(
    wf: Path,
    config: list[str],
    env: dict,
    slurm: bool,
    resources: dict | None = None,
    background: bool = False,
    targets: tuple[str, ...] = (),
):
    """Run the study in ``wf``; ``resources`` goes in through a config file (--config
    passes nested numbers as strings)."""
    wf.mkdir(parents=True, exist_ok=True)
    extra = []
    if resources:
        cfg = wf / "resources.yaml"
        cfg.write_text("resources:\n" + "".join(f"  {k}: {v}\n" for k, v in resources.items()))
        extra = ["--configfile", str(cfg)]
    mode = SLURM_PROFILES if slurm else ["--cores", "2"]
    # targets first: --configfile and --config take every word after them
    cmd = [
        "timeout",
        "-k",
        "10",
        str(TIMEOUT),
        str(SNAKEMAKE),
        *targets,
        "--snakefile",
        str(SNAKEFILE),
        "--directory",
        str(wf),
        *mode,
        *extra,
        "--config",
        *config,
    ]
    log = open(wf / "snakemake.log", "w")
    proc = subprocess.Popen(cmd, cwd=wf, env=env, stdout=log, stderr=subprocess.STDOUT, text=True)
    if background:
        return proc
    return _finish(proc, wf)


def _finish(proc: subprocess.Popen, wf: Path) -> str:
    rc = proc.wait(timeout=TIMEOUT + 30)
    text = (wf / "snakemake.log").read_text()
    assert rc == 0, f"snakemake exited {rc} (124/137: timeout) in {wf}\nlog tail:\n{text[-5000:]}"
    return text


def _slurm_jobs(text: str) -> dict[str, str]:
    """Slurm job id -> rule, from Snakemake's 'submitted with SLURM jobid' lines."""
    return {
        m.group(1): m.group(2)
        for m in re.finditer(r"has been submitted with SLURM jobid (\d+) \(log: \S*/slurm_logs/rule_([a-z_]+)/", text)
    }


def _results(wf: Path, study: str) -> Path:
    return wf / "results" / study


def _same_files(a: Path, b: Path, names: list[str]) -> None:
    for name in names:
        assert (a / name).is_file() and (b / name).is_file(), name
        assert filecmp.cmp(a / name, b / name, shallow=False), (
            f"{name} differs:\n--- local\n{(a / name).read_text()}\n--- slurm\n{(b / name).read_text()}"
        )


def _verdicts(path: Path) -> dict[str, dict]:
    """The verdict rows by id, without the solver's seconds (a measured time, never the same twice)."""
    with open(path, newline="") as fh:
        return {r["id"]: {k: v for k, v in r.items() if k != "solver_s"} for r in csv.DictReader(fh)}


@pytest.fixture(scope="module")
def openfoam(request):
    from sloshopt.foam.environment import have_interfoam

    if not have_interfoam():
        loud_skip(request, "interFoam not found (scripts/install-openfoam.sh)")


@pytest.fixture(scope="module")
def local_cfd(tmp_path_factory, openfoam):
    """The CFD study run locally (--cores 2), the reference of the Slurm runs."""
    wf = tmp_path_factory.mktemp("local_cfd")
    _study(wf, CFD, dict(os.environ), slurm=False)
    return _results(wf, "c")


def test_surrogate_study_same_as_local(slurm_env, tmp_path):
    t0 = time.monotonic()
    _study(tmp_path / "local", SURROGATE, slurm_env, slurm=False)
    t_local = time.monotonic() - t0
    t0 = time.monotonic()
    text = _study(tmp_path / "slurm", SURROGATE, slurm_env, slurm=True)
    t_slurm = time.monotonic() - t0
    print(f"surrogate 2 x 4: local {t_local:.1f} s, Slurm {t_slurm:.1f} s")
    jobs = _slurm_jobs(text)
    # Only the evaluations go to Slurm (one batch job per generation); the rest is local.
    assert sorted(jobs.values()) == ["evaluate_generation"] * 2, jobs
    states = _slurm_states(slurm_env)
    assert all(states.get(j) == "COMPLETED" for j in jobs), {j: states.get(j) for j in jobs}
    local, slurm = _results(tmp_path / "local", "s"), _results(tmp_path / "slurm", "s")
    _same_files(local, slurm, [f"gen{g:03d}/verdicts.csv" for g in range(2)] + ["pareto.csv", "history.csv"])


def test_cancelled_surrogate_batch_is_retried(slurm_env, tmp_path):
    """The surrogate's per-generation batch has no retries of its own: profiles/slurm's
    `retries: 1` resubmits it after a scancel, and the study equals the local one."""
    _study(tmp_path / "local", SURROGATE, slurm_env, slurm=False)
    proc = _study(tmp_path / "slurm", SURROGATE, slurm_env, slurm=True, background=True)
    try:
        deadline, jobid = time.monotonic() + 120, None
        while jobid is None and time.monotonic() < deadline:
            assert proc.poll() is None, (tmp_path / "slurm/snakemake.log").read_text()[-4000:]
            out = run_cmd(["squeue", "-h", "-t", "RUNNING", "-o", "%i|%k"], slurm_env, check=True).stdout
            jobid = next((ln.split("|")[0] for ln in out.splitlines() if "rule_evaluate_generation" in ln), None)
            time.sleep(0.3)
        assert jobid, "no running evaluate_generation job"
        run_cmd(["scancel", jobid], slurm_env, check=True)
        text = _finish(proc, tmp_path / "slurm")
    finally:
        if proc.poll() is None:
            proc.kill()
    assert _slurm_states(slurm_env)[jobid] == "CANCELLED"
    assert sorted(_slurm_jobs(text).values()) == ["evaluate_generation"] * 3, _slurm_jobs(text)
    _same_files(
        _results(tmp_path / "local", "s"),
        _results(tmp_path / "slurm", "s"),
        [f"gen{g:03d}/verdicts.csv" for g in range(2)] + ["pareto.csv", "history.csv"],
    )


def _slurm_states(env: dict) -> dict[str, str]:
    out = run_cmd(["squeue", "-h", "-t", "all", "-o", "%i %T"], env, check=True).stdout
    return dict(line.split() for line in out.splitlines() if line.strip())


def _cfd_equal(local: Path, slurm: Path, skip=()) -> None:
    """Serial interFoam is deterministic on one machine: the verdict rows agree to the last bit."""
    a, b = _verdicts(local / "gen000/verdicts.csv"), _verdicts(slurm / "gen000/verdicts.csv")
    assert a.keys() == b.keys()
    for ident in a:
        if ident in skip:
            continue
        assert a[ident] == b[ident], f"{ident}: local {a[ident]} vs slurm {b[ident]}"
        assert a[ident]["status"] == "ok", a[ident]


@pytest.mark.cfd  # runs interFoam
def test_cfd_study_through_slurm_same_as_local(slurm_env, local_cfd, tmp_path):
    text = _study(tmp_path, CFD, slurm_env, slurm=True)
    jobs = _slurm_jobs(text)
    assert sorted(jobs.values()) == ["evaluate_individual"] * 4, jobs
    states = _slurm_states(slurm_env)
    assert all(states.get(j) == "COMPLETED" for j in jobs), {j: states.get(j) for j in jobs}
    slurm = _results(tmp_path, "c")
    for p in sorted((slurm / "gen000/eval").glob("*.json")):
        data = json.loads(p.read_text())
        assert data["status"] == "ok" and data["mesh"] == "smoke", data
        assert "log.decomposePar" not in data["steps"], data["steps"]  # threads 1: serial
    _cfd_equal(local_cfd, slurm)
    _same_files(local_cfd, slurm, ["pareto.csv"])


def _wait_running_evaluation(env: dict, wf: Path, proc: subprocess.Popen, exclude=(), min_s: int = 3):
    """A Slurm job of evaluate_individual that has run ``min_s`` seconds: (jobid, ident)."""
    deadline = time.monotonic() + 240
    while time.monotonic() < deadline:
        assert proc.poll() is None, (wf / "snakemake.log").read_text()[-4000:]
        out = run_cmd(["squeue", "-h", "-t", "RUNNING", "-o", "%i|%M|%k"], env, check=True).stdout
        for line in out.splitlines():
            jobid, elapsed, comment = line.split("|", 2)
            m = re.search(r"rule_evaluate_individual_wildcards_000_(g\d{3}-i\d{3})", comment)
            secs = sum(int(x) * 60**i for i, x in enumerate(reversed(elapsed.split(":"))))
            if m and m.group(1) not in exclude and secs >= min_s and (wf / _case_log(m.group(1))).exists():
                return jobid, m.group(1)
        time.sleep(0.5)
    raise AssertionError("no running evaluation job to cancel")


def _case_log(ident: str) -> str:
    return f"results/c/gen000/eval/{ident}.case/log.interFoam"


@pytest.mark.cfd  # runs interFoam
def test_cancelled_evaluation_is_retried(slurm_env, local_cfd, tmp_path):
    proc = _study(tmp_path, CFD, slurm_env, slurm=True, background=True)
    try:
        jobid, ident = _wait_running_evaluation(slurm_env, tmp_path, proc)
        run_cmd(["scancel", jobid], slurm_env, check=True)
        text = _finish(proc, tmp_path)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert _slurm_states(slurm_env)[jobid] == "CANCELLED"
    jobs = _slurm_jobs(text)
    assert sorted(jobs.values()) == ["evaluate_individual"] * 5, jobs  # four + one resubmission
    slurm = _results(tmp_path, "c")
    notes = (slurm / f"gen000/eval/{ident}.attempts").read_text()
    assert re.search(r"attempt 1/3 .*: terminated by signal 15", notes), notes
    assert re.search(r"attempt 2/3 .*: finished", notes), notes
    assert json.loads((slurm / f"gen000/eval/{ident}.json").read_text())["status"] == "ok"
    _cfd_equal(local_cfd, slurm)  # nothing lost: the retried job's verdict included
    _same_files(local_cfd, slurm, ["pareto.csv"])


@pytest.mark.cfd  # runs interFoam
def test_lost_last_attempt_gives_failed_verdict(slurm_env, local_cfd, tmp_path):
    """retries 0: one CFD attempt each; the two running ones are cancelled, their
    record-only attempts write ``failed`` verdicts and the study completes."""
    proc = _study(tmp_path, CFD, slurm_env, slurm=True, resources={"retries": 0}, background=True)
    cancelled = {}
    try:
        for _ in range(2):
            jobid, ident = _wait_running_evaluation(slurm_env, tmp_path, proc, exclude=set(cancelled.values()))
            run_cmd(["scancel", jobid], slurm_env, check=True)
            cancelled[jobid] = ident
        text = _finish(proc, tmp_path)
    finally:
        if proc.poll() is None:
            proc.kill()
    states = _slurm_states(slurm_env)
    assert all(states[j] == "CANCELLED" for j in cancelled), {j: states[j] for j in cancelled}
    assert sorted(_slurm_jobs(text).values()) == ["evaluate_individual"] * 6  # 4 + 2 record-only
    slurm = _results(tmp_path, "c")
    verdicts = _verdicts(slurm / "gen000/verdicts.csv")
    for ident in cancelled.values():
        assert verdicts[ident]["status"] == "failed", verdicts[ident]
        assert math.isnan(float(verdicts[ident]["H1"]))
        assert "no CFD attempt finished (1 tried)" in verdicts[ident]["message"], verdicts[ident]
        assert "terminated by signal 15" in verdicts[ident]["message"], verdicts[ident]
    _cfd_equal(local_cfd, slurm, skip=set(cancelled.values()))
    summary = json.loads((slurm / "gen000/summary.json").read_text())
    assert summary["failed_this_generation"] == 2
    assert (slurm / "pareto.csv").is_file()


@pytest.mark.cfd  # runs interFoam
def test_mpi_evaluation_inside_slurm_job(slurm_env, local_cfd, tmp_path):
    """resources.threads 2: a CFD job is an MPI job of 2 tasks x 1 cpu on one node,
    decomposed interFoam on 2 ranks; H1/H2 agree with the serial run to the
    decomposition's round-off (measured on four curves: up to 3.5e-4 relative in H2,
    1e-4 in H1).  One individual only (a target), to keep the test short."""
    ident = "g000-i001"
    text = _study(
        tmp_path, CFD, slurm_env, slurm=True, resources={"threads": 2}, targets=(f"results/c/gen000/eval/{ident}.json",)
    )
    jobs = _slurm_jobs(text)
    assert list(jobs.values()) == ["evaluate_individual"], jobs
    show = run_cmd(["scontrol", "show", "job", *jobs], slurm_env, check=True).stdout
    assert re.search(r"NumNodes=1 NumCPUs=2 NumTasks=2 CPUs/Task=1", show), show
    data = json.loads((_results(tmp_path, "c") / f"gen000/eval/{ident}.json").read_text())
    assert data["status"] == "ok", data
    assert "log.decomposePar" in data["steps"] and "log.reconstructPar" in data["steps"], data["steps"]
    serial = _verdicts(local_cfd / "gen000/verdicts.csv")[ident]
    for key in ("H1", "H2"):
        assert data[key] == pytest.approx(float(serial[key]), rel=MPI_REL), (key, data, serial)


MPI_REL = 1e-3


def test_raising_evaluation_retried_then_failed_verdict(tmp_path):
    """Locally (no cluster needed): an evaluation that raises (here: its population file was
    damaged after it was bred; a bad config value would stop the study at load instead) is
    retried once (resources.retries 1) and then recorded as ``failed``; exit 0."""
    population = _results(tmp_path, "c") / "gen000/population.npz"
    _study(tmp_path, CFD, dict(os.environ), slurm=False, targets=(str(population.relative_to(tmp_path)),))
    population.write_bytes(population.read_bytes()[:64])
    text = _study(tmp_path, CFD, dict(os.environ), slurm=False, targets=("results/c/gen000/verdicts.csv",))
    assert text.count("Trying to restart job") == 4, text[-3000:]
    for ident, row in _verdicts(_results(tmp_path, "c") / "gen000/verdicts.csv").items():
        assert row["status"] == "failed" and "population.npz: cannot be read" in row["message"], row
        notes = (_results(tmp_path, "c") / f"gen000/eval/{ident}.attempts").read_text()
        assert re.search(
            r"attempt 1/3 .*raised StudyFileError.*\n.*attempt 2/3 .*started\n.*attempt 2/3 .*raised", notes
        ), notes


def _end_job_processes(wf: Path) -> list[str]:
    """End the Snakemake job processes (``--target-jobs ...``, working in ``wf``) that outlived their
    Slurm job; return their command lines.

    The local cluster tracks job processes by parentage (no cgroups): when the node is set
    DOWN, Slurm requeues the jobs and gives up their old steps, whose processes stay alive on
    this still-running machine where a real lost node would have died with them; a cancelled
    step's job process can escape in the same way.
    """
    root = str(wf.resolve())
    found = {}
    for d in Path("/proc").glob("[0-9]*"):
        try:
            cmd = (d / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
            cwd = os.readlink(d / "cwd")
        except OSError:
            continue
        if "--target-jobs" in cmd and (cwd == root or cwd.startswith(root + os.sep)):
            found[int(d.name)] = cmd
    for sig in (signal.SIGTERM, signal.SIGKILL):
        for pid in found:
            try:
                os.kill(pid, sig)
            except ProcessLookupError:
                pass
        if found:
            time.sleep(2)
    return list(found.values())


@pytest.fixture(autouse=True)
def _no_job_process_left(tmp_path):
    """Every Slurm study test ends the job processes its study left behind, and says so."""
    yield
    left = _end_job_processes(tmp_path)
    if left:
        print(
            f"\nended {len(left)} job process(es) that outlived their Slurm job: "
            + "; ".join(c.split(" --allowed-rules")[0].split("--target-jobs ")[-1] for c in left)
        )


@pytest.mark.cfd  # runs interFoam
def test_node_lost_mid_evaluation(slurm_env, local_cfd, tmp_path):
    """The node goes DOWN under a running evaluation: Slurm requeues the batch job itself
    (same job id, the plugin sees it PENDING again), the evaluation reruns, and the study
    gives the local results."""
    proc = _study(tmp_path, CFD, slurm_env, slurm=True, background=True)
    try:
        jobid, ident = _wait_running_evaluation(slurm_env, tmp_path, proc)
        run_cmd(
            ["scontrol", "update", "nodename=localhost", "state=down", "reason=sloshopt-node-loss-test"],
            slurm_env,
            check=True,
        )
        time.sleep(2)
        text = _finish(proc, tmp_path)
    finally:
        if "down" in run_cmd(["sinfo", "-h", "-N", "-o", "%T"], slurm_env).stdout:
            run_cmd(["scontrol", "update", "nodename=localhost", "state=resume"], slurm_env)
        if proc.poll() is None:
            proc.kill()
    assert len(_slurm_jobs(text)) == 4  # requeued by Slurm, not resubmitted
    notes = (_results(tmp_path, "c") / f"gen000/eval/{ident}.attempts").read_text()
    assert re.search(rf"attempt 1/3 \(.*job {jobid}\): terminated by signal 15", notes), notes
    assert re.search(rf"attempt 1/3 \(.*job {jobid}\): finished", notes), notes
    _cfd_equal(local_cfd, _results(tmp_path, "c"))
