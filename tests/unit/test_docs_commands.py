"""What the README and the docs tell a user to run works as shown.

- Every study command is a valid study: its config (``config/config.yaml``, a ``--configfile`` the repository
  holds, then the ``--config`` fields, parsed as Snakemake parses them) passes the same checks as when the
  workflow loads, so the first thing a user copies does not fail on its config.
- Every ``sloshopt`` command that finishes in seconds runs and exits 0: in a scratch folder, with the
  repository's files it names, a study folder's files taken from the committed default study
  (``benchmarks/results/cfd_study/screened/``), and ``-o`` written to the scratch folder.  Left out, each for
  a stated reason: CFD runs, the user's own files, the first try's results (``tests/workflow``) and the
  1000-run Section IV (its numbers are checked against its result file in ``test_docs.py``).
- A printed example output is what its command prints: the progress line of ``docs/study.md`` is the
  default study's generation in its committed ``history.csv``.
"""

from __future__ import annotations

import csv
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from sloshopt.optimize.optimum import check_optimum_config
from sloshopt.study.config import StudySettings
from sloshopt.study.steps import progress_line

ROOT = Path(__file__).resolve().parents[2]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md")), ROOT / "config" / "config.yaml"]


def study_commands(text: str) -> list[str]:
    """Every ``snakemake`` command line of ``text`` (continuation lines joined; a config file's comments too),
    without the report-only and lint runs."""
    joined = re.sub(r"\\\n\s*", " ", text)
    lines = [line.lstrip("# ").strip() for line in joined.splitlines()]
    return [
        line[line.index("snakemake") :].split("  #")[0]
        for line in lines
        if re.match(r"(\.venv/bin/)?snakemake\s", line) and "--report" not in line and "--lint" not in line
    ]


def shown_file(page_text: str, name: str) -> str | None:
    """The YAML block of a page that shows the config file ``name`` (its first line ``# name``)."""
    found = re.search(rf"```yaml\n# {re.escape(name)}\n(.*?)```", page_text, re.S)
    return found.group(1) if found else None


def command_config(command: str, page_text: str = "") -> dict | None:
    """The config a command runs: ``config/config.yaml``, then a ``--configfile`` the repository holds or the
    page shows, then the ``--config`` fields (None when it names the user's own file)."""
    args = shlex.split(command)
    config = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    if "--configfile" in args:
        name = args[args.index("--configfile") + 1]
        text = (ROOT / name).read_text() if (ROOT / name).is_file() else shown_file(page_text, name)
        if text is None:
            return None
        config = {**config, **yaml.safe_load(text)}
    if "--config" in args:
        for item in args[args.index("--config") + 1 :]:
            if item.startswith("-"):
                break
            key, _, value = item.partition("=")
            config[key] = yaml.safe_load(value)  # Snakemake reads each value as YAML
    return config


SHOWN = [(page, c) for page in PAGES for c in study_commands(page.read_text())]
COMMANDS = [(page, c) for page, c in SHOWN if command_config(c, page.read_text()) is not None]


def test_the_pages_show_study_commands():
    assert len(COMMANDS) >= 8
    assert any("population=4" in c for _, c in COMMANDS)  # the one-node Slurm example
    # what is left out names the user's own config file
    assert {shlex.split(c)[shlex.split(c).index("--configfile") + 1] for p, c in SHOWN if (p, c) not in COMMANDS} <= {
        "mine.yaml"
    }


@pytest.mark.parametrize("page, command", COMMANDS, ids=[f"{p.name}:{c[:60]}" for p, c in COMMANDS])
def test_a_shown_study_command_has_a_valid_config(page, command):
    settings = StudySettings.from_config(command_config(command, page.read_text()))
    check_optimum_config(settings.optimum)
    assert settings.loop_budget > 0


def test_a_bad_shown_config_would_fail():
    """The check catches what a user would meet: a population that cannot hold the confirmation's curves."""
    bad = command_config(".venv/bin/snakemake --config evaluator=cfd generations=2 population=4")
    with pytest.raises(ValueError, match="confirm.count"):
        StudySettings.from_config(bad)


# --- the sloshopt commands --------------------------------------------------------------------

SLOSHOPT = Path(sys.executable).with_name("sloshopt")
DOC_PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
COMMITTED_STUDY = "benchmarks/results/cfd_study/screened/"
STUDY_FOLDERS = ("results/cfd-screened/", "results/mystudy/")
"""A study's folder in the commands: the committed default study stands in for it."""
USER_FILES = {"mine.csv", "mine.yaml", "my-study.yaml"}
OUTPUT_OPTIONS = {"-o", "--output", "--out"}


def cli_commands(text: str) -> list[str]:
    """Every ``.venv/bin/sloshopt`` command of a page, in code blocks or code spans, without its comment."""
    joined = re.sub(r"\\\n\s*", " ", text)
    found = re.findall(r"(?:^|`)(\.venv/bin/sloshopt [^`\n]*)", joined, re.M)
    return [re.split(r"\s+#", c)[0].strip() for c in found]


def left_out(command: str) -> str | None:
    """Why a shown command is not run here (None: it runs in seconds)."""
    args = shlex.split(command)
    if "cfd" in args or "--render" in args:
        return "CFD"
    if USER_FILES & set(args):
        return "the user's own file"
    if any(a.startswith("results/first/") for a in args):
        return "the first try's results (tests/workflow)"
    if "paper-section4" in args:
        return "1000 runs (section4.csv)"
    return None


def runnable(command: str, scratch: Path) -> list[str]:
    """The command's argv: the repository's files by absolute path, outputs in ``scratch``."""
    args = shlex.split(command)[1:]
    out = [str(SLOSHOPT)]
    for before, arg in zip(["", *args], args):
        for folder in STUDY_FOLDERS:
            arg = arg.replace(folder, COMMITTED_STUDY)
        if before in OUTPUT_OPTIONS:
            arg = str(scratch / Path(arg).name)
        elif (ROOT / arg).exists() and not arg.startswith("-"):
            arg = str(ROOT / arg)
        out.append(arg)
    return out


SHOWN_CLI = [(page, c) for page in DOC_PAGES for c in cli_commands(page.read_text())]
RUN_CLI = sorted({c for _, c in SHOWN_CLI if left_out(c) is None})


def test_the_pages_show_sloshopt_commands():
    assert len(RUN_CLI) >= 8
    assert {c.split()[1] for c in RUN_CLI} >= {"curves", "evaluate", "export", "plot"}
    assert any(COMMITTED_STUDY not in c and "export" in c and "results/" in c for c in RUN_CLI)


@pytest.mark.parametrize("command", RUN_CLI, ids=[c[15:75] for c in RUN_CLI])
def test_a_shown_sloshopt_command_runs(command, tmp_path, monkeypatch, capsys):
    """In this process (``cli.main``, what the ``sloshopt`` script calls): seconds, not an interpreter each."""
    from sloshopt.cli import main

    argv = runnable(command, tmp_path)
    monkeypatch.chdir(tmp_path)
    code = main(argv[1:])
    out, err = capsys.readouterr()
    assert code == 0, f"{command}: exit {code}\n{err[-2000:]}"
    written = [argv[k + 1] for k, a in enumerate(argv[:-1]) if a in OUTPUT_OPTIONS]
    assert all(Path(p).stat().st_size > 0 for p in written), command
    assert out or written, f"{command}: printed nothing and wrote nothing"


def test_the_sloshopt_script_runs_a_shown_command(tmp_path):
    """The installed script itself, once: the README's export of the default study's optimum."""
    command = next(c for c in RUN_CLI if "export results/cfd-screened/" in c)
    proc = subprocess.run(runnable(command, tmp_path), capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "theta_f = 0.35 rad, t_f = 0.45 s, t_c = 1.5 s" in (tmp_path / "motion.csv").read_text().splitlines()[0]


# --- printed example outputs ------------------------------------------------------------------


def printed_blocks(text: str) -> list[str]:
    """The fenced blocks without a language: what a command prints."""
    return [b.strip("\n") for lang, b in re.findall(r"^```(\w*)\n(.*?)^```", text, re.S | re.M) if not lang]


def _history_summary(row: dict) -> dict:
    """A ``history.csv`` row as the generation's summary the progress line is printed from."""

    def number(key):
        return float(row[key]) if row.get(key) not in (None, "") else None

    keys = ("best_H1", "best_H2", "hypervolume", "solver_s", "solver_saved_s", "model_rho_H1", "model_rho_H2")
    counts = ("generation", "evaluations", "budget", "stopped_runs")
    return {**{k: number(k) for k in keys}, **{k: int(row[k]) for k in counts}, "units": row["units"]}


def test_the_study_page_progress_line_is_the_default_study_s():
    lines = [b for b in printed_blocks((ROOT / "docs" / "study.md").read_text()) if b.startswith("generation")]
    assert len(lines) == 1
    generation = int(lines[0].split()[1])
    with open(ROOT / "benchmarks/results/cfd_study/screened/history.csv", newline="") as fh:
        row = next(r for r in csv.DictReader(fh) if int(r["generation"]) == generation)
    assert lines[0] == progress_line(_history_summary(row))
