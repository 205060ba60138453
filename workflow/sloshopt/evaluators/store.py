"""The store of CFD results: one interFoam run is never run twice.

A run is decided by its case's files as ``foam.case.write_case`` writes them (the acceleration
table of the curve's samples on the machine's motion, the bottle's castellated mesh and fill, the
liquid's properties, the mesh preset's step and Courant limits, the solver settings of the template),
by what the evaluator decides outside those files (the residual window ``t_r`` and the spacing of the
reported series), by the code that runs and reads it (``CODE_DIRS``) and by the OpenFOAM release.
``case_key`` hashes all of these (SHA-256): one key, one entry.

An entry is a directory ``<root>/<key[:2]>/<key>`` holding the result as a job writes it
(``result.json``, ``result.series.csv``) and, exactly, its h_max(t) arrays and the run's h_max at
every time step of the level monitors (``series.npz``: what a stop is found on).  It is written
under a temporary name in the same directory and renamed into place whole, so a reader never sees
a partial entry, and of two writers of one key both succeed (the second finds the first's entry and
drops its own): safe for concurrent jobs on one machine or on a cluster's shared file system.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import re
import shutil
import uuid
from collections.abc import Mapping
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..foam.case import CASE_JSON
from ..foam.environment import FoamNotFound, find_openfoam
from ..foam.levels import LevelSeries
from .base import MEASURED, Result, Status, read_result, write_result

__all__ = [
    "STORE_ENV",
    "DEFAULT_STORE",
    "CODE_DIRS",
    "STORED_NOTE",
    "StoredRun",
    "ResultStore",
    "case_key",
    "code_version",
    "solver_version",
    "store_dir",
    "storable",
]

logger = logging.getLogger(__name__)

_PACKAGE = Path(__file__).resolve().parents[1]
DEFAULT_STORE = _PACKAGE.parents[1] / ".sloshopt-store"
"""The checkout's store, shared by its studies and ``sloshopt evaluate``."""
STORE_ENV = "SLOSHOPT_STORE"
"""Environment variable naming the default store's directory (``off``: no store unless a config names one)."""
CODE_DIRS = (_PACKAGE / "foam", _PACKAGE / "evaluators")
"""The package's modules that write, run and read a case: their sources are the code version of a key."""
STORED_NOTE = "sloshopt-stored.txt"
"""The file of a case whose result was taken from the store: the key and the entry it came from."""
_GEOMETRY_PATHS = ("profile", "surface")
"""Fields of the case's geometry that name files (their content is keyed as ``profile_points``,
``surface_sha256`` and the mesh): left out of the key, so a moved bottle file keeps its runs."""


def store_dir(enabled: bool = True, path: str | Path | None = None) -> Path | None:
    """The store's directory: None when disabled, else ``path``, else ``$SLOSHOPT_STORE`` (``off``: None),
    else the checkout's ``DEFAULT_STORE``."""
    if not enabled:
        return None
    if path:
        return Path(path)
    env = os.environ.get(STORE_ENV, "").strip()
    if env.lower() == "off":
        return None
    return Path(env) if env else DEFAULT_STORE


@lru_cache(maxsize=4)
def code_version(dirs: tuple[Path, ...] = CODE_DIRS) -> str:
    """SHA-256 of the Python sources under ``dirs`` (each named by its directory's name and its path there,
    and its bytes)."""
    h = hashlib.sha256()
    for d in map(Path, dirs):
        for path in sorted(d.rglob("*.py")):
            _update(h, f"{d.name}/{path.relative_to(d).as_posix()}", path.read_bytes())
    return h.hexdigest()


@lru_cache(maxsize=1)
def solver_version() -> str:
    """The OpenFOAM release (``WM_PROJECT_VERSION`` of its ``etc/bashrc``, else the project tree's name);
    ``none`` without OpenFOAM (such a run fails and is never stored)."""
    try:
        project = find_openfoam().project_dir
    except FoamNotFound:
        return "none"
    try:
        found = re.search(r"WM_PROJECT_VERSION=(\S+)", (project / "etc" / "bashrc").read_text(errors="replace"))
    except OSError:
        found = None
    return found.group(1) if found else project.name


def case_key(case_dir: str | Path, *, outside: Mapping, code: str) -> str:
    """The key of the run of a freshly written case: SHA-256 of every file of ``case_dir`` (relative path
    and bytes; the geometry's file names left out of ``sloshopt-case.json``), of ``outside`` (what decides
    the result beyond the files: plain JSON data) and of ``code`` (``code_version``, ``solver_version``)."""
    case_dir = Path(case_dir)
    h = hashlib.sha256()
    _update(h, "outside", json.dumps({"code": code, **outside}, sort_keys=True).encode())
    for path in sorted(p for p in case_dir.rglob("*") if p.is_file()):
        rel = path.relative_to(case_dir).as_posix()
        _update(h, rel, _case_json_bytes(path) if rel == CASE_JSON else path.read_bytes())
    return h.hexdigest()


def _update(h, name: str, data: bytes) -> None:
    """Add one named item to the hash ``h``, its name and length first (no two item lists hash alike)."""
    h.update(name.encode() + b"\0" + len(data).to_bytes(8, "little"))
    h.update(data)


def _case_json_bytes(path: Path) -> bytes:
    """``sloshopt-case.json`` without the geometry's file names."""
    data = json.loads(path.read_text())
    data["geometry"] = {k: v for k, v in data.get("geometry", {}).items() if k not in _GEOMETRY_PATHS}
    return json.dumps(data, sort_keys=True).encode()


def storable(result: Result) -> bool:
    """Whether a run's result is kept: a finished run (``ok``, ``reached_top``) or a diverged one (the same
    inputs diverge again).  Not kept: ``stopped`` (a part of a run, decided by the known results),
    ``timeout`` (decided by the wall limit and the machine), ``failed`` (a tool, a file or the machine may
    fail only this once) and ``invalid`` (no run)."""
    return result.status in (*MEASURED, Status.DIVERGED)


@dataclass(frozen=True)
class StoredRun:
    """An entry read back: its ``key``, its ``result`` (series exact), the ``entry`` directory and the
    run's ``monitors`` (h_max at every time step; None when the run left none)."""

    key: str
    result: Result
    entry: Path
    monitors: LevelSeries | None


@dataclass(frozen=True)
class ResultStore:
    """The store under ``root`` (made on the first write)."""

    root: Path

    def entry(self, key: str) -> Path:
        """The directory of ``key``'s entry."""
        return Path(self.root) / key[:2] / key

    def get(self, key: str) -> StoredRun | None:
        """The entry of ``key``, or None when there is none (or it cannot be read: logged, a miss)."""
        entry = self.entry(key)
        if not entry.is_dir():
            return None
        try:
            result = read_result(entry / "result.json")
            with np.load(entry / "series.npz") as arrays:
                result.t, result.series = arrays["t"], arrays["series"]
                monitors = LevelSeries(arrays["monitor_t"], arrays["monitor_h"], {}) if "monitor_t" in arrays else None
        except (OSError, ValueError, KeyError) as exc:
            logger.warning("store entry %s cannot be read (%s): running the case", entry, exc)
            return None
        return StoredRun(key, result, entry, monitors)

    def put(self, key: str, result: Result, monitors: LevelSeries | None = None) -> bool:
        """Keep ``result`` and the run's ``monitors`` under ``key``; True when the entry is there after
        (written now or by another writer first), False when it could not be written (logged)."""
        entry = self.entry(key)
        if entry.is_dir():
            return True
        writing = entry.with_name(f".{key}.{os.getpid()}.{uuid.uuid4().hex[:8]}.writing")
        try:
            writing.mkdir(parents=True)
            write_result(result, writing / "result.json")
            steps = {} if monitors is None else {"monitor_t": monitors.t, "monitor_h": monitors.h}
            np.savez(writing / "series.npz", t=result.t, series=result.series, **steps)
            os.rename(writing, entry)
        except OSError as exc:
            shutil.rmtree(writing, ignore_errors=True)
            if entry.is_dir():  # another writer's entry came first: the same result
                return True
            logger.warning("could not keep the result in the store %s: %s", self.root, exc)
            return False
        return True
