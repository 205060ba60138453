"""Helpers and fixtures of the whole suite; the tiers are folders (unit, workflow, cfd, slurm), each
test marked with its folder's name, so ``-m`` selects what a folder holds."""

import csv
import os
import shutil
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pytest
from sloshopt.curves.universal import UNIVERSAL_PRESETS, universal_curve
from sloshopt.foam import DEFAULT_BOTTLE, PRESETS, TEMPLATE_DIR, RunControl, at_rest, write_case

MODIFIED_SINE = UNIVERSAL_PRESETS["modified-sine"]


@pytest.fixture(scope="session", autouse=True)
def no_result_store():
    """No test takes a CFD result from the checkout's store (a test that asserts a run must see one), nor
    any job or command it starts; the store's own tests name their store.  Session-wide, so module and
    session fixtures that run CFD are covered too."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("SLOSHOPT_STORE", "off")
        yield


@pytest.fixture
def rng():
    return np.random.default_rng(20261213)


@pytest.fixture(scope="session")
def preset_samples():
    """Samples (4, 4, DEFAULT_POINTS) of the four universal-cam presets."""
    return np.stack([universal_curve(b).samples for b in UNIVERSAL_PRESETS.values()])


def random_breakpoints(rng, count):
    """Random valid universal-cam vectors with interior breakpoints, (count, 6)."""
    out = np.sort(rng.uniform(0.02, 0.98, (count, 6)), axis=1)
    return out


REPO = Path(__file__).resolve().parents[1]
SNAKEMAKE = Path(sys.executable).with_name("snakemake")
SLOSHOPT = Path(sys.executable).with_name("sloshopt")
TIERS = ("unit", "workflow", "cfd", "slurm")


def pytest_collection_modifyitems(config, items):
    """Mark each test with its tier, the folder under tests/ that holds it."""
    tests = Path(__file__).resolve().parent
    for item in items:
        tier = Path(item.fspath).resolve().relative_to(tests).parts[0]
        if tier in TIERS:
            item.add_marker(getattr(pytest.mark, tier))


def run_sloshopt(*args):
    """The ``sloshopt`` command of this environment with ``args``: the finished process, output captured."""
    return subprocess.run([str(SLOSHOPT), *args], capture_output=True, text=True, timeout=300)


def write_box_stl(path: Path, a: float, b: float, height: float, shift=(0.0, 0.0, 0.0)) -> Path:
    """A closed box bottle of half-widths a (x) and b (y), m, from z = 0 to ``height`` (m), as a surface file."""
    import pyvista as pv  # the fields extra; the tests that call this skip without it

    box = pv.Box(bounds=(-a, a, -b, b, 0.0, height)).triangulate().translate(shift)
    box.save(str(path))
    return path


def run_snakemake(workdir, *args, check=True, timeout=600):
    """The repository's workflow through the real snakemake, run in ``workdir``."""
    cmd = [str(SNAKEMAKE), "--snakefile", str(REPO / "Snakefile"), "--directory", str(workdir), *args]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    if check and proc.returncode != 0:
        raise AssertionError(f"{' '.join(cmd)} failed:\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}")
    return proc


def read_csv(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


TEMPLATE_SETTINGS = (
    "system/controlDict",
    "system/fvSolution",
    "system/fvSchemes",
    "system/decomposeParDict",
    "system/setFieldsDict",
)
"""The template case's dictionaries of OpenFOAM settings, copied verbatim into every run."""


def write_at_rest_case(
    tmp_path,
    name="case",
    mesh="study",
    control=RunControl(end_time=0.8, write_interval=0.02, threads=2),
    template=TEMPLATE_DIR,
):
    """A case of the default bottle at rest written from ``template`` into ``tmp_path / name``: (case_dir, spec)."""
    case_dir = tmp_path / name
    spec = write_case(case_dir, DEFAULT_BOTTLE, PRESETS[mesh], at_rest(control.end_time), control, template=template)
    return case_dir, spec


# -- the one-node Slurm cluster (scripts/slurm/) ---------------------------------------

SCRIPTS = REPO / "scripts" / "slurm"
STATE_DIR = Path(os.environ.get("SLOSHOPT_SLURM_DIR", "/tmp/sloshopt-slurm"))
BINARIES = ("munged", "slurmctld", "slurmd", "sinfo", "sbatch", "srun", "squeue", "scontrol")


def _have_binary(binary: str) -> bool:
    return shutil.which(binary) is not None or os.access(f"/usr/sbin/{binary}", os.X_OK)


def loud_skip(request: pytest.FixtureRequest, reason: str) -> None:
    """Skip, and make sure the reason is seen even without -rs."""
    msg = f"SLURM TESTS SKIPPED: {reason}"
    reporter = request.config.pluginmanager.getplugin("terminalreporter")
    capman = request.config.pluginmanager.getplugin("capturemanager")
    if reporter is not None and capman is not None:
        with capman.global_and_fixture_disabled():
            reporter.write_line("")
            reporter.write_line(msg, red=True, bold=True)
    warnings.warn(msg, stacklevel=2)
    pytest.skip(msg)


def _cluster_running(env: dict) -> bool:
    if not (STATE_DIR / "run" / "slurmctld.pid").exists():
        return False
    r = subprocess.run(["scontrol", "ping"], env=env, capture_output=True, text=True, timeout=20)
    return r.returncode == 0 and "UP" in r.stdout


def run_cmd(cmd, env, timeout=60, cwd=None, check=False):
    """Run ``cmd`` with ``env``, output captured; with ``check`` an AssertionError shows both streams on failure."""
    r = subprocess.run(cmd, env=env, cwd=cwd, capture_output=True, text=True, timeout=timeout)
    if check and r.returncode != 0:
        raise AssertionError(f"{cmd} -> {r.returncode}\nstdout:\n{r.stdout}\nstderr:\n{r.stderr}")
    return r


@pytest.fixture(scope="module")
def slurm_env(request):
    """The environment of a running one-node cluster: started by scripts/slurm/start.sh for the module and
    stopped after it (left as found when it was already running); a loud skip without the binaries or root."""
    missing = [b for b in BINARIES if not _have_binary(b)]
    if missing:
        loud_skip(
            request,
            f"Slurm/munge binaries missing ({', '.join(missing)}); install them as root with scripts/slurm/install.sh",
        )
    if os.geteuid() != 0:
        loud_skip(request, "scripts/slurm/start.sh must run as root (daemons, /etc/slurm)")

    env = dict(os.environ)
    env["PATH"] = env.get("PATH", "") + ":/usr/sbin:/sbin"
    env["SLOSHOPT_SLURM_DIR"] = str(STATE_DIR)
    env["SLURM_CONF"] = str(STATE_DIR / "slurm.conf")

    was_running = _cluster_running(env)
    t0 = time.monotonic()
    r = run_cmd(["bash", str(SCRIPTS / "start.sh")], env, timeout=90)
    elapsed = time.monotonic() - t0
    assert r.returncode == 0, f"start.sh failed ({r.returncode}):\n{r.stdout}\n{r.stderr}"
    print(f"start.sh took {elapsed:.2f} s (cluster was {'already' if was_running else 'not'} running)")
    try:
        yield env
    finally:
        if not was_running:
            s = run_cmd(["bash", str(SCRIPTS / "stop.sh")], env, timeout=120)
            assert s.returncode == 0, f"stop.sh failed:\n{s.stdout}\n{s.stderr}"


# -- the suite leaves no process running -----------------------------------------------

SESSION_MARK = "SLOSHOPT_TEST_SESSION"
"""Environment variable every process the test session starts inherits (value: pytest's pid)."""
LEFTOVER_NAMES = (
    "interFoam",
    "blockMesh",
    "topoSet",
    "subsetMesh",
    "setFields",
    "decomposePar",
    "reconstructPar",
    "mpirun",
    "orted",
    "snakemake",
    "slurmstepd",
    "sbatch",
    "srun",
    "setpriv",
)
LEFTOVER_GRACE_S = 10.0
"""How long the session waits for stopping processes (daemons of fixtures) before it fails."""


def require_interfoam() -> None:
    """Skip a CFD test, saying so loudly, where interFoam cannot be installed."""
    from sloshopt.foam import INSTALL_HINT, have_interfoam

    if not have_interfoam():
        msg = f"\n\n*** SKIPPING CFD TESTS: interFoam is not installed; {INSTALL_HINT} ***\n"
        print(msg)
        pytest.skip(msg.strip())


@pytest.fixture
def foam():
    """Skip, saying why, where interFoam cannot be installed."""
    from sloshopt.foam import INSTALL_HINT, have_interfoam

    if not have_interfoam():
        pytest.skip(f"interFoam is not installed; {INSTALL_HINT}")


@pytest.fixture(scope="session")
def default_bottle_stl(tmp_path_factory):
    """The built-in bottle lofted into an STL through the default profile's rows, 360 facets around."""
    from sloshopt.foam import DEFAULT_BOTTLE
    from sloshopt.foam.geometry import read_profile
    from sloshopt.foam.loft import loft, write_surface

    profile = read_profile(
        Path(__file__).resolve().parents[1] / "cases/profiles/default_bottle.csv", DEFAULT_BOTTLE.rest_level
    )
    z, r = np.asarray(profile.profile_points).T
    return write_surface(tmp_path_factory.mktemp("surfaces") / "default.stl", *loft(z, r, r, 2.0, n_phi=360))


def subset_cells(result) -> int:
    """The cells topoSet kept for a CFD result, from its case's log.subsetMesh.gz."""
    import gzip
    import re

    log = gzip.decompress((Path(result.info.case_dir) / "log.subsetMesh.gz").read_bytes()).decode()
    return int(re.search(r"Subset (\d+) of \d+ cells", log).group(1))


def smoke_run(geometry, work_dir, motion=None):
    """The modified sine on ``geometry``, CFD on the smoke mesh (the default motion unless given)."""
    from sloshopt.curves.standard import standard_curve
    from sloshopt.evaluators.cfd import CFDEvaluator, CFDSettings

    extra = {} if motion is None else {"motion": motion}
    settings = CFDSettings(mesh="smoke", geometry=geometry, work_dir=work_dir, **extra)
    return CFDEvaluator(settings).evaluate([standard_curve("modified-sine")])[0]


def assert_bottle_refused(path, rest: float, words: str, tmp_path, capsys):
    """``evaluate --bottle path --rest-level rest`` exits 2 with one stderr line naming the file and holding
    ``words``, before any case or result is written."""
    from sloshopt.cli import main

    out = tmp_path / "out"
    code = main(
        [
            "evaluate",
            "modified-sine",
            "--evaluator",
            "cfd",
            "--mesh",
            "smoke",
            "--bottle",
            str(path),
            "--rest-level",
            str(rest),
            "--out",
            str(out),
        ]
    )
    err = capsys.readouterr().err
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert str(path) in lines[0] and words in lines[0], lines[0]
    assert not out.exists(), "a case or result was written for a bad bottle"


def pytest_sessionstart(session):
    os.environ[SESSION_MARK] = str(os.getpid())


def _ours(pid: int, basetemp: str) -> str | None:
    """The process's command line when this session started it (marked environment, or cwd
    or command line under the session's tmp dir) and it is one of LEFTOVER_NAMES."""
    d = Path("/proc", str(pid))
    try:
        cmdline = (d / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace").strip()
        stat = (d / "stat").read_text()
        if stat.rsplit(")", 1)[1].split()[0] == "Z":
            return None
        name = stat[stat.index("(") + 1 : stat.rindex(")")]
        if name not in LEFTOVER_NAMES and not any(n in cmdline for n in LEFTOVER_NAMES):
            return None
        mark = f"{SESSION_MARK}={os.getpid()}".encode() in (d / "environ").read_bytes().split(b"\0")
        cwd = os.readlink(d / "cwd")
    except (OSError, ValueError):
        return None
    return cmdline if mark or cwd.startswith(basetemp) or basetemp in cmdline else None


def _leftovers(basetemp: str) -> dict[int, str]:
    me = os.getpid()
    found = {}
    for d in Path("/proc").glob("[0-9]*"):
        pid = int(d.name)
        if pid != me and (cmd := _ours(pid, basetemp)):
            found[pid] = cmd
    return found


def pytest_sessionfinish(session, exitstatus):
    """Fail the run, loudly, when a test left a solver, a workflow or a job process running
    (then kill those, so none outlives the run)."""
    factory = getattr(session.config, "_tmp_path_factory", None)
    basetemp = str(factory.getbasetemp().resolve()) if factory is not None and factory._basetemp else "\0"
    deadline = time.monotonic() + LEFTOVER_GRACE_S
    while (left := _leftovers(basetemp)) and time.monotonic() < deadline:
        time.sleep(0.5)
    if not left:
        return
    lines = "\n".join(f"  pid {pid}: {cmd[:200]}" for pid, cmd in sorted(left.items()))
    sys.stderr.write(f"\n\n*** THE TEST SUITE LEFT {len(left)} PROCESS(ES) RUNNING (now killed):\n{lines}\n\n")
    for pid in left:
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    session.exitstatus = pytest.ExitCode.TESTS_FAILED
