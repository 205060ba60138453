"""The ``sloshopt`` command line.

Bad input exits with status 2 and one line on stderr naming what is wrong; any other error
(a bug) exits with status 1 and one line saying so.  ``-v`` (``--verbose``, before or after
the command) adds the traceback of either and shows the library's log on stderr (INFO;
``-vv``: DEBUG).
"""

from __future__ import annotations

import argparse
import json
import logging
import math
import os
import re
import signal
import sys
import traceback
from contextlib import contextmanager
from pathlib import Path

from .curves.curve import DEFAULT_POINTS, MAX_POINTS, MIN_POINTS, CurveError
from .evaluators.base import MEASURED
from .foam.mesh import PRESETS
from .optimize.drive import WHEEL_UNITS, DriveLimits, wheel_peaks
from .study.export import MAX_RATE, MIN_RATE
from .study.signals import Interrupted, raising_stop_signals, signal_name

__all__ = ["main"]


class UsageError(Exception):
    """Bad command-line input; reported as one line, exit status 2."""


class _HelpFormatter(argparse.HelpFormatter):
    """Help that shows each option's default, unless its text already says it or there is none."""

    def _get_help_string(self, action):
        text = action.help or ""
        if not action.option_strings or "default" in text or action.default in (None, False, "", argparse.SUPPRESS):
            return text
        return f"{text} (default: %(default)s)"


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", _HelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message):  # one line, not the usage block
        raise UsageError(message)


def _bounded(kind: type, lo: float, hi: float, unit: str = ""):
    """An argparse type: an integer (``kind`` int) or a finite number in [lo, hi], else an
    error that gives the allowed range."""
    if kind is int:
        allowed = f"integer in [{lo}, {hi}]{unit}"
    else:
        allowed = f"number >= {lo:g}{unit}" if hi == math.inf else f"number in [{lo:g}, {hi:g}]{unit}"

    def parse(text: str):
        try:
            value = kind(text)
        except ValueError:
            value = None
        if value is None or not math.isfinite(value) or not lo <= value <= hi:
            raise argparse.ArgumentTypeError(f"got {text!r}, allowed: {allowed}")
        return value

    return parse


POINTS = _bounded(int, MIN_POINTS, MAX_POINTS)
MESH_CHOICES = tuple(name for name in PRESETS if name != "reference")
"""The mesh presets a user may pick (``reference`` is for convergence checks only)."""


def _fmt(x: float, digits: int = 6) -> str:
    return "nan" if x is None or not math.isfinite(x) else f"{x:.{digits}g}"


def _drive_values(curve) -> dict:
    """The characteristic values a drive must follow, with signs: Vm, peak +A, peak -A, peak |J|, peak |A·V|."""
    m = curve.maxima()
    return {"Vm": m["Vm"], "A_max": m["Am"], "A_min": -m["Am-"], "J_abs_max": m["Jm"], "AV_abs_max": m["AVm"]}


def _wheel_values(drive: dict, motion) -> dict:
    """``_drive_values`` (but Vm) on the wheel of ``motion``: +A, -A in rad/s², |J| in rad/s³, |A·V| in rad²/s³."""
    peaks = {
        "A_plus": drive["A_max"],
        "A_minus": drive["A_min"],
        "max_abs_J": drive["J_abs_max"],
        "max_AV": drive["AV_abs_max"],
    }
    wheel = wheel_peaks(peaks, motion.theta_f, motion.t_f)
    return {
        "A_max_rad_s2": wheel["A_plus"],
        "A_min_rad_s2": wheel["A_minus"],
        "J_abs_max_rad_s3": wheel["max_abs_J"],
        "AV_abs_max_rad2_s3": wheel["max_AV"],
    }


def _wheel_limits(limits: DriveLimits, motion) -> str:
    """The limits set, in the wheel's units at ``motion``'s theta_f and t_f ("max_wheel_jerk 384.1 rad/s³, ...")."""
    return ", ".join(f"{k} {v:g} {WHEEL_UNITS[k]}" for k, v in limits.on_wheel(motion.theta_f, motion.t_f).items())


def _drive_limits(config_path) -> tuple[DriveLimits, object]:
    """The drive limits of a study config and its motion (``physics.motion.MotionParams``); no limits and
    None without a config."""
    from .study.export import motion_from_config

    if config_path is None:
        return DriveLimits(), None
    try:
        motion, config = motion_from_config(config_path)
    except ValueError as exc:
        raise UsageError(f"{config_path}: {exc}") from None
    return DriveLimits.from_config(config["drive"], motion.theta_f, motion.t_f), motion


def cmd_curves(args) -> int:
    from .curves.standard import STANDARD_CURVES, standard_curve

    limits, motion = _drive_limits(args.config)
    rows = []
    for name, entry in STANDARD_CURVES.items():
        curve = standard_curve(name, args.points)
        drive = _drive_values(curve)
        rows.append(
            {
                "number": entry.number,
                "name": name,
                **drive,
                **({"drive_wheel": _wheel_values(drive, motion)} if motion else {}),
                "over_drive_limits": limits.broken(curve.samples),
                "confidence": entry.confidence,
                "source": entry.source,
            }
        )
    if args.json:
        print(json.dumps(rows, indent=2))
    else:
        _print_curves(args, rows, limits, motion)
    return 0


def _print_curves(args, rows: list[dict], limits: DriveLimits, motion) -> None:
    """The ``curves`` table; with a config (``motion``) the peaks on the wheel too, and the drive limits."""
    wheel_head = f" {'+A rad/s²':>10} {'-A rad/s²':>10} {'|J| rad/s³':>10} {'|A·V| rad²/s³':>13}" if motion else ""
    print(
        f"{'No':>2}  {'name':<28} {'Vm':>7} {'+A':>8} {'-A':>8} {'|J|':>8} {'|A·V|':>7}{wheel_head}  "
        f"{'confidence':<10} source"
    )
    for r in rows:
        mark = "  OVER " + "; ".join(r["over_drive_limits"]) if r["over_drive_limits"] else ""
        w = r.get("drive_wheel")
        wheel = (
            f" {w['A_max_rad_s2']:10.2f} {w['A_min_rad_s2']:10.2f} {w['J_abs_max_rad_s3']:10.1f} "
            f"{w['AV_abs_max_rad2_s3']:13.3f}"
            if w
            else ""
        )
        print(
            f"{r['number']:>2}  {r['name']:<28} {r['Vm']:7.4f} {r['A_max']:8.4f} {r['A_min']:8.4f} "
            f"{r['J_abs_max']:8.2f} "
            f"{r['AV_abs_max']:7.4f}{wheel}  {r['confidence']:<10} {r['source']}{mark}"
        )
    if motion:
        print(f"on the wheel: theta_f {motion.theta_f:g} rad in t_f {motion.t_f:g} s of {args.config}")
    if limits.active:
        print(
            "drive limits of " + str(args.config) + ": " + ", ".join(f"{k} {v:g}" for k, v in limits.as_dict().items())
        )
        print("drive limits on the wheel: " + _wheel_limits(limits, motion))


def _machine(args):
    """The motion and ``cfd`` section of ``evaluate``: a study config's (``--config``, else the schema's
    defaults), then the flags given; fills in ``args.evaluator``, ``args.t_r``, ``args.mesh`` and
    ``args.out`` (a CFD run's cases need a folder: ./sloshopt-evaluations unless given)."""
    from .study.export import motion_from_config

    try:
        motion, config = motion_from_config(args.config)
    except ValueError as exc:
        raise UsageError(f"{args.config}: {exc}" if args.config else str(exc)) from None
    cfd = dict(config["cfd"]) if args.config else {}
    args.drive = DriveLimits.from_config(config["drive"] if args.config else {}, motion.theta_f, motion.t_f)
    args.evaluator = args.evaluator or config["evaluator"]
    args.c_m = config["c_m"]
    args.t_r = config["t_r"] if args.t_r is None else args.t_r
    args.mesh = args.mesh or cfd.get("mesh", "study")
    geometry = dict(cfd.get("geometry", {}))
    if args.bottle is not None:
        from .foam.surface import SURFACE_SUFFIXES

        key = "surface" if Path(args.bottle).suffix.lower() in SURFACE_SUFFIXES else "profile"
        geometry = {key: args.bottle, "rest_level": geometry.get("rest_level", 0.025)}
    if args.rest_level is not None:
        geometry["rest_level"] = args.rest_level
    if geometry:
        cfd["geometry"] = geometry
    if (args.bottle is not None or args.rest_level is not None) and args.evaluator != "cfd":
        raise UsageError("--bottle and --rest-level need --evaluator cfd")
    if args.out is None and args.evaluator == "cfd":
        args.out = "sloshopt-evaluations"
    args.store_dir = _store_dir(args.store, config["store"])
    return motion, cfd


def _store_dir(option: str | None, section: dict) -> str | None:
    """The CFD runs' store: ``--store`` (a directory, or ``off``), else the config's ``store`` section."""
    from .study.settings import StoreSettings

    if option is not None:
        return None if option.lower() == "off" else option
    directory = StoreSettings.from_dict(section).directory
    return None if directory is None else str(directory)


def _evaluator(args, motion, cfd: dict, t_r: float | None = None):
    """The evaluator of ``args`` on ``motion`` (residual window from ``t_r``, default ``args.t_r``)."""
    from .physics.pendulum import PendulumParams

    t_r = args.t_r if t_r is None else t_r
    if args.evaluator == "surrogate":
        from .evaluators import SurrogateEvaluator
        from .study.config import liquid_damping_scale
        from .study.settings import CFDSection

        c_m = args.c_m * liquid_damping_scale(CFDSection.from_dict(cfd))  # the liquid's damping (docs/cfd.md)
        return SurrogateEvaluator(motion, PendulumParams(c_m=c_m, reading=args.reading), t_r)
    from .evaluators.cfd import CFDEvaluator, CFDSettings
    from .foam import FoamNotFound, find_openfoam

    # The settings first: a bad bottle is reported before anything else and before any case is written.
    settings = CFDSettings.from_dict(
        {**cfd, "mesh": args.mesh, "motion": motion, "t_r": t_r, "work_dir": args.out, "store": args.store_dir}
    )
    try:
        find_openfoam()
    except FoamNotFound as exc:
        raise UsageError(f"--evaluator cfd: {exc}") from None
    return CFDEvaluator(settings)


def _render_settings(args) -> dict:
    """CFD settings that keep the fields for ``--render``; UsageError before any run if it cannot render."""
    if args.evaluator != "cfd":
        raise UsageError("--render needs --evaluator cfd")
    from .figures.offscreen import OffscreenUnavailable, check_offscreen
    from .figures.render import FIELD_SETTINGS

    try:
        check_offscreen()
    except OffscreenUnavailable as exc:
        raise UsageError(f"--render: {exc}") from None
    return FIELD_SETTINGS


def _write_evaluation(curve, result, out_dir, t_f: float, t_r: float) -> Path:
    """The result JSON, its series CSV and a plot of the series in ``out_dir``."""
    from .evaluators.base import write_result
    from .figures.plots import plot_series

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    stem = re.sub(r"[^A-Za-z0-9._-]+", "-", curve.name).strip("-") or "curve"
    path = write_result(result, out_dir / f"{stem}.json")
    if result.series.size:
        plot_series(
            [(curve.name, result.t, result.series)],
            result.units,
            t_f,
            t_r,
            out_dir / f"{stem}.png",
            objectives=[(result.H1, result.H2)],
        )
    return path


def _broken_constraints(curve) -> list[str]:
    """The study's shape constraints the curve breaks (a study counts it infeasible, whatever H1, H2)."""
    from .optimize.genetics import DEFAULT_MAX_END_A, shape_violations

    monotone, end_A = shape_violations(curve.samples, DEFAULT_MAX_END_A)[0]
    broken = []
    if monotone > 0:
        broken.append(f"eq 24: min V = {curve.V.min():.4g} < 0")
    if end_A > 0:
        broken.append(f"eq 4: A(0) = {curve.A[0]:.4g}, A(1) = {curve.A[-1]:.4g}, allowed |A| <= {DEFAULT_MAX_END_A:g}")
    return broken


def _evaluation_setup(args):
    """The motion and ``cfd`` section of an ``evaluate`` run (``_machine``), ``--t-r`` checked against t_c
    and the fields ``--render`` keeps added."""
    motion, cfd = _machine(args)
    if not 0.0 <= args.t_r <= motion.t_c:
        raise UsageError(f"--t-r must be in [0, t_c = {motion.t_c:g}] s, got {args.t_r:g}")
    if args.render:
        cfd = {**cfd, **_render_settings(args)}
    return motion, cfd


def _evaluation_summary(args, curve, motion, result) -> dict:
    """What ``evaluate`` reports of ``result``: objectives, constraints, drive peaks (dimensionless and on
    the wheel), and the files written to ``args.out`` (``result_json``, ``rendered``)."""
    broken = _broken_constraints(curve) + args.drive.broken(curve.samples)
    drive = _drive_values(curve)
    summary = {
        "curve": curve.name,
        **result.summary(),
        "min_V": curve.check().min_V,
        "feasible": not broken,
        "broken_constraints": broken,
        "drive": drive,
        "drive_wheel": _wheel_values(drive, motion),
    }
    if args.out is not None:
        summary["result_json"] = str(_write_evaluation(curve, result, args.out, motion.t_f, args.t_r))
    if args.render and result.status in MEASURED:
        from .figures.render import render_evaluation

        stem = Path(summary["result_json"]).stem
        summary["rendered"] = [str(p) for p in render_evaluation(curve.name, result, args.out, stem, args.t_r)]
    return summary


def _print_evaluation(args, motion, result, summary: dict) -> None:
    """The ``evaluate`` summary as text lines."""
    drive, wheel, broken = summary["drive"], summary["drive_wheel"], summary["broken_constraints"]
    print(f"curve   {summary['curve']}")
    print(f"status  {result.status}{'  (' + result.message + ')' if result.message else ''}")
    print(f"H1      {_fmt(result.H1)} {result.units}   (max over [0, t_c])")
    print(f"H2      {_fmt(result.H2)} {result.units}   (max over [t_r, t_c], t_r = {args.t_r:g} s)")
    print(f"min V   {_fmt(summary['min_V'])}   (eq 24 wants >= 0)")
    print(
        f"drive   Vm {drive['Vm']:.4g}  +A {drive['A_max']:.4g}  -A {drive['A_min']:.4g}  "
        f"|J| {drive['J_abs_max']:.4g}  "
        f"|A·V| {drive['AV_abs_max']:.4g}   (dimensionless)"
    )
    print(
        f"wheel   +A {wheel['A_max_rad_s2']:.4g}  -A {wheel['A_min_rad_s2']:.4g} rad/s²  "
        f"|J| {wheel['J_abs_max_rad_s3']:.4g} rad/s³  "
        f"|A·V| {wheel['AV_abs_max_rad2_s3']:.4g} rad²/s³   (theta_f {motion.theta_f:g} rad in t_f {motion.t_f:g} s)"
    )
    limits = (
        ""
        if not args.drive.active
        else ", drive limits of " + ", ".join(f"{k} {v:g}" for k, v in args.drive.as_dict().items())
    )
    print(
        "limits  "
        + (f"feasible (eqs 4, 24{limits})" if not broken else f"INFEASIBLE in a study: breaks {'; '.join(broken)}")
    )
    if args.drive.active:
        print("        drive limits on the wheel: " + _wheel_limits(args.drive, motion))
    for key, label in (("cells", "cells"), ("wall_time_s", "wall s")):
        if key in summary:
            print(f"{label:<7} {summary[key]}")
    if result.info.stored:
        print(f"stored  result {result.info.stored[:8]} taken from the store {args.store_dir}: no run")
    if "result_json" in summary:
        print(f"written {summary['result_json']} (+ series CSV and plot)")
    if "rendered" in summary:
        print(f"rendered {', '.join(summary['rendered'])}")


def cmd_evaluate(args) -> int:
    curve = _checked(args.spec, args.points)
    motion, cfd = _evaluation_setup(args)
    result = _evaluator(args, motion, cfd).evaluate([curve])[0]
    summary = _evaluation_summary(args, curve, motion, result)
    if args.json:
        print(json.dumps(summary))
    else:
        _print_evaluation(args, motion, result, summary)
    return 0 if result.status in MEASURED else 1


def cmd_speedup(args) -> int:
    from .curves.specs import resolve_spec
    from .study.speedup import SpeedupSearch, find_speedup

    curve, reference = resolve_spec(args.spec, args.points), resolve_spec(args.reference, args.points)
    for c in (curve, reference):
        if not c.check().ok:
            raise CurveError(f"{c.name}: " + "; ".join(c.check().errors))
    motion, cfd = _machine(args)

    def evaluate(c, m, t_r):
        result = _evaluator(args, m, cfd, t_r).evaluate([c])[0]
        print(
            f"sloshopt: {c.name} at t_f = {m.t_f:.4g} s: {result.status}, H1 {_fmt(result.H1, 4)} "
            f"H2 {_fmt(result.H2, 4)} {result.units}"
            + (f" (stored result {result.info.stored[:8]})" if result.info.stored else ""),
            file=sys.stderr,
            flush=True,
        )
        return result

    found = find_speedup(evaluate, curve, reference, SpeedupSearch(motion, args.t_r, rel_tol=args.tol))
    out = {"curve": curve.name, "reference": reference.name, "evaluator": args.evaluator, **found.as_dict()}
    if args.json:
        print(json.dumps(out))
    else:
        print(f"curve      {curve.name} against {reference.name} ({args.evaluator})")
        print(
            f"reference  H1 {_fmt(found.reference_H1)} H2 {_fmt(found.reference_H2)} {found.units} "
            f"at t_f = {found.design_t_f_s:g} s, cycle {found.cycle_s:g} s"
        )
        if found.status == "found":
            print(f"t_f        {found.t_f_s:.4g} s   ({found.message})")
            print(f"index time {-100 * found.index_time_reduction:+.1f} %")
            print(
                f"throughput {100 * found.throughput_gain:+.1f} %   (dwell t_c - t_f = "
                f"{found.cycle_s - found.design_t_f_s:g} s kept)"
            )
        else:
            print(f"result     {found.status}: {found.message}")
        print(f"runs       {found.evaluations}")
    return 0 if found.status == "found" else 1


def cmd_paper_section4(args) -> int:
    import time

    import numpy as np

    from .optimize.paper import PAPER_RESULTS, Section4Settings, run_section4, summarize
    from .physics.pendulum import PendulumParams

    settings = Section4Settings(monotone=args.monotone)

    def progress(done, total):
        print(f"\r  runs {done}/{total}", end="" if done < total else "\n", file=sys.stderr, flush=True)

    start = time.perf_counter()
    best = run_section4(
        args.runs, args.seed, settings, pendulum=PendulumParams(reading=args.reading), progress=progress
    )
    wall = time.perf_counter() - start
    table = summarize(best)
    if args.out:
        np.savetxt(
            args.out,
            np.column_stack([best["proposed"], best["existing"]]),
            delimiter=",",
            header="proposed_rad,existing_rad",
            comments="",
            fmt="%.10g",
        )
    if args.json:
        print(
            json.dumps(
                {
                    "runs": args.runs,
                    "seed": args.seed,
                    "reading": args.reading,
                    "monotone": args.monotone,
                    "wall_s": wall,
                    "ours": table,
                    "paper": PAPER_RESULTS,
                }
            )
        )
        return 0
    print(
        f"Section IV: {args.runs} runs per algorithm, seed {args.seed}, reading {args.reading}, "
        f"{'min V >= 0 enforced' if args.monotone else 'no monotonicity constraint (as eq 16)'}; {wall:.1f} s"
    )
    print(f"{'':<22}{'min':>9}{'mean':>9}{'max':>9}   (max |phi|, rad)")
    for algo in ("proposed", "existing"):
        print(f"{algo + ' (this run)':<22}" + "".join(f"{v:9.4f}" for v in table[algo]))
        print(f"{algo + ' (paper)':<22}" + "".join(f"{v:9.4f}" for v in PAPER_RESULTS[algo]))
    return 0


def _checked(spec: str, points: int):
    """The curve of a SPEC, with its dwell-rise-dwell warnings on stderr; CurveError if unusable."""
    from .curves.specs import resolve_spec

    curve = resolve_spec(spec, points)
    check = curve.check()
    if not check.ok:
        raise CurveError("; ".join(check.errors))
    for warning in check.warnings:
        print(f"sloshopt: warning: {warning}", file=sys.stderr)
    return curve


def cmd_export(args) -> int:
    from .study.export import format_csv, format_json
    from .study.machine import export_machine

    machine = export_machine(args.spec, args.config)
    motion = machine.motion
    curve = _checked(args.spec, machine.n_points)
    if args.format == "json":
        text = format_json(curve, motion, args.rate, args.units)
    else:
        text = format_csv(curve, motion, args.rate, args.units, args.table, comments=not args.plain)
    if args.output in (None, "-"):
        sys.stdout.write(text)
    else:
        try:
            with open(args.output, "w") as fh:
                fh.write(text)
        except OSError as exc:
            raise UsageError(f"cannot write {args.output}: {exc.strerror or exc}") from None
    return 0


def cmd_plot(args) -> int:
    from pathlib import Path

    from .figures.plots import check_curve_count, plot_curves

    if Path(args.output).suffix.lower() != ".png":
        raise UsageError(f"-o must name a .png file, got {args.output}")
    if (args.bottle is None) == (not args.specs):
        raise UsageError("give curve SPECs or --bottle PATH (not both)")
    try:
        if args.bottle is not None:
            from .figures.bottle import plot_bottle
            from .foam.geometry import read_bottle
            from .foam.mesh import PRESETS

            plot_bottle(read_bottle(args.bottle, args.rest_level), PRESETS[args.mesh], args.output, title=args.title)
            return 0
        check_curve_count(len(args.specs))
        plot_curves([_checked(spec, args.points) for spec in args.specs], args.output, title=args.title)
    except OSError as exc:
        raise UsageError(f"cannot write {args.output}: {exc.strerror or exc}") from None
    return 0


def _add_points(p) -> None:
    """The ``--points`` option: the grid a curve is sampled on."""
    p.add_argument(
        "--points",
        type=POINTS,
        default=DEFAULT_POINTS,
        help=f"grid points on T in [0, 1], {MIN_POINTS} to {MAX_POINTS}; a curve CSV is resampled onto them",
    )


def _add_verbose(p, dest: str) -> None:
    """The ``-v`` option (counted) under ``dest``: on the program and on every command, so it may stand
    before or after the command (``_verbosity`` adds the two)."""
    p.add_argument(
        "-v",
        "--verbose",
        action="count",
        default=0,
        dest=dest,
        help="show the traceback of an error and the log on stderr (INFO; -vv: DEBUG)",
    )


def _add_operating_point(p) -> None:
    """The options that set where a curve is evaluated: evaluator, machine (--config), bottle, mesh, t_r."""
    p.add_argument(
        "--evaluator",
        choices=("surrogate", "cfd"),
        default=None,
        help="default surrogate, or the --config file's evaluator",
    )
    p.add_argument(
        "--reading",
        choices=("physical", "paper"),
        default="physical",
        help="surrogate model reading (see docs/method.md)",
    )
    p.add_argument(
        "--mesh",
        choices=MESH_CHOICES,
        default=None,
        help="CFD mesh preset (default study, or the --config file's cfd.mesh)",
    )
    p.add_argument(
        "--bottle",
        metavar="PATH",
        default=None,
        help="CFD bottle: a profile CSV z_m,r_m from the cut to the mouth, or a closed surface "
        "(.stl, .obj, .ply, .off, .vtk, .vtu; metres) (docs/bottles.md)",
    )
    p.add_argument(
        "--rest-level",
        type=float,
        default=None,
        help="CFD rest level, m above the cut (default 0.025, or the --config file's)",
    )
    p.add_argument(
        "--config",
        metavar="CONFIGFILE",
        default=None,
        help="study config giving the motion (R_w, theta_f, t_f, t_c, tau), t_r and the cfd section; "
        "flags given override it",
    )
    p.add_argument(
        "--out",
        default=None,
        help="folder for the result JSON, its series CSV and plot, and CFD cases "
        "(CFD default ./sloshopt-evaluations; surrogate: none written unless given)",
    )
    _add_store(p)
    p.add_argument(
        "--t-r",
        type=_bounded(float, 0.0, math.inf, " s, and at most t_c"),
        default=None,
        help="start of the residual-vibration window, s (default 0.6, or the --config file's)",
    )
    _add_points(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")


def _add_store(p) -> None:
    """The ``--store`` option: where CFD results are taken from and kept (``evaluators.store``)."""
    p.add_argument(
        "--store",
        metavar="DIR",
        default=None,
        help="CFD: the store of results a run is taken from and kept in, or off "
        "(default the --config file's store section: $SLOSHOPT_STORE, else .sloshopt-store in the checkout)",
    )


def _add_curves(sub) -> None:
    p = sub.add_parser("curves", help="list the standard cam curves of Table I")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    _add_points(p)
    p.add_argument(
        "--config",
        metavar="FILE",
        default=None,
        help="a study config: mark the curves over its drive limits (default: no limits)",
    )
    p.set_defaults(func=cmd_curves)


def _add_evaluate(sub) -> None:
    p = sub.add_parser("evaluate", help="evaluate one curve: H1, H2")
    p.add_argument("spec", metavar="SPEC", help="standard name, universal:T1,...,T6, or a curve CSV path")
    _add_operating_point(p)
    p.add_argument(
        "--render",
        action="store_true",
        help="CFD: keep the fields every 10 ms and write pictures of the liquid at the H1 and H2 instants, "
        "a frame strip of the cycle and the free surface as a ParaView series (.pvd)",
    )
    p.set_defaults(func=cmd_evaluate)


def _add_speedup(sub) -> None:
    p = sub.add_parser("speedup", help="the shortest index time at which a curve sloshes no more than a reference")
    p.add_argument("spec", metavar="SPEC", help="standard name, universal:T1,...,T6, or a curve CSV path")
    p.add_argument(
        "--reference",
        metavar="SPEC",
        default="modified-sine",
        help="the curve to match at the config's t_f (default modified-sine)",
    )
    _add_operating_point(p)
    p.add_argument(
        "--tol",
        type=_bounded(float, 1e-4, 0.2),
        default=0.005,
        help="width of the final bracket as a fraction of t_f (default 0.005)",
    )
    p.set_defaults(func=cmd_speedup)


def _add_paper_section4(sub) -> None:
    p = sub.add_parser("paper-section4", help="rerun the paper's Section IV comparison (Table III)")
    p.add_argument("--runs", type=_bounded(int, 1, 100_000), default=1000, help="runs of each algorithm")
    p.add_argument("--seed", type=_bounded(int, 0, 2**32 - 1), default=1, help="seed of the random draws")
    p.add_argument(
        "--reading",
        choices=("physical", "paper"),
        default="paper",
        help="surrogate reading (default paper: the one under which Section IV's magnitudes arise)",
    )
    p.add_argument("--monotone", action="store_true", help="also reject proposed children with min V < 0")
    p.add_argument("--out", help="write each run's best values to this CSV (default: none written)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=cmd_paper_section4)


def _add_export(sub) -> None:
    p = sub.add_parser("export", help="a curve as the machine's motion table or cam table (CSV or JSON)")
    p.add_argument("spec", metavar="SPEC", help="standard name, universal:T1,...,T6, or a curve CSV path")
    p.add_argument("--format", choices=("csv", "json"), default="csv", help="csv: one table; json: both tables")
    p.add_argument(
        "--table",
        choices=("motion", "cam"),
        default="motion",
        help="CSV table: motion (time, theta_ref, velocity, acceleration) or cam (master 0..360 deg, theta_ref)",
    )
    p.add_argument(
        "--rate",
        type=_bounded(float, MIN_RATE, MAX_RATE, " Hz"),
        default=1000.0,
        help="controller sample rate, Hz; rate * t_c must be a whole number",
    )
    p.add_argument("--units", choices=("deg", "rad"), default="deg", help="wheel angle unit (default deg)")
    p.add_argument("--plain", action="store_true", help="CSV without the '#' comment lines (header row only)")
    p.add_argument("-o", "--output", help="output file (default stdout)")
    p.add_argument(
        "--config",
        metavar="CONFIGFILE",
        help="study config giving the machine (theta_f, t_f, t_c); needed unless SPEC is a curve file in a "
        "study's results folder, whose machine.json gives it (a --config must agree with it)",
    )
    p.set_defaults(func=cmd_export)


def _add_plot(sub) -> None:
    p = sub.add_parser("plot", help="draw S, V, A, J of curves on shared axes, or a bottle (--bottle)")
    p.add_argument("specs", nargs="*", metavar="SPEC", help="standard name, universal:T1,...,T6, or a curve CSV path")
    p.add_argument("-o", "--output", required=True, help="PNG file to write")
    p.add_argument("--title", default="", help="title above the legend (default: none)")
    _add_points(p)
    p.add_argument(
        "--bottle",
        metavar="PATH",
        default=None,
        help="instead of curves: a bottle profile CSV or surface file, drawn with its mesh cut(s) and rest level",
    )
    p.add_argument("--rest-level", type=float, default=0.025, help="with --bottle: rest level, m above the cut")
    p.add_argument("--mesh", choices=MESH_CHOICES, default="study", help="with --bottle: mesh preset")
    p.set_defaults(func=cmd_plot)


COMMANDS = (_add_curves, _add_evaluate, _add_speedup, _add_paper_section4, _add_export, _add_plot)
"""The functions that add each command's parser, in the order of the help."""


def build_parser() -> argparse.ArgumentParser:
    from importlib.metadata import version

    parser = _Parser(prog="sloshopt", description="Optimize cam curves of bottling machines against liquid sloshing.")
    parser.add_argument("--version", action="version", version=f"sloshopt {version('sloshopt')}")
    _add_verbose(parser, "verbose")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for add_command in COMMANDS:
        add_command(sub)
    for command in sub.choices.values():
        _add_verbose(command, "verbose_in_command")
    return parser


def _verbosity(args) -> int:
    """How often -v was given, before and after the command."""
    return args.verbose + args.verbose_in_command


@contextmanager
def _log_to_stderr(verbosity: int):
    """Within the block, the library's log records (the ``sloshopt`` loggers) of INFO and up (DEBUG from
    ``verbosity`` 2) go to stderr, one plain line each; nothing changes at ``verbosity`` 0."""
    if not verbosity:
        yield
        return
    logger = logging.getLogger(__package__)
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter("%(levelname)s %(name)s: %(message)s"))
    level = logger.level
    logger.addHandler(handler)
    logger.setLevel(logging.DEBUG if verbosity > 1 else logging.INFO)
    try:
        yield
    finally:
        logger.removeHandler(handler)
        logger.setLevel(level)


def _one_line(exc: BaseException) -> str:
    """The message of ``exc`` on one line."""
    return " ".join(str(exc).split())


def _report_unexpected(exc: Exception, verbosity: int) -> None:
    """An error that is no bad input (a bug): one line on stderr, after the traceback with -v."""
    what = f"{type(exc).__name__}: {_one_line(exc)}"
    if verbosity:
        traceback.print_exception(exc, file=sys.stderr)
        print(f"sloshopt: unexpected error: {what}", file=sys.stderr)
    else:
        print(f"sloshopt: unexpected error: {what} (rerun with -v for the traceback)", file=sys.stderr)


def main(argv=None) -> int:
    """Run one command; a stop signal ends it with one line and 128 + the signal's number
    after the tools it started are stopped (``foam.run``), writing no result."""
    argv = sys.argv[1:] if argv is None else list(argv)
    verbosity = 0
    try:
        with raising_stop_signals():
            parser = build_parser()
            if not argv:
                parser.print_help(sys.stderr)
                return 2
            args = parser.parse_args(argv)
            verbosity = _verbosity(args)
            with _log_to_stderr(verbosity):
                return args.func(args)
    except (UsageError, CurveError, ValueError) as exc:
        if verbosity:
            traceback.print_exception(exc, file=sys.stderr)
        print(f"sloshopt: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # the reader went away (`sloshopt curves | head`): nothing more to say
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
    except (KeyboardInterrupt, Interrupted) as exc:
        signum = getattr(exc, "signum", signal.SIGINT)
        print(f"sloshopt: interrupted ({signal_name(signum)}); no result written", file=sys.stderr)
        return 128 + signum
    except Exception as exc:
        _report_unexpected(exc, verbosity)
        return 1


if __name__ == "__main__":
    sys.exit(main())
