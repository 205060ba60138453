"""What the case's numerics do to H1 and H2: time scheme, time step and Courant limits, on one mesh.

Each variant writes the evaluator's case for a standard curve on the default
bottle (``cells`` across the body radius; ``--small``: the cylinder R = h = 25 mm
at theta_f = 0.01 rad, where linear theory holds and the free residual wave
keeps its amplitude), then changes the named entries of its dictionaries, runs it serially and
records H1, H2, the time steps taken
and the wall time in ``benchmarks/results/cfd_numerics.csv`` (one row per run,
appended as soon as it ends; a (curve, cells, variant) already there is not run
again).  The h_max(t) series go to ``benchmarks/results/cfd_numerics/``.

    .venv/bin/python benchmarks/validation/cfd_numerics.py [--curve modified-sine|CURVE.csv] [--cells 15] [--small]
        [--variants euler euler-dt0.6ms cn0.9 cn0.9-dt0.6ms backward cn0.9-outer2 cn0.9-predictor
                    cn0.9-slip euler-alpha-subcycles3 euler-linear-momentum
                    euler-lust-momentum euler-calpha2 euler-calpha0.5 ... (VARIANTS below;
                    the euler-calpha2-gamg* ones change the case as shipped now)]
        [--work-dir DIR]
    .venv/bin/python benchmarks/validation/cfd_numerics.py --plot     # cfd_numerics.png from the recorded series

``load`` is the 1-minute load average when the run started (2 cores: above 1.5,
wall times are upper bounds).  Each variant changes the case as shipped when its row
was taken: rows before the case took cAlpha 2, p_rgh by GAMG and the level at the wall
(``sloshopt.foam.levels``) were taken with cAlpha 1, PCG and the column levels.
"""

from __future__ import annotations

import argparse
import math
import os
import re
import shutil
import sys
import time
from pathlib import Path

import numpy as np
from sloshopt.curves.specs import resolve_spec
from sloshopt.curves.standard import standard_curve
from sloshopt.foam import DEFAULT_BOTTLE, INSTALL_HINT, acceleration, cylinder, have_interfoam, levels
from sloshopt.foam.case import RunControl, write_case
from sloshopt.foam.mesh import MeshPreset
from sloshopt.foam.run import run_case
from sloshopt.physics.modal import CylinderModel, linear_levels
from sloshopt.physics.motion import MotionParams

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/common.py
from common import RESULTS, append_csv, read_csv  # noqa: E402

FIELDS = (
    "case",
    "curve",
    "cells_per_radius",
    "variant",
    "ddt",
    "max_co",
    "max_delta_t_s",
    "cells",
    "status",
    "H1_mm",
    "H2_mm",
    "steps",
    "median_dt_s",
    "wall_time_s",
    "load",
    "H1_linear_mm",
    "H2_linear_mm",
)

# name: (ddtSchemes entries, maxCo = maxAlphaCo (or the pair), maxDeltaT cap in s or None for the
#        preset's capillary cap,
#        entries changed in fvSolution (PIMPLE or the alpha solver), divSchemes entries changed in fvSchemes)
VARIANTS = {
    "euler": ("default Euler;", 0.5, None, {}),
    "euler-dt0.6ms": ("default Euler;", 0.5, 6e-4, {}),
    "cn0.9": ("default CrankNicolson 0.9;", 0.5, None, {}),
    "cn0.9-dt0.6ms": ("default CrankNicolson 0.9;", 0.5, 6e-4, {}),
    "backward": ("default backward; ddt(alpha) Euler;", 0.5, None, {}),  # MULES takes only Euler or CN
    "cn0.9-outer2": ("default CrankNicolson 0.9;", 0.5, None, {"nOuterCorrectors": "2"}),
    "cn0.9-predictor": ("default CrankNicolson 0.9;", 0.5, None, {"momentumPredictor": "yes"}),
    "cn0.9-slip": ("default CrankNicolson 0.9;", 0.5, None, {}),  # and free-slip bottle walls
    "euler-alpha-subcycles3": ("default Euler;", 0.5, None, {"nAlphaSubCycles": "3"}),
    "euler-linear-momentum": ("default Euler;", 0.5, None, {}, {"div(rhoPhi,U)": "Gauss linear"}),
    "euler-lust-momentum": ("default Euler;", 0.5, None, {}, {"div(rhoPhi,U)": "Gauss LUST grad(U)"}),
    "euler-calpha2": ("default Euler;", 0.5, None, {"cAlpha": "2"}),
    "euler-calpha0.5": ("default Euler;", 0.5, None, {"cAlpha": "0.5"}),
    # p_rgh by GAMG when PCG was shipped; now GAMG is
    "euler-calpha2-gamg": ("default Euler;", 0.5, None, {"cAlpha": "2"}),
    "euler-calpha2-gamg-ncorr2": ("default Euler;", 0.5, None, {"cAlpha": "2", "nCorrectors": "2"}),
    "euler-calpha2-gamg-co1": ("default Euler;", (1.0, 0.5), None, {"cAlpha": "2"}),  # maxCo 1, maxAlphaCo 0.5
    "euler-calpha2-gamg-co0.7": ("default Euler;", (0.7, 0.5), None, {"cAlpha": "2"}),  # maxCo 0.7, maxAlphaCo 0.5
    "euler-calpha2-gamg-dt0.6ms": ("default Euler;", 0.5, 6e-4, {"cAlpha": "2"}),  # the shipped case at a 0.6 ms step
    # the shipped case with its step capped at 1.2 and 0.3 ms: with 0.6 ms, a step series in a ratio of 2
    "euler-calpha2-gamg-dt1.2ms": ("default Euler;", 0.5, 1.2e-3, {"cAlpha": "2"}),
    "euler-calpha2-gamg-dt0.3ms": ("default Euler;", 0.5, 3e-4, {"cAlpha": "2"}),
    "euler-nalphacorr1": ("default Euler;", 0.5, None, {"nAlphaCorr": "1"}),
    "euler-ptol1e-6": ("default Euler;", 0.5, None, {"p_rgh/tolerance": "1e-6"}),
}


def _set(path: Path, pattern: str, replacement: str) -> None:
    text, n = re.subn(pattern, replacement, path.read_text(), flags=re.MULTILINE)
    if n != 1:
        raise ValueError(f"{path}: {pattern!r} matched {n} times")
    path.write_text(text)


def variant_mesh(variant: str, cells: int) -> MeshPreset:
    """The mesh preset of ``cells`` across the body radius with the variant's Courant and step limits."""
    _, max_co, max_dt, *_ = VARIANTS[variant]
    co, alpha_co = max_co if isinstance(max_co, tuple) else (max_co, max_co)
    return MeshPreset(f"c{cells}", cells, co, alpha_co, max_dt if max_dt is not None else 5e-3)


def apply_variant(case_dir: Path, variant: str) -> None:
    """Edit a written case's dictionaries (time scheme, solver entries, flux schemes, walls) to the variant's."""
    ddt, _, _, pimple, *rest = VARIANTS[variant]
    div = rest[0] if rest else {}
    _set(case_dir / "system/fvSchemes", r"ddtSchemes\s*\{[^}]*\}", "ddtSchemes\n{\n    " + ddt + "\n}")
    if variant.endswith("-slip"):
        _set(case_dir / "0.orig/U", r"walls\s+\{ type noSlip; \}", "walls   { type slip; }")
    for key, value in pimple.items():  # "block/key": the entry of one solver block (p_rgh/tolerance)
        block, _, key = key.rpartition("/")
        within = rf"^    {re.escape(block)}\n    \{{\n(?:        .*\n)*?" if block else ""
        _set(case_dir / "system/fvSolution", rf"({within}\s*){key}\s+[^;]+;", rf"\g<1>{key} {value};")
    for key, value in div.items():
        _set(case_dir / "system/fvSchemes", rf"^(\s*){re.escape(key)}\s+[^;]+;", rf"\g<1>{key} {value};")


def curve_name(spec: str) -> str:
    """What rows and files call a curve: a standard name, or a curve CSV's stem."""
    return Path(spec).stem if spec.endswith(".csv") else spec


def run_variant(curve: str, cells: int, variant: str, case_dir: Path, small: bool, t_r: float = 0.6) -> dict:
    ddt = VARIANTS[variant][0]
    mesh = variant_mesh(variant, cells)
    geometry, motion = (
        (cylinder(0.025, 0.025), MotionParams(theta_f=0.01)) if small else (DEFAULT_BOTTLE, MotionParams())
    )
    shutil.rmtree(case_dir, ignore_errors=True)
    samples = resolve_spec(curve).samples
    curve = curve_name(curve)
    table = acceleration.from_curve(samples, motion, t_end=motion.t_c, dt=1e-3)
    spec = write_case(case_dir, geometry, mesh, table, RunControl(end_time=motion.t_c))
    apply_variant(case_dir, variant)
    load = os.getloadavg()[0]
    t0 = time.monotonic()
    outcome = run_case(case_dir, threads=1, wall_limit_s=7200, end_time=motion.t_c)
    wall = time.monotonic() - t0
    H1 = H2 = math.nan
    dts = [
        float(x) for x in re.findall(r"^deltaT = (\S+)", (case_dir / "log.interFoam").read_text(), flags=re.MULTILINE)
    ]
    if outcome.status == "ok":
        mon = levels.monitor_series(case_dir, spec)
        H1, H2 = levels.objectives(mon, motion.t_c, t_r)
        t, h = levels.resample(mon, motion.t_c, 0.002)
        series = RESULTS / "cfd_numerics" / f"{'small-' if small else ''}{curve}-{cells}-{variant}.csv"
        series.parent.mkdir(parents=True, exist_ok=True)
        np.savetxt(series, np.c_[t, 1e3 * h], delimiter=",", header="t_s,h_max_mm", comments="", fmt="%.6g")
    linear = linear_levels(samples[None], motion, CylinderModel(0.025, 0.025), t_r) if small else None
    return {
        "case": "small" if small else "bottle",
        "curve": curve,
        "cells_per_radius": cells,
        "variant": variant,
        "ddt": ddt,
        "max_co": mesh.max_co if mesh.max_co == mesh.max_alpha_co else f"{mesh.max_co:g}/{mesh.max_alpha_co:g}",
        "max_delta_t_s": f"{mesh.time_step_cap(geometry):.4g}",
        "cells": spec.cells,
        "status": str(outcome.status),
        "H1_mm": round(1e3 * H1, 3),
        "H2_mm": round(1e3 * H2, 3),
        "steps": len(dts),
        "median_dt_s": f"{np.median(dts):.4g}" if dts else "",
        "wall_time_s": round(wall, 1),
        "load": round(load, 2),
        "H1_linear_mm": round(1e3 * float(linear.H1[0]), 4) if small else "",
        "H2_linear_mm": round(1e3 * float(linear.H2[0]), 4) if small else "",
    }


def plot(out_png: Path) -> None:
    """h_max(t) of the recorded variants: the bottle on the study mesh, and the small-amplitude cylinder
    on the smoke mesh against linear theory (modal.linear_levels, no surface tension)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from sloshopt.physics.modal import cylinder_modes, wall_rise
    from sloshopt.physics.motion import bottle_accelerations, wheel_kinematics

    series = RESULTS / "cfd_numerics"
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(10, 7.5), constrained_layout=True)
    for variant in ("euler", "euler-dt0.6ms", "cn0.9", "cn0.9-dt0.6ms"):
        path = series / f"modified-sine-15-{variant}.csv"
        if path.exists():
            d = np.loadtxt(path, delimiter=",", skiprows=1)
            top.plot(d[:, 0], d[:, 1], label=variant)
    top.axvline(0.6, color="0.6", lw=0.8, ls="--")
    top.set(
        title="modified sine, default bottle, study mesh (15 cells across the radius)",
        xlabel="t (s)",
        ylabel="h_max (mm)",
    )
    top.legend(ncol=4, fontsize=8)
    motion, dt = MotionParams(theta_f=0.01), 1e-3
    samples = standard_curve("modified-sine").samples
    kin = wheel_kinematics(samples[None], motion, motion.t_c, int(round(motion.t_c / dt)))
    a_t, a_c = bottle_accelerations(kin, motion.R_w)
    rise = wall_rise(a_t, a_c, dt, cylinder_modes(0.025, 0.025))[0]
    bottom.plot(kin.t, 1e3 * rise, "k", lw=1.2, label="linear theory")
    for variant in ("euler", "cn0.9", "backward", "cn0.9-predictor"):
        path = series / f"small-modified-sine-10-{variant}.csv"
        if path.exists():
            d = np.loadtxt(path, delimiter=",", skiprows=1)
            bottom.plot(d[:, 0], d[:, 1], label=variant)
    bottom.set(
        title="cylinder R = h = 25 mm, theta_f = 0.01 rad, smoke mesh: the free residual wave",
        xlabel="t (s)",
        ylabel="h_max (mm)",
    )
    bottom.legend(ncol=5, fontsize=8)
    fig.savefig(out_png, dpi=110)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--curve", default="modified-sine", help="a standard name or a curve CSV (named by its stem)")
    ap.add_argument("--cells", type=int, default=15, help="cells across the body radius (smoke 10, study 15, fine 20)")
    ap.add_argument("--small", action="store_true", help="the small-amplitude cylinder instead of the bottle")
    ap.add_argument(
        "--variants", nargs="+", default=["euler", "euler-dt0.6ms", "cn0.9", "cn0.9-dt0.6ms"], choices=list(VARIANTS)
    )
    ap.add_argument("--work-dir", type=Path, default=Path("/tmp/sloshopt-cfd-numerics"))
    ap.add_argument("--out", type=Path, default=RESULTS / "cfd_numerics.csv")
    ap.add_argument("--plot", action="store_true", help="run nothing: draw cfd_numerics.png from the recorded series")
    args = ap.parse_args(argv)
    if args.plot:
        plot(args.out.with_suffix(".png"))
        return 0
    if not have_interfoam():
        print(f"interFoam not found: {INSTALL_HINT}", file=sys.stderr)
        return 2
    done = (
        {(r["case"], r["curve"], int(r["cells_per_radius"]), r["variant"]) for r in read_csv(args.out)}
        if args.out.exists()
        else set()
    )
    case, name = "small" if args.small else "bottle", curve_name(args.curve)
    for variant in args.variants:
        if (case, name, args.cells, variant) in done:
            continue
        row = run_variant(
            args.curve, args.cells, variant, args.work_dir / f"{case}-{name}-{args.cells}-{variant}", args.small
        )
        append_csv(args.out, FIELDS, [row])
        print(", ".join(f"{k} {v}" for k, v in row.items()), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
