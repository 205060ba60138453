"""Does the default study beat the best standard curve on every bottle, within the default drive limits?

    .venv/bin/python benchmarks/studies/bottle_suite.py [--bottles default narrow tall_neck oval_flask]
        [--workdir DIR] [--out benchmarks/results/bottle_suite]
        [--default-screened results/es-on --default-plain results/bench-plain] [--no-plain] [--h1-margin M]
        [--report-only]

For each bottle of the suite (``BOTTLES``: the built-in default, the narrow cylinder of the
pendulum's 5.5 Hz, the tall neck, the oval flask given as a surface, and the default bottle filled with
syrup):

1. the default study (``config/config.yaml``: drive limits, 148 loop runs on ``smoke``,
   confirmation on ``study`` at two steps, the optimum rule ``min_H2_vs_best_standard`` with no
   hand-set margin), ``render: false``, on that bottle;
2. plain NSGA-II at the same budget, mesh and seed (9 generations of 16 = 144 runs, the 16
   standard curves as the only seeds, no confirmation);
3. on the ``study`` mesh at its step and at half of it (as the confirmation does): the plain
   study's optimum (same rule) and the two standard curves of least H2 on ``smoke`` among
   those with H1 at most the modified sine's there; the best standard curve is the one of
   least zero-step H2 among those and the modified sine itself with zero-step H1 at most the
   modified sine's (on a bottle where no other curve qualifies, the modified sine);
4. where the study's optimum (its rule: H1 at most the best standard curve's on ``smoke``,
   confirmed, and 25 % below the modified sine's where a confirmed curve is) misses the suite's
   bar (H2 at least 30 % below the best standard curve's with H1 no higher), the
   H2-first pick on ``study`` too: the loop front's point of least H2 among those with H1 at
   most the best standard curve's (both on ``smoke``), what the same study offers on that bottle;
5. only with ``--h1-margin M`` (not part of the suite's run): the study again on each bottle given
   under the margin rule with ``optimum.H1_margin`` lowered to M, its optimum a row of the table.

A bottle's finished studies (``--workdir``/results/suite-<bottle>-screened, -plain and -h1margin<M>) are
resumed, not rerun; ``--default-screened`` / ``--default-plain`` (either or both) take the default
bottle's studies from finished runs of the same settings (``early_stop.py``'s ``on`` arm and
``cfd_study.py``'s plain stage).  Writes, per bottle, ``<bottle>/optimum.csv`` (the curve),
``<bottle>/table.csv`` (the curves on ``study``), ``<bottle>/confirmed.csv``, ``<bottle>/h1_margin_<M>/``
(the lowered-margin study's optimum.csv, confirmed.csv, history.csv),
``<bottle>/history-{screened,plain}.csv``, and ``bottle_suite.csv`` / ``bottle_suite.md``
(one row per bottle, with the optimum's peak |A| and |J|) and ``bottle_suite.png`` (the
curves' H1 and H2 per bottle), as each bottle ends; ``--report-only`` rewrites these three.
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/common.py
from common import RESULTS, ROOT, read_csv, run_logged, snakemake_command, write_csv  # noqa: E402

BOTTLES = {
    "default": None,
    "narrow": {"profile": "cases/profiles/narrow.csv", "rest_level": 0.024},
    "tall_neck": {"profile": "cases/profiles/tall_neck.csv", "rest_level": 0.030},
    "oval_flask": {"surface": "cases/surfaces/oval_flask.stl", "rest_level": 0.025},
    "syrup": {"liquid": "syrup"},
}
"""The suite's rows: the ``cfd.geometry`` of each bottle (None: the built-in default), and ``liquid``, the
``cfd.liquid`` of a row that fills the default bottle with another liquid (``syrup``: 15 x water's viscosity)."""
PLAIN = ["mode=plain", "population=16", "surrogate_seeds={count: 0}", "confirm={mesh: none}"]
TABLE = [
    "curve",
    "source",
    "H1_mm",
    "H2_mm",
    "H1_as_run_mm",
    "H2_as_run_mm",
    "H1_u_mm",
    "H2_u_mm",
    "H1_vs_best_standard",
    "H2_vs_best_standard",
    "H1_vs_modified_sine",
    "H2_vs_modified_sine",
]
SUITE = [
    "bottle",
    "optimum",
    "H1_mm",
    "H2_mm",
    "best_standard",
    "best_standard_H1_mm",
    "best_standard_H2_mm",
    "modified_sine_H1_mm",
    "modified_sine_H2_mm",
    "H2_vs_best_standard",
    "H1_vs_best_standard",
    "H1_vs_modified_sine",
    "plain_optimum",
    "plain_H1_mm",
    "plain_H2_mm",
    "screened_wall_s",
    "plain_wall_s",
    "screened_stopped_runs",
    "peak_A",
    "peak_J",
    "h2_first_pick",
    "h2_first_H1_mm",
    "h2_first_H2_mm",
    "lowered_H1_margin",
    "lowered_optimum",
    "lowered_H1_mm",
    "lowered_H2_mm",
    "lowered_wall_s",
]
ROLES = {
    "the study's optimum": "optimum (screened study)",
    "best standard curve": "best standard curve",
    "the reference": "modified sine",
    "plain NSGA-II, same budget and seed": "plain NSGA-II",
    "least H2 of the loop front with H1 at most the best standard curve's": "H2-first pick",
    "the study's optimum, optimum.H1_margin lowered": "optimum, lower H1 margin",
}  # source -> label
VALUES = ("H1", "H2", "H1_as_run", "H2_as_run", "H1_u", "H2_u")  # a curve's values on study (m), as in TABLE
H2_BAR = 0.30  # the suite's bar: the optimum's H2 this far below the best standard curve's


def geometry_and_liquid(bottle: str) -> tuple[dict, str | None]:
    """The row's ``cfd.geometry`` items (empty: the default bottle) and its ``cfd.liquid`` (None: water)."""
    g = dict(BOTTLES[bottle] or {})
    return g, g.pop("liquid", None)


def geometry_config(bottle: str) -> list[str]:
    """The ``--config`` item of the row's bottle and liquid (none for the default bottle with water)."""
    g, liquid = geometry_and_liquid(bottle)
    items = ([f"geometry: {{{', '.join(f'{k}: {v}' for k, v in g.items())}}}"] if g else []) + (
        [f"liquid: {liquid}"] if liquid else []
    )
    return [f"cfd={{mesh: smoke, {', '.join(items)}}}"] if items else []


def run_study(workdir: Path, study: str, config: list[str], log: Path) -> float | None:
    """Run (or resume) a study; its wall time, s (None when it had finished before: it is taken as it is)."""
    if (workdir / "results" / study / "report" / "optimum.json").exists():
        return None
    cmd = snakemake_command(
        [f"study={study}", "render=false", "speedup={mesh: none}", *config], options=["--rerun-incomplete"]
    )
    return run_logged(cmd, cwd=workdir, log=log)


def settings_for(bottle: str):
    """The study's settings on ``bottle`` (what the confirmation's runs are built from)."""
    import yaml
    from sloshopt.study.config import StudySettings

    config = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    g, liquid = geometry_and_liquid(bottle)
    if g:
        config["cfd"] = {
            **config["cfd"],
            "geometry": {k: (str(ROOT / v) if k in ("profile", "surface") else v) for k, v in g.items()},
        }
    if liquid:
        config["cfd"] = {**config["cfd"], "liquid": liquid}
    return StudySettings.from_config(config)


def on_study_mesh(settings, curves: dict, cache: Path) -> dict:
    """name -> (H1, H2 at the study step; at half of it; the zero-step estimates with their GCI), each
    curve's two runs cached as JSON in ``cache``; two runs at a time."""
    from sloshopt.evaluators.base import read_result, write_result
    from sloshopt.study.uncertainty import extrapolate

    cache.mkdir(parents=True, exist_ok=True)
    runs = {
        "eval": settings.evaluation("study", drive=False),
        "refined": settings.evaluation(settings.refined_mesh(), drive=False),
    }
    jobs = [(name, kind) for name in curves for kind in runs]

    def one(job):
        name, kind = job
        path = cache / f"{name}.{kind}.json"
        if not path.exists():
            write_result(
                runs[kind].new_evaluator().evaluate_one(curves[name], case_dir=cache / f"{name}.{kind}.case"), path
            )
        return job, read_result(path)

    with ThreadPoolExecutor(2) as pool:
        results = dict(pool.map(one, jobs))
    r, p = settings.confirm.step_ratio, settings.confirm.step_order
    out = {}
    for name in curves:
        a, b = results[(name, "eval")], results[(name, "refined")]
        if not (a.ok and b.ok):
            out[name] = None
            continue
        e1, e2 = extrapolate(a.H1, b.H1, r, p), extrapolate(a.H2, b.H2, r, p)
        out[name] = {
            "H1": e1.extrapolated,
            "H2": e2.extrapolated,
            "H1_as_run": a.H1,
            "H2_as_run": a.H2,
            "H1_u": e1.u,
            "H2_u": e2.u,
        }
    return out


def smoke_standard_values(screened: Path) -> dict[str, tuple[float, float]]:
    """name -> (H1, H2) on ``smoke`` (m) of each standard curve the study's first generation ran."""
    from sloshopt.curves.standard import STANDARD_CURVES

    pop = read_csv(screened / "gen000" / "population.csv")
    ver = {v["id"]: v for v in read_csv(screened / "gen000" / "verdicts.csv")}
    return {
        p["parent1"]: (float(ver[p["id"]]["H1"]), float(ver[p["id"]]["H2"]))
        for p in pop
        if p["parent1"] in STANDARD_CURVES and ver[p["id"]]["status"] == "ok"
    }


def standard_candidates(values: dict, count: int = 2) -> list[str]:
    """The ``count`` standard curves of least smoke H2 among those with smoke H1 at most the modified sine's."""
    ms = values["modified-sine"]
    inside = sorted((h2, name) for name, (h1, h2) in values.items() if h1 <= ms[0] and name != "modified-sine")
    return [name for _, name in inside[:count]]


def h2_first_pick(screened: Path, h1_cap: float) -> dict | None:
    """The loop front's point of least smoke H2 among those with smoke H1 <= ``h1_cap`` (m): a ``pareto.csv`` row."""
    inside = [r for r in read_csv(screened / "pareto.csv") if float(r["H1"]) <= h1_cap]
    return min(inside, key=lambda r: float(r["H2"])) if inside else None


def margin_config(margin: float) -> list[str]:
    """The ``--config`` item of the lowered-margin study."""
    return [f"optimum={{rule: min_H2_with_H1_margin, H1_margin: {margin:g}}}"]


def copy_study_files(study: Path, dest: Path, history: str) -> dict:
    """A finished study's optimum.csv, confirmed.csv and history.csv (as ``history``) copied to ``dest``;
    its optimum.json."""
    dest.mkdir(parents=True, exist_ok=True)
    opt = json.loads((study / "report" / "optimum.json").read_text())
    shutil.copy2(study / opt["curve_csv"], dest / "optimum.csv")
    shutil.copy2(study / "confirm" / "confirmed.csv", dest / "confirmed.csv")
    shutil.copy2(study / "history.csv", dest / history)
    return opt


def optimum_values(opt: dict) -> dict:
    """H1, H2 at zero step, as run and their GCI (m) of a study's optimum.json."""
    return {k: opt[k] for k in VALUES}


def bottle_row(
    bottle: str, screened: Path, plain: Path | None, walls: tuple, out: Path, cache: Path, lowered: tuple | None = None
) -> dict:
    """The bottle's files and table in ``out/<bottle>``, and its row of ``bottle_suite.csv``; ``plain``: the
    finished plain study, or None (``--no-plain``: the row has no plain NSGA-II); ``lowered``: (margin, the
    finished lowered-margin study, its wall time in s or None) or None."""
    from sloshopt.curves.curve import read_curve_csv
    from sloshopt.curves.standard import standard_curve

    settings = settings_for(bottle)
    dest = out / bottle
    opt = copy_study_files(screened, dest, "history-screened.csv")
    if plain is not None:
        shutil.copy2(plain / "history.csv", dest / "history-plain.csv")
    ms = next(r for r in read_csv(screened / "confirm" / "confirmed.csv") if r["slot"] == "modified-sine")
    p_opt = json.loads((plain / "report" / "optimum.json").read_text()) if plain is not None else None
    smoke = smoke_standard_values(screened)
    names = standard_candidates(smoke)
    curves = {n: standard_curve(n) for n in names}
    if p_opt is not None:
        curves["plain-optimum"] = read_curve_csv(plain / p_opt["curve_csv"])
    study = on_study_mesh(settings, curves, cache / bottle)
    study.setdefault("plain-optimum", None)
    ms_v = {
        "H1": float(ms["H1_extrapolated"]),
        "H2": float(ms["H2_extrapolated"]),
        "H1_as_run": float(ms["H1"]),
        "H2_as_run": float(ms["H2"]),
        "H1_u": float(ms["H1_u"]),
        "H2_u": float(ms["H2_u"]),
    }
    study["modified-sine"] = ms_v
    inside = [n for n in [*names, "modified-sine"] if study[n] is not None and study[n]["H1"] <= ms_v["H1"]]
    best = min(inside, key=lambda n: study[n]["H2"])
    ref_best = study[best]
    rows = [
        ("optimum " + opt["id"], "the study's optimum", optimum_values(opt)),
        (best, "best standard curve", ref_best),
        ("modified-sine", "the reference", ms_v),
    ]
    if p_opt is not None:
        rows.append(("plain NSGA-II " + p_opt["id"], "plain NSGA-II, same budget and seed", study["plain-optimum"]))
    o = rows[0][2]
    missed = o["H2"] > (1.0 - H2_BAR) * ref_best["H2"] or o["H1"] > ref_best["H1"]
    pick = h2_first_pick(screened, smoke[best][0]) if missed else None
    picked = None
    if pick is not None:
        picked = on_study_mesh(settings, {"h2-first": read_curve_csv(screened / pick["curve_csv"])}, cache / bottle)[
            "h2-first"
        ]
        rows.append(("H2-first pick " + pick["id"], list(ROLES)[4], picked))
    low_columns = {k: "" for k in SUITE if k.startswith("lowered_")}
    if lowered is not None:
        margin, study_dir, wall = lowered
        low = copy_study_files(study_dir, dest / f"h1_margin_{margin:g}", "history.csv")
        rows.append((f"optimum {low['id']} at H1_margin {margin:g}", list(ROLES)[5], optimum_values(low)))
        low_columns = {
            "lowered_H1_margin": f"{margin:g}",
            "lowered_optimum": low["id"],
            "lowered_H1_mm": f"{1e3 * low['H1']:.2f}",
            "lowered_H2_mm": f"{1e3 * low['H2']:.2f}",
            "lowered_wall_s": "" if wall is None else f"{wall:.0f}",
        }

    def pct(v, ref, key):
        return "" if v is None else f"{v[key] / ref[key] - 1:+.3f}"

    write_csv(
        dest / "table.csv",
        TABLE,
        (
            {
                "curve": name,
                "source": source,
                **({} if v is None else {f"{k}_mm": f"{1e3 * v[k]:.2f}" for k in VALUES}),
                "H1_vs_best_standard": pct(v, ref_best, "H1"),
                "H2_vs_best_standard": pct(v, ref_best, "H2"),
                "H1_vs_modified_sine": pct(v, ms_v, "H1"),
                "H2_vs_modified_sine": pct(v, ms_v, "H2"),
            }
            for name, source, v in rows
        ),
    )
    stopped = sum(v["status"] == "stopped" for ver in sorted(screened.glob("gen*/verdicts.csv")) for v in read_csv(ver))
    return {
        "bottle": bottle,
        "optimum": opt["id"],
        "H1_mm": f"{1e3 * o['H1']:.2f}",
        "H2_mm": f"{1e3 * o['H2']:.2f}",
        "best_standard": best,
        "best_standard_H1_mm": f"{1e3 * ref_best['H1']:.2f}",
        "best_standard_H2_mm": f"{1e3 * ref_best['H2']:.2f}",
        "modified_sine_H1_mm": f"{1e3 * ms_v['H1']:.2f}",
        "modified_sine_H2_mm": f"{1e3 * ms_v['H2']:.2f}",
        "H2_vs_best_standard": pct(o, ref_best, "H2"),
        "H1_vs_best_standard": pct(o, ref_best, "H1"),
        "H1_vs_modified_sine": pct(o, ms_v, "H1"),
        "plain_optimum": p_opt["id"] if p_opt else "",
        "plain_H1_mm": f"{1e3 * study['plain-optimum']['H1']:.2f}" if study["plain-optimum"] else "",
        "plain_H2_mm": f"{1e3 * study['plain-optimum']['H2']:.2f}" if study["plain-optimum"] else "",
        "screened_wall_s": "" if walls[0] is None else f"{walls[0]:.0f}",
        "plain_wall_s": "" if walls[1] is None else f"{walls[1]:.0f}",
        "screened_stopped_runs": stopped,
        "h2_first_pick": pick["id"] if pick else "",
        **{f"h2_first_{h}_mm": f"{1e3 * picked[h]:.2f}" if picked else "" for h in ("H1", "H2")},
        **low_columns,
    }


def drive_peaks_of(curve_csv: Path) -> dict:
    """The optimum's peak |A| and |J| (dimensionless), as the study's drive limits measure them."""
    from sloshopt.curves.curve import read_curve_csv
    from sloshopt.optimize.drive import drive_peaks

    peaks = drive_peaks(read_curve_csv(curve_csv).samples)
    return {"peak_A": f"{peaks['max_abs_A'][0]:.3f}", "peak_J": f"{peaks['max_abs_J'][0]:.1f}"}


def plot_suite(bottles: list[str], out: Path) -> None:
    """``bottle_suite.png``: per bottle, H1 and H2 on ``study`` at zero step (± the GCI) of each curve of its table."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    tables = {b: {r["source"]: r for r in read_csv(out / b / "table.csv")} for b in bottles}
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    width = 0.8 / len(ROLES)
    x = np.arange(len(bottles))
    for ax, h in zip(axes, ("H1", "H2")):
        for k, (role, label) in enumerate(ROLES.items()):
            rows = [tables[b].get(role) for b in bottles]
            value = [float(r[f"{h}_mm"]) if r and r[f"{h}_mm"] else np.nan for r in rows]
            err = [float(r[f"{h}_u_mm"]) if r and r[f"{h}_u_mm"] else 0.0 for r in rows]
            ax.bar(x + (k - (len(ROLES) - 1) / 2) * width, value, width, yerr=err, capsize=2, label=label)
        ax.set_xticks(x, bottles)
        ax.set_ylabel(f"{h} on study, zero step (mm)")
        ax.set_title("highest level over the cycle" if h == "H1" else "highest level in the residual vibration")
    handles, names = axes[0].get_legend_handles_labels()
    fig.legend(handles, names, loc="lower center", ncol=len(ROLES), fontsize=8, frameon=False)
    fig.suptitle("the default study on each bottle of the suite, default drive limits")
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    fig.savefig(out / "bottle_suite.png", dpi=120)
    plt.close(fig)


def write_suite(rows: dict, out: Path) -> None:
    """``bottle_suite.csv`` / ``.md`` / ``.png`` from the per-bottle rows and ``<bottle>/`` files."""
    bottles = [b for b in BOTTLES if b in rows]
    for b in bottles:
        rows[b].update(drive_peaks_of(out / b / "optimum.csv"))
    write_csv(out / "bottle_suite.csv", SUITE, (rows[b] for b in bottles))
    lines = [
        "| bottle | optimum H1 / H2 (mm) | best standard curve H1 / H2 (mm) | H2 vs best standard | "
        "H1 vs modified sine | plain NSGA-II H1 / H2 (mm) | peak \\|A\\| / \\|J\\| | "
        "lower H1 margin: optimum H1 / H2 (mm) |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for b in bottles:
        r = rows[b]
        lines.append(
            f"| {b} | {r['H1_mm']} / {r['H2_mm']} | {r['best_standard']} {r['best_standard_H1_mm']} / "
            f"{r['best_standard_H2_mm']} | {r['H2_vs_best_standard']} | {r['H1_vs_modified_sine']} | "
            f"{r['plain_H1_mm']} / {r['plain_H2_mm']} | {r['peak_A']} / {r['peak_J']} | "
            + (
                f"{r['lowered_H1_margin']}: {r['lowered_optimum']} {r['lowered_H1_mm']} / {r['lowered_H2_mm']} |"
                if r.get("lowered_optimum")
                else " |"
            )
        )
    (out / "bottle_suite.md").write_text("\n".join(lines) + "\n")
    plot_suite(bottles, out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bottles", nargs="+", default=list(BOTTLES), choices=list(BOTTLES))
    ap.add_argument("--workdir", type=Path, default=ROOT)
    ap.add_argument("--out", type=Path, default=RESULTS / "bottle_suite")
    ap.add_argument("--default-screened", type=Path, help="the default bottle's finished default study")
    ap.add_argument("--default-plain", type=Path, help="the default bottle's finished plain study")
    ap.add_argument("--no-plain", action="store_true", help="no plain NSGA-II arm: the rows have no plain optimum")
    ap.add_argument("--h1-margin", type=float, help="also run the default study with optimum.H1_margin this low")
    ap.add_argument(
        "--report-only",
        action="store_true",
        help="rewrite bottle_suite.csv / .md / .png from the rows and files in --out; run nothing",
    )
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    log = args.workdir / "results" / "bottle_suite.log"  # the studies' Snakemake output (not a result)
    log.parent.mkdir(parents=True, exist_ok=True)
    rows = (
        {r["bottle"]: r for r in read_csv(args.out / "bottle_suite.csv")}
        if (args.out / "bottle_suite.csv").exists()
        else {}
    )
    if args.report_only:
        write_suite(rows, args.out)
        return 0
    for bottle in args.bottles:
        old = rows.get(bottle, {})
        screened = args.workdir / "results" / f"suite-{bottle}-screened"
        plain = args.workdir / "results" / f"suite-{bottle}-plain"
        given = (args.default_screened, args.default_plain) if bottle == "default" else (None, None)
        arms = list(zip(given, (screened, plain), ([], PLAIN)))[: 1 if args.no_plain else 2]
        walls = tuple(
            None if path is not None else run_study(args.workdir, study.name, extra + geometry_config(bottle), log)
            for path, study, extra in arms
        ) + ((None,) if args.no_plain else ())
        screened, plain = (args.workdir / g if g is not None else d for g, d in zip(given, (screened, plain)))
        plain = None if args.no_plain else plain
        walls = tuple(
            w if w is not None or not arm else (float(old[k]) if old.get(k) else None)
            for w, k, arm in zip(walls, ("screened_wall_s", "plain_wall_s"), (True, not args.no_plain))
        )  # a row without its plain arm keeps no plain wall time
        lowered = None
        if args.h1_margin is not None:
            low = args.workdir / "results" / f"suite-{bottle}-h1margin{args.h1_margin:g}"
            wall = run_study(args.workdir, low.name, geometry_config(bottle) + margin_config(args.h1_margin), log)
            print(f"{low.name}: {'finished before' if wall is None else f'{wall:.0f} s'}", flush=True)
            lowered = (
                args.h1_margin,
                low,
                wall if wall is not None else (float(old["lowered_wall_s"]) if old.get("lowered_wall_s") else None),
            )
        rows[bottle] = bottle_row(
            bottle, screened, plain, walls, args.out, args.workdir / "results" / "suite-study-mesh", lowered
        )
        write_suite(rows, args.out)
        print(rows[bottle], flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
