"""What reading the level at the wall adds to H2, mesh by mesh.

    .venv/bin/python benchmarks/validation/wall_level.py [--curve SPEC] [--meshes study fine]
        [--variant euler] [--t-end 0.8] [--work-dir /tmp/sloshopt-wall-level]

A column's level stands for the surface at the column's centre, half a cell from
the wall in the wall columns; where a crest rises steeply towards the wall, the
wall itself is higher, so h_max takes the larger of the highest column and the
highest level extrapolated to a wall face (``sloshopt.foam.levels``).  Each mesh's
case (default bottle; ``--curve``: a standard curve's name, universal:..., or a
curve CSV, as ``sloshopt evaluate`` takes) runs serially up to ``--t-end`` with the
fields written every 5 ms (``--variant``: the numerics of a
``benchmarks/validation/cfd_numerics.py`` variant; ``euler`` is the shipped case); over the
written times from t_r = 0.6 s on, ``levels.field_series`` gives the highest column
level and the highest wall level, added to ``benchmarks/results/wall_level.csv``.
A case that has run (``done`` in its directory) is not run again.  Rows before
the wall level was shipped were taken with the case of then (``euler``: cAlpha 1).
A curve CSV's rows carry its stem: ``g006-i009`` is ``benchmarks/results/curves/g006-i009.csv``
and ``g003-i000`` that study's least-H2 curve, both of the default study committed at a2dae81.
"""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

from cfd_numerics import apply_variant, variant_mesh
from sloshopt.curves.specs import resolve_spec
from sloshopt.foam import DEFAULT_BOTTLE, INSTALL_HINT, acceleration, have_interfoam
from sloshopt.foam import levels as lv
from sloshopt.foam.case import RunControl, write_case
from sloshopt.foam.mesh import PRESETS
from sloshopt.foam.run import run_case
from sloshopt.physics.motion import MotionParams

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/common.py
from common import RESULTS, append_csv  # noqa: E402

T_R = 0.6  # s, the residual window's start, as in the studies


def residual_maxima(case: Path) -> tuple[float, float]:
    """Largest column level and largest wall-extrapolated level over the written times >= T_R, m."""
    fields = lv.field_series(case)
    late = fields.t >= T_R - 1e-9
    return float(fields.extra["column_level"][late].max()), float(fields.extra["wall_level"][late].max())


def run(curve: str, mesh: str, variant: str, t_end: float, case: Path) -> None:
    if (case / "done").exists():
        return
    shutil.rmtree(case, ignore_errors=True)
    motion = MotionParams()
    table = acceleration.from_curve(resolve_spec(curve).samples, motion, t_end=motion.t_c, dt=1e-3)
    preset = variant_mesh(variant, PRESETS[mesh].cells_per_radius)
    write_case(case, DEFAULT_BOTTLE, preset, table, RunControl(end_time=t_end, write_interval=0.005))
    apply_variant(case, variant)
    outcome = run_case(case, threads=1, wall_limit_s=7200, end_time=t_end)
    if outcome.status != "ok":
        raise SystemExit(f"{case}: interFoam {outcome.status}")
    (case / "done").write_text("ok\n")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--curve", default="modified-sine")
    ap.add_argument("--meshes", nargs="+", default=["study", "fine"], choices=list(PRESETS))
    ap.add_argument("--variant", default="euler", help="a variant of benchmarks/validation/cfd_numerics.py")
    ap.add_argument("--t-end", type=float, default=0.8, help="s; the modified sine's H2 crest is at 0.70 s")
    ap.add_argument("--work-dir", type=Path, default=Path("/tmp/sloshopt-wall-level"))
    ap.add_argument("--out", type=Path, default=RESULTS / "wall_level.csv")
    args = ap.parse_args(argv)
    if not have_interfoam():
        print(f"interFoam not found: {INSTALL_HINT}", file=sys.stderr)
        return 2
    rows = []
    for mesh in args.meshes:
        case = args.work_dir / f"{Path(args.curve).stem}-{mesh}-{args.variant}"
        run(args.curve, mesh, args.variant, args.t_end, case)
        column, wall = residual_maxima(case)
        rows.append(
            {
                "curve": Path(args.curve).stem,
                "mesh": mesh,
                "variant": args.variant,
                "t_window_s": f"{T_R:g}-{args.t_end:g}",
                "H2_column_mm": round(1e3 * column, 3),
                "H2_wall_mm": round(1e3 * wall, 3),
            }
        )
        print(", ".join(f"{k} {v}" for k, v in rows[-1].items()), flush=True)
    append_csv(args.out, list(rows[0]), rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
