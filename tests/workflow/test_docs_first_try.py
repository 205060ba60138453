"""The README's one-minute first try, as a user copies it: the study prints the progress line the README
shows, and the commands on its results run."""

import re
import shlex
from pathlib import Path

import pytest
from conftest import REPO, run_sloshopt, run_snakemake

README = (REPO / "README.md").read_text()


def _first_try_command() -> list[str]:
    """The ``--config`` items of the README's first-try study (the command that makes ``study=first``)."""
    line = next(ln for ln in README.splitlines() if "snakemake" in ln and "study=first" in ln)
    args = shlex.split(line)
    return args[args.index("--config") + 1 :]


def _shown_progress_line() -> str:
    blocks = [b.strip() for lang, b in re.findall(r"^```(\w*)\n(.*?)^```", README, re.S | re.M) if not lang]
    return next(b for b in blocks if b.startswith("generation"))


@pytest.fixture(scope="module")
def first_try(tmp_path_factory):
    work = tmp_path_factory.mktemp("first")
    proc = run_snakemake(work, "--cores", "2", "--config", *_first_try_command())
    return work, proc.stdout + proc.stderr


def test_the_first_try_prints_the_readme_s_last_line(first_try):
    _, printed = first_try
    lines = [ln.strip() for ln in printed.splitlines() if ln.strip().startswith("generation ")]
    assert lines, printed[-2000:]
    assert lines[-1] == _shown_progress_line()


def test_the_readme_s_commands_on_the_first_try_s_results_run(first_try, tmp_path):
    work, _ = first_try
    optimum = work / "results/first/report/optimum_curve.csv"
    shown = [ln.split("  #")[0] for ln in README.splitlines() if "results/first/" in ln and "sloshopt" in ln]
    assert shown
    for line in shown:
        args = [a.replace("results/first/", f"{work}/results/first/") for a in shlex.split(line)[1:]]
        args = [str(tmp_path / a) if a.endswith(".png") else a for a in args]
        proc = run_sloshopt(*args)
        assert proc.returncode == 0, proc.stderr
    # the study's optimum goes to the machine the study optimised for, with no --config
    proc = run_sloshopt("export", str(optimum), "--rate", "100")
    assert proc.returncode == 0, proc.stderr
    assert "theta_f = 0.35 rad, t_f = 0.45 s, t_c = 1.5 s" in proc.stdout.splitlines()[0]
    assert Path(work / "results/first/machine.json").is_file()
