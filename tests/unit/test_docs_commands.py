"""Every study command the README and the docs show is a valid study: its config (``config/config.yaml``, a
``--configfile`` the repository holds, then the ``--config`` fields, parsed as Snakemake parses them) passes
the same checks as when the workflow loads, so the first thing a user copies does not fail on its config."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest
import yaml
from sloshopt.optimize.optimum import check_optimum_config
from sloshopt.study.config import StudySettings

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
