"""The machine a study optimises for, kept beside its results, and the machine an export is for.

A study writes ``results/<study>/machine.json``: the machine of its config (R_w, theta_f, t_f, t_c,
tau: ``MotionParams``) and its curve grid (``n_points``).  ``export_machine`` gives the machine to
export a curve for: the study's, when the curve file lies in a study folder (the folder of
``machine.json`` or one to three levels below it: ``report/``, ``pareto/``, ``confirm/curves/``),
else a ``--config`` file's.  A ``--config`` whose machine differs from the study's is an error
naming the fields, and with neither there is no machine: the curve is never exported silently
for the schema's default machine.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, fields
from pathlib import Path

from ..curves.curve import CurveError
from ..curves.specs import resolve_spec
from ..physics.motion import MotionParams
from .export import motion_from_config
from .records import write_log

__all__ = [
    "MACHINE_FILE",
    "MACHINE_FORMAT",
    "Machine",
    "write_machine",
    "read_machine",
    "find_study_machine",
    "export_machine",
]

MACHINE_FILE = "machine.json"
MACHINE_FORMAT = "sloshopt-machine/1"
STUDY_DEPTH = 3
"""Folders above a curve file that may be its study folder (report/, pareto/, confirm/curves/)."""
_UNITS = {"R_w": "m", "theta_f": "rad", "t_f": "s", "t_c": "s", "tau": "s"}


@dataclass(frozen=True)
class Machine:
    """The machine of an export: motion parameters, the curve grid (points) and where they come from."""

    motion: MotionParams
    n_points: int
    source: str


def write_machine(path, *, study: str, motion: dict, n_points: int, log=None) -> Path:
    """Write a study's machine (``motion``: the ``MotionParams`` fields) as ``machine.json``; one line to ``log``."""
    machine = MotionParams(**motion)
    doc = {"format": MACHINE_FORMAT, "study": study, **machine.as_dict(), "n_points": int(n_points)}
    path = Path(path)
    path.write_text(json.dumps(doc, indent=1) + "\n")
    write_log(log, f"{path}: {_machine_text(machine, _UNITS)}, {int(n_points)} curve points")
    return path


def read_machine(path) -> Machine:
    """The machine of a ``machine.json``; CurveError naming the file when it is not one."""
    path = Path(path)
    try:
        doc = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise CurveError(f"{path}: unreadable machine file ({exc})") from exc
    if not isinstance(doc, dict) or doc.get("format") != MACHINE_FORMAT:
        raise CurveError(f"{path}: not a sloshopt machine file (format {MACHINE_FORMAT} expected)")
    try:
        motion = MotionParams(**{f.name: float(doc[f.name]) for f in fields(MotionParams)})
        return Machine(motion, int(doc["n_points"]), str(path))
    except (KeyError, TypeError, ValueError) as exc:
        raise CurveError(f"{path}: bad machine file ({exc})") from exc


def find_study_machine(curve_path) -> Path | None:
    """The ``machine.json`` of the study folder a curve file lies in (None: in no study folder)."""
    path = Path(curve_path)
    if not path.is_file():
        return None
    for folder in list(path.resolve().parents)[:STUDY_DEPTH]:
        if (folder / MACHINE_FILE).is_file():
            return folder / MACHINE_FILE
    return None


def _machine_text(motion: MotionParams, names) -> str:
    return ", ".join(f"{n} = {getattr(motion, n):g} {_UNITS[n]}" for n in names)


def _differing(study: Machine, given: Machine) -> list[str]:
    return [f.name for f in fields(MotionParams) if getattr(study.motion, f.name) != getattr(given.motion, f.name)]


def _config_machine(config_path) -> Machine:
    motion, config = motion_from_config(config_path)
    return Machine(motion, config["n_points"], str(config_path))


def export_machine(spec: str, config_path=None) -> Machine:
    """The machine to export the curve ``spec`` for: its study folder's, else ``config_path``'s.

    CurveError when there is neither (a SPEC that names no curve says so first), and when both are
    there and their machines differ (naming the fields and both values).
    """
    found = find_study_machine(spec)
    given = None if config_path is None else _config_machine(config_path)
    if found is None:
        if given is not None:
            return given
        resolve_spec(spec)  # a SPEC that is no curve says so, before the missing machine
        where = (
            f"a file in no study folder (no {MACHINE_FILE} in its folder or the {STUDY_DEPTH - 1} above)"
            if Path(spec).is_file()
            else "not a study's curve"
        )
        raise CurveError(
            f"{spec}: no machine to export it for ({where}); give it with --config CONFIGFILE "
            f"(config/config.yaml: the method's machine)"
        )
    study = read_machine(found)
    differing = [] if given is None else _differing(study, given)
    if differing:
        raise CurveError(
            f"{spec}: its study ({found.parent}) optimised it for {_machine_text(study.motion, differing)}, "
            f"but --config {config_path} gives {_machine_text(given.motion, differing)}; drop --config to export "
            f"it for the study's machine, or optimise a curve for the other machine"
        )
    return study
