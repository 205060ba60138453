"""Find the installed OpenFOAM and build the environment its tools run in.

Debian's ``openfoam`` package (OpenFOAM.com v1912) puts the tools in /usr/bin
and the project tree (``etc/controlDict``, ``etc/bashrc``) elsewhere; every
tool stops with "Could not find mandatory etc entry" unless WM_PROJECT_DIR
points at that tree.  We locate the tree from ``etc/bashrc`` (asking dpkg
first, then searching the usual install prefixes), never from a guessed
fixed path, and do not source the bashrc (noisy and adds nothing here).
"""

from __future__ import annotations

import glob
import os
import shutil
import subprocess
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

__all__ = ["FoamNotFound", "FoamInstallation", "find_openfoam", "foam_env", "have_interfoam", "INSTALL_HINT"]

INSTALL_HINT = (
    "install it with `scripts/install-openfoam.sh` (Debian/Ubuntu: `apt-get install openfoam`, "
    "which gives OpenFOAM.com v1912 on Debian 12)"
)

_SEARCH_GLOBS = (
    "/usr/lib/openfoam*/etc/bashrc",
    "/usr/lib/openfoam/*/etc/bashrc",
    "/usr/share/openfoam*/etc/bashrc",
    "/opt/openfoam*/etc/bashrc",
    "/usr/local/openfoam*/etc/bashrc",
)


class FoamNotFound(RuntimeError):
    """interFoam or the OpenFOAM project tree is missing."""


@dataclass(frozen=True)
class FoamInstallation:
    """Where OpenFOAM lives: ``project_dir`` holds ``etc/bashrc`` and ``etc/controlDict``."""

    project_dir: Path
    bin_dir: Path


def _from_dpkg() -> list[Path]:
    if shutil.which("dpkg") is None:
        return []
    try:
        out = subprocess.run(["dpkg", "-L", "openfoam"], capture_output=True, text=True, timeout=30).stdout
    except (OSError, subprocess.SubprocessError):
        return []
    return [Path(line.strip()) for line in out.splitlines() if line.strip().endswith("/etc/bashrc")]


def _candidates() -> list[Path]:
    found: list[Path] = []
    env_dir = os.environ.get("WM_PROJECT_DIR")
    if env_dir:
        found.append(Path(env_dir) / "etc" / "bashrc")
    found += _from_dpkg()
    for pattern in _SEARCH_GLOBS:
        found += [Path(p) for p in sorted(glob.glob(pattern))]
    return found


@lru_cache(maxsize=1)
def find_openfoam() -> FoamInstallation:
    """Locate interFoam and the project tree, or raise ``FoamNotFound`` with an install hint."""
    interfoam = shutil.which("interFoam")
    if interfoam is None:
        raise FoamNotFound(f"interFoam is not on PATH: OpenFOAM is not installed; {INSTALL_HINT}")
    for bashrc in _candidates():
        if bashrc.is_file() and (bashrc.parent / "controlDict").is_file():
            project = bashrc.parent.parent
            return FoamInstallation(project, Path(interfoam).parent)
    raise FoamNotFound(
        "interFoam found at " + interfoam + " but no OpenFOAM project tree (etc/bashrc next to etc/controlDict) "
        "was found via dpkg, $WM_PROJECT_DIR or " + ", ".join(_SEARCH_GLOBS) + "; set WM_PROJECT_DIR to it"
    )


def have_interfoam() -> bool:
    """True when ``find_openfoam`` succeeds."""
    try:
        find_openfoam()
    except FoamNotFound:
        return False
    return True


def foam_env(base: dict | None = None) -> dict:
    """Environment for OpenFOAM subprocesses: WM_PROJECT_DIR set, mpirun allowed as root."""
    inst = find_openfoam()
    env = dict(os.environ if base is None else base)
    env["WM_PROJECT_DIR"] = str(inst.project_dir)
    env.setdefault("WM_PROJECT", "OpenFOAM")
    env["PATH"] = str(inst.bin_dir) + os.pathsep + env.get("PATH", "")
    # Open MPI refuses to start as root without these (containers run as root).
    env["OMPI_ALLOW_RUN_AS_ROOT"] = "1"
    env["OMPI_ALLOW_RUN_AS_ROOT_CONFIRM"] = "1"
    # One thread per rank: the cores are shared with other evaluations.
    env["OMP_NUM_THREADS"] = "1"
    return env
