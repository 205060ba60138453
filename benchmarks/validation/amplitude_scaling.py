"""How H1 and H2 scale with the wheel's index angle, in CFD and in linear theory.

The question behind it: is a curve's residual slosh at the paper's amplitude a linear
response (H2 proportional to theta_f, which a curve can cancel by its spectrum) or a
nonlinear one?  And what does that do to a margin stated against the modified sine?
Each curve runs on the study config's bottle and motion, theta_f scaled by each of
``--scales``, on one mesh; beside each run, the linear wall rise of the upright
cylinder of the bottle's radius at the rest level and the rest depth, as the study's
model features take it (``sloshopt.physics.modal``).  Rows
are appended to ``OUT.csv`` as each run ends (a (curve, scale, mesh) already there is
not run again); ``OUT.png`` draws H/theta_f against theta_f (``--plot`` redraws it).

    benchmarks/validation/amplitude_scaling.py benchmarks/results/curves/nolimits-g005-i011.csv modified-sine \\
        --mesh study --scales 1 0.5 0.25 --out benchmarks/results/amplitude_scaling

Rows name a curve CSV by its stem: the default curves are ``curves/nolimits-g005-i011.csv`` (the
optimum of the default study without drive limits, peak |A| 9.77) and the modified sine.
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/common.py
from common import RESULTS, ROOT, append_csv, read_csv  # noqa: E402
from sloshopt.foam.mesh import PRESETS  # noqa: E402

FIELDS = ("curve", "mesh", "scale", "theta_f_rad", "status", "H1_mm", "H2_mm", "H1_linear_mm", "H2_linear_mm", "wall_s")


def plot(rows: list[dict], out_png: Path) -> None:
    """H1/theta_f and H2/theta_f (mm/rad) against theta_f for each curve, CFD and linear theory."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharex=True)
    ok = [r for r in rows if r["status"] == "ok"]
    for k, curve in enumerate(dict.fromkeys(r["curve"] for r in ok)):
        for mesh, marker in (("smoke", "o:"), ("study", "s-"), ("fine", "^-")):
            mine = sorted(
                (r for r in ok if r["curve"] == curve and r["mesh"] == mesh), key=lambda r: float(r["theta_f_rad"])
            )
            if not mine:
                continue
            th = np.array([float(r["theta_f_rad"]) for r in mine])
            for ax, h in zip(axes, ("H1", "H2")):
                ax.plot(
                    th,
                    [float(r[f"{h}_mm"]) for r in mine] / th,
                    marker,
                    color=f"C{k}",
                    ms=4,
                    label=f"{curve}, CFD {mesh}",
                )
        mine = sorted({float(r["theta_f_rad"]): r for r in ok if r["curve"] == curve}.items())
        th = np.array([t for t, _ in mine])
        for ax, h in zip(axes, ("H1", "H2")):
            ax.plot(
                th,
                [float(r[f"{h}_linear_mm"]) for _, r in mine] / th,
                "--",
                color=f"C{k}",
                lw=1,
                label=f"{curve}, linear theory",
            )
    for ax, h in zip(axes, ("H1", "H2")):
        ax.set_xlabel("θ_f (rad)")
        ax.set_ylabel(f"{h} / θ_f (mm/rad)")
        ax.set_ylim(bottom=0)
        ax.grid(alpha=0.3)
    axes[1].legend(fontsize=6, loc="upper left", bbox_to_anchor=(1.02, 1))
    fig.suptitle("Per radian of index angle: a linear response is a flat line", fontsize=10)
    fig.tight_layout()
    fig.savefig(out_png, dpi=120)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument(
        "curves",
        nargs="*",
        default=[str(RESULTS / "curves" / "nolimits-g005-i011.csv"), "modified-sine"],
        help="standard names or curve CSVs",
    )
    ap.add_argument(
        "--config", type=Path, default=ROOT / "config" / "config.yaml", help="study config: motion, t_r, cfd"
    )
    ap.add_argument("--mesh", default="study", choices=list(PRESETS))
    ap.add_argument("--scales", type=float, nargs="+", default=[1.0, 0.5, 0.25], help="factors on the config's theta_f")
    ap.add_argument("--workdir", type=Path, default=Path("/tmp/sloshopt-amplitude"))
    ap.add_argument("--out", type=Path, default=RESULTS / "amplitude_scaling")
    ap.add_argument("--plot", action="store_true", help="run nothing: redraw OUT.png from OUT.csv")
    args = ap.parse_args(argv)
    log_path, png = args.out.with_suffix(".csv"), args.out.with_suffix(".png")
    rows = read_csv(log_path) if log_path.exists() else []
    if args.plot:
        plot(rows, png)
        return 0

    import yaml
    from sloshopt.curves.specs import resolve_spec
    from sloshopt.evaluators.cfd import CFDEvaluator
    from sloshopt.physics.modal import CylinderModel, linear_levels
    from sloshopt.study.config import StudySettings

    settings = StudySettings.from_config(yaml.safe_load(args.config.read_text()))
    base = replace(settings.cfd_settings(args.mesh), work_dir=args.workdir)
    geometry = base.geometry
    done = {(r["curve"], r["mesh"], float(r["scale"])) for r in rows}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    for spec in args.curves:
        curve = resolve_spec(spec)
        name = Path(spec).stem if spec.endswith(".csv") else spec
        for scale in args.scales:
            if (name, args.mesh, scale) in done:
                continue
            motion = replace(base.motion, theta_f=scale * base.motion.theta_f)
            linear = linear_levels(
                curve.samples[None],
                motion,
                CylinderModel(float(geometry.radius(geometry.rest_level)), geometry.rest_level),
                base.t_r,
            )
            t0 = time.time()
            r = CFDEvaluator(replace(base, motion=motion)).evaluate_one(curve)
            row = {
                "curve": name,
                "mesh": args.mesh,
                "scale": scale,
                "theta_f_rad": f"{motion.theta_f:.6g}",
                "status": r.status,
                "H1_mm": f"{1e3 * r.H1:.4f}",
                "H2_mm": f"{1e3 * r.H2:.4f}",
                "H1_linear_mm": f"{1e3 * linear.H1[0]:.4f}",
                "H2_linear_mm": f"{1e3 * linear.H2[0]:.4f}",
                "wall_s": f"{time.time() - t0:.0f}",
            }
            append_csv(log_path, FIELDS, [row])
            rows.append(row)
            print(" ".join(f"{k}={v}" for k, v in row.items()), flush=True)
    plot(rows, png)
    return 0


if __name__ == "__main__":
    sys.exit(main())
