"""What the benchmark scripts share: the result tables read and written, and a study run with Snakemake.

A script in a folder of ``benchmarks/`` imports it after putting ``benchmarks/`` on its path::

    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/common.py
    from common import ROOT, read_csv  # noqa: E402

Importing it also puts the repository's ``workflow/`` first on the path, so that ``sloshopt`` is this
tree's package.
"""

from __future__ import annotations

import csv
import json
import subprocess
import sys
import time
from collections.abc import Iterable, Sequence
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"
SNAKEFILE = ROOT / "Snakefile"

if str(ROOT / "workflow") not in sys.path:
    sys.path.insert(0, str(ROOT / "workflow"))


def study_settings(configfile: Path):
    """``StudySettings`` of ``configfile`` over config/config.yaml, merged as Snakemake's ``--configfile`` does."""
    import yaml
    from sloshopt.study.config import StudySettings
    from snakemake.utils import update_config

    config = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    update_config(config, yaml.safe_load(configfile.read_text()) or {})
    return StudySettings.from_config(config)


def read_csv(path: Path) -> list[dict]:
    """The rows of a CSV file with a header, as dicts of strings."""
    with Path(path).open(newline="") as fh:
        return list(csv.DictReader(fh))


def write_csv(path: Path, columns: Sequence[str], rows: Iterable[dict]) -> None:
    """``rows`` (dicts: a missing key is an empty cell) under the header ``columns``, replacing ``path``."""
    with Path(path).open("w", newline="") as fh:
        writer = csv.DictWriter(fh, columns)
        writer.writeheader()
        writer.writerows(rows)


def write_rows(path: Path, header: Sequence[str], rows: Iterable[Sequence]) -> None:
    """``rows`` (sequences, in the order of ``header``) under ``header``, replacing ``path``."""
    with Path(path).open("w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(header)
        writer.writerows(rows)


def append_csv(path: Path, columns: Sequence[str], rows: Iterable[dict]) -> None:
    """``rows`` added at the end of ``path``; the header ``columns`` first when the file is new."""
    new = not Path(path).exists()
    with Path(path).open("a", newline="") as fh:
        writer = csv.DictWriter(fh, columns)
        if new:
            writer.writeheader()
        writer.writerows(rows)


def write_json(path: Path, data, indent: int | None = 2) -> None:
    """``data`` as JSON (``indent`` spaces a level; None: one line), ending in a newline."""
    Path(path).write_text(json.dumps(data, indent=indent) + "\n")


def snakemake_command(
    config: Sequence[str] = (), *, cores: int | None = 2, options: Sequence[str] = (), directory: Path | None = None
) -> list[str]:
    """The command line of a study: ``python -m snakemake``.

    Parameters
    ----------
    config : the ``--config`` items, ``key=value`` (none: no ``--config``).
    cores : ``--cores`` (None: none given, e.g. when a profile says how jobs run).
    options : more Snakemake options, after ``--cores`` (``--rerun-incomplete``, ``--configfile FILE``, ...).
    directory : run the repository's own ``Snakefile`` in this folder (``--snakefile``, ``--directory``);
        None: the ``Snakefile`` of the folder the command runs in (a copy of the repository).
    """
    cmd = [sys.executable, "-m", "snakemake"]
    if directory is not None:
        cmd += ["--snakefile", str(SNAKEFILE), "--directory", str(directory)]
    if cores is not None:
        cmd += ["--cores", str(cores)]
    cmd += options
    if config:
        cmd += ["--config", *config]
    return cmd


def run_logged(cmd: Sequence[str], *, cwd: Path, log: Path) -> float:
    """Run ``cmd`` in ``cwd`` with its output added to ``log`` after a ``$ command`` line; the wall time, s.

    Raises ``subprocess.CalledProcessError`` when it fails.
    """
    t0 = time.monotonic()
    with Path(log).open("a") as fh:
        fh.write(f"$ {' '.join(cmd)}\n")
        fh.flush()
        subprocess.run(cmd, cwd=cwd, stdout=fh, stderr=subprocess.STDOUT, check=True)
    return time.monotonic() - t0
