"""A free decay of the first sloshing mode in interFoam: how much the mesh and time step damp it.

A cylinder (default R = h = 25 mm, the default bottle's body and fill) is given one smooth
lateral pulse of acceleration half a first-mode period long, then left alone.  The first
mode's share of the wall level, its cos(theta) component around the wall (the level at
every wall face projected on cos theta: the symmetric and other azimuthal modes drop out),
rings down; a damped cosine fitted to it from one period after the pulse gives the
frequency and damping ratio, to compare with the viscous estimate
(``physics.damping.viscous_damping``) and the first mode (``physics.spectra``).
"""

from __future__ import annotations

import shutil
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..physics.liquid import WATER, Liquid
from ..physics.spectra import DampedCosine, cylinder_mode_frequency, fit_damped_cosine
from .acceleration import pulse
from .case import RunControl, write_case
from .geometry import BottleGeometry, cylinder
from .levels import wall_face_levels
from .mesh import MeshPreset, preset
from .run import run_case

__all__ = ["FreeDecay", "free_decay"]


@dataclass(frozen=True)
class FreeDecay:
    """One free-decay run: ``mesh`` (name), ``cells``, ``step_s`` (the solver's mean time step over
    the fitted window, s: the monitors write every step), ``t`` (m,) s and ``wall`` (m,) m (the
    cos(theta) amplitude of the wall level),
    ``fit`` (from ``fit_from_s``), ``theory_hz`` (the first mode, linear potential flow),
    ``solver_s`` (interFoam wall seconds)."""

    mesh: str
    cells: int
    step_s: float
    t: np.ndarray
    wall: np.ndarray
    fit: DampedCosine
    fit_from_s: float
    theory_hz: float
    solver_s: float


def free_decay(
    work_dir: str | Path,
    mesh: str | MeshPreset = "smoke",
    geometry: BottleGeometry | None = None,
    accel: float = 0.5,
    periods: float = 9.0,
    keep: bool = False,
    liquid: Liquid = WATER,
) -> FreeDecay:
    """Run the free decay in ``work_dir`` (made anew) on ``mesh`` (a preset or a ``MeshPreset``, e.g.
    ``preset("study").with_step_divided(2)``); ``accel`` (m/s^2): the pulse's peak, small
    enough for linear sloshing; ``periods``: of the first mode, simulated after the pulse; ``liquid``:
    the cylinder's (``physics.liquid``).

    Raises RuntimeError when interFoam does not finish.
    """
    geometry = geometry or cylinder()
    mesh = preset(mesh)
    R, h = geometry.body_radius, geometry.rest_level
    f1 = cylinder_mode_frequency(R, h)
    duration = 0.5 / f1
    t_end = duration + periods / f1
    work_dir = Path(work_dir)
    if work_dir.exists():
        shutil.rmtree(work_dir)
    control = RunControl(end_time=round(t_end, 4))
    spec = write_case(work_dir, geometry, mesh, pulse(accel, duration, t_end), control, liquid=liquid)
    outcome = run_case(work_dir, wall_limit_s=7200, progress=None)
    if outcome.status != "ok":
        raise RuntimeError(f"free decay on {mesh.name}: {outcome.status}: {outcome.message}")
    t, xy, rise = wall_face_levels(work_dir, spec)
    cos = xy[:, 0] / np.hypot(xy[:, 0], xy[:, 1])
    wall = rise @ cos / np.sum(cos**2)
    fit_from = duration + 1.0 / f1
    step = float(np.mean(np.diff(t[t >= fit_from])))  # the monitors write every time step
    result = FreeDecay(
        mesh.name,
        spec.cells,
        step,
        t,
        wall,
        fit_damped_cosine(t, wall, fit_from),
        fit_from,
        f1,
        outcome.steps.get("log.interFoam", float("nan")),
    )
    if not keep:
        shutil.rmtree(work_dir, ignore_errors=True)
    return result
