"""How much does each mesh preset and time step damp the first sloshing mode, against viscosity?

A free decay in the default bottle's body (cylinder R = h = 25 mm): one smooth lateral pulse,
then nine first-mode periods of ringing (``sloshopt.foam.free_decay``).  The damping ratio of
the first mode's wall amplitude, fitted from one period after the pulse, is compared with the
clean-wall boundary-layer estimate of viscous damping (``sloshopt.physics.damping``: Stokes
layers on wall and bottom, plus the interior) for the run's liquid: water, or ``viscous``
(rho 1100 kg/m^3, mu 0.02 Pa s, sigma 0.05 N/m: 18 x water's kinematic viscosity), or a
preset of ``sloshopt.physics.liquid``.  One row per (mesh, step ratio, liquid) in ``OUT.csv``,
appended as each run ends; a row already there is not run again (delete it to take it
again); each run's first-mode wall amplitude ``OUT/<mesh>-<ratio>[-<liquid>].csv``
(``t_s,wall_m``).  ``OUT.png``: the decays and the damping ratios, from those files.

    .venv/bin/python benchmarks/validation/damping.py --runs smoke:1 smoke:2 smoke:4 study:1 study:2 fine:1 \\
        smoke:1:viscous study:1:viscous --out benchmarks/results/damping
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/common.py
from common import RESULTS, read_csv, write_csv  # noqa: E402
from sloshopt.foam.mesh import PRESETS  # noqa: E402

VISCOUS = {"density": 1100.0, "viscosity": 0.02, "surface_tension": 0.05, "name": "viscous"}
"""The viscous test liquid: about 20 x water's kinematic viscosity (1.82e-5 against 1.004e-6 m^2/s)."""

COLUMNS = [
    "liquid",
    "nu_m2_s",
    "mesh",
    "step_ratio",
    "cells",
    "step_ms",
    "frequency_hz",
    "theory_hz",
    "zeta",
    "zeta_viscous",
    "zeta_over_viscous",
    "amplitude_mm",
    "fit_rms_mm",
    "solver_s",
    "load",
]


def liquid_named(name: str):
    """The liquid of a run: ``viscous`` (``VISCOUS``) or a preset name."""
    from sloshopt.physics.liquid import liquid_from_config

    return liquid_from_config(VISCOUS if name == "viscous" else name)


def run_one(mesh_name: str, ratio: float, liquid_name: str, work: Path) -> tuple[dict, object]:
    from sloshopt.foam import cylinder, preset
    from sloshopt.foam.free_decay import free_decay
    from sloshopt.physics.damping import viscous_damping

    geometry, liquid = cylinder(), liquid_named(liquid_name)
    mesh = preset(mesh_name) if ratio == 1 else preset(mesh_name).with_step_divided(ratio)
    load = os.getloadavg()[0]
    r = free_decay(work / f"{mesh_name}-{ratio:g}-{liquid_name}", mesh, geometry, liquid=liquid)
    visc = viscous_damping(geometry.body_radius, geometry.rest_level, liquid.nu).zeta
    row = {
        "liquid": liquid_name,
        "nu_m2_s": f"{liquid.nu:.4g}",
        "mesh": mesh_name,
        "step_ratio": f"{ratio:g}",
        "cells": r.cells,
        "step_ms": f"{1e3 * r.step_s:.3f}",
        "frequency_hz": f"{r.fit.frequency_hz:.4f}",
        "theory_hz": f"{r.theory_hz:.4f}",
        "zeta": f"{r.fit.zeta:.5f}",
        "zeta_viscous": f"{visc:.5f}",
        "zeta_over_viscous": f"{r.fit.zeta / visc:.2f}",
        "amplitude_mm": f"{1e3 * r.fit.amplitude:.3f}",
        "fit_rms_mm": f"{1e3 * r.fit.rms:.4f}",
        "solver_s": f"{r.solver_s:.0f}",
        "load": f"{load:.2f}",
    }
    return row, r


def series_path(out: Path, mesh: str, ratio: str, liquid: str) -> Path:
    return out / f"{mesh}-{float(ratio):g}{'' if liquid == 'water' else '-' + liquid}.csv"


def plot(rows: list[dict], out: Path, out_png: Path) -> None:
    from sloshopt.figures.style import figure, save

    fig = figure(11, 4.5)
    ax1, ax2 = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    for r in rows:
        path = series_path(out, r["mesh"], r["step_ratio"], r["liquid"])
        if path.exists():
            t, wall = np.loadtxt(path, delimiter=",", skiprows=1, unpack=True)
            ax1.plot(t, 1e3 * wall, lw=0.7, label=f"{r['liquid']}, {r['mesh']}, step / {r['step_ratio']}")
    ax1.set_xlabel("t (s)")
    ax1.set_ylabel("first mode's wall amplitude (mm)")
    ax1.set_title("Free decay after one pulse (cylinder R = h = 25 mm)")
    ax1.legend(fontsize=6)
    for n, liquid in enumerate(dict.fromkeys(r["liquid"] for r in rows)):
        of_liquid = [r for r in rows if r["liquid"] == liquid]
        for mesh in dict.fromkeys(r["mesh"] for r in of_liquid):
            sel = [r for r in of_liquid if r["mesh"] == mesh]
            x, y = [float(r["step_ms"]) for r in sel], [100 * float(r["zeta"]) for r in sel]
            ax2.plot(x, y, "os"[n % 2] + "-", label=f"{liquid}, {mesh}")
        visc = 100 * float(of_liquid[0]["zeta_viscous"])
        ax2.axhline(visc, color="k", ls=":-"[n % 2], lw=0.8, label=f"{liquid}: viscous estimate {visc:.2f} %")
    ax2.set_xlabel("mean time step (ms)")
    ax2.set_ylabel("damping ratio of the first mode (%)")
    ax2.set_xlim(left=0)
    ax2.set_ylim(bottom=0)
    ax2.legend(fontsize=6)
    save(fig, out_png)


def _key(row: dict) -> tuple:
    return row["liquid"] != "water", row["liquid"], list(PRESETS).index(row["mesh"]), float(row["step_ratio"])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--runs",
        nargs="+",
        default=["smoke:1", "smoke:2", "smoke:4", "study:1", "study:2", "fine:1", "smoke:1:viscous", "study:1:viscous"],
        help="MESH:RATIO[:LIQUID], the preset with its time-step cap divided by RATIO (liquid: water, viscous "
        "or a preset name)",
    )
    ap.add_argument("--out", type=Path, default=RESULTS / "damping")
    args = ap.parse_args(argv)
    out_csv, out_png = args.out.with_suffix(".csv"), args.out.with_suffix(".png")
    rows = read_csv(out_csv) if out_csv.exists() else []
    args.out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="damping-") as tmp:
        for spec in args.runs:
            mesh, ratio, liquid = (spec.split(":") + ["water"])[:3]
            if any(
                r["mesh"] == mesh and float(r["step_ratio"]) == float(ratio) and r["liquid"] == liquid for r in rows
            ):
                continue
            row, decay = run_one(mesh, float(ratio), liquid, Path(tmp))
            rows.append(row)
            np.savetxt(
                series_path(args.out, mesh, ratio, liquid),
                np.column_stack([decay.t, decay.wall]),
                delimiter=",",
                header="t_s,wall_m",
                comments="",
                fmt="%.8g",
            )
            rows.sort(key=_key)
            write_csv(out_csv, COLUMNS, rows)
            print(row, flush=True)
    plot(rows, args.out, out_png)
    return 0


if __name__ == "__main__":
    sys.exit(main())
