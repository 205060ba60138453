"""The report's workflow steps: a study's files in, a figure or table out.

Each ``*_step`` takes, by keyword, the settings its rule declares as ``params`` (``StudyFacts``, the
study's ``Evaluation``) and the paths of its inputs and outputs (those of the optimum and the modified
sine as one ``OptimumFiles``), and calls a plot function of ``plots``, ``screening`` or ``speedup``.
"""

from __future__ import annotations

import csv
import dataclasses
import json
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np

from ..curves.curve import Curve, write_curve_csv
from ..curves.standard import STANDARD_CURVES
from ..evaluators import CFDEvaluator
from ..evaluators.base import Status, read_result
from ..foam.run import trim_case
from ..optimize.genetics import shape_violations
from ..optimize.model import accuracy
from ..physics.motion import MotionParams
from ..physics.pendulum import NUMBA_LOCK
from ..study.envelope import OperatingPoint
from ..study.evaluation import Evaluation
from ..study.records import (
    float_repr,
    read_population,
    read_predictions,
    read_seeds,
    read_verdicts,
    write_csv,
    write_log,
)
from ..study.speedup import SpeedupSearch, find_speedup, shifted_motion
from ..study.steps import evaluate_batch
from . import render
from .plots import ParetoData, plot_convergence, plot_curves, plot_pareto, plot_series, quantity_label
from .screening import plot_confirmation, plot_model_accuracy
from .speedup import plot_speedup, probe_rows

__all__ = [
    "STANDARDS_HEADER",
    "ACCURACY_HEADER",
    "StudyFacts",
    "OptimumFiles",
    "infeasibility",
    "standards_step",
    "pareto_step",
    "curves_step",
    "series_step",
    "convergence_step",
    "model_accuracy_step",
    "confirmation_step",
    "liquid_step",
    "speedup_step",
]


def _read_csv(path) -> list[dict]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def _read_json(path) -> dict:
    return json.loads(Path(path).read_text())


class StudyFacts(NamedTuple):
    """What the report says of its study (a report rule's ``params``; a tuple, so that Snakemake records
    it and reruns the rule when it changes, which it does not for a dataclass).

    study: the study's name; evaluator: ``surrogate`` or ``cfd``; population: survivors per generation;
    max_end_A: the largest end acceleration |A(1)| of a feasible curve (config ``max_end_acceleration``);
    confirm_mesh: the confirmation's mesh (``none``: no confirmation).
    """

    study: str
    evaluator: str
    population: int
    max_end_A: float
    confirm_mesh: str


@dataclass(frozen=True)
class OptimumFiles:
    """Where the report finds the optimum and the modified sine: the optimum rule's record
    (``optimum.json``), the last generation's survivors (which hold the optimum's curve) and the seed curves
    (``seeds.npz``)."""

    optimum_json: str | Path
    survivors_npz: str | Path
    seeds_npz: str | Path

    def optimum(self) -> tuple[dict, Curve]:
        """The optimum's record and its curve, found by id among the last generation's survivors."""
        opt = _read_json(self.optimum_json)
        surv = read_population(self.survivors_npz)
        return opt, Curve(surv["samples"][list(surv["ids"]).index(opt["id"])], opt["id"])

    def seeds(self) -> tuple[list[str], np.ndarray]:
        """The seed curves' names and samples (n_seeds, n_points)."""
        names, samples = read_seeds(self.seeds_npz)
        return [str(n) for n in names], samples

    def modified_sine(self) -> Curve:
        """The modified sine, from the seed curves."""
        names, samples = self.seeds()
        return Curve(samples[names.index("modified-sine")], "modified-sine")


def _standard_numbers() -> dict[str, int]:
    return {name: entry.number for name, entry in STANDARD_CURVES.items()}


def _fnum(x) -> str:
    return "" if x is None or not np.isfinite(x) else f"{float(x):.6g}"


def infeasibility(violations, over_drive=()) -> str:
    """Why a curve with shape-constraint values ``violations`` (min V, end A; feasible <= 0) and the drive
    limits it breaks (``DriveLimits.broken``) is infeasible; "" if it is not."""
    why = list(over_drive)
    if violations[1] > 0:
        why.append("end acceleration ≠ 0 (eq 4)")
    if violations[0] > 0:
        why.append(f"min V = {-violations[0]:.2g} < 0 (eq 24)")
    return "; ".join(why)


STANDARDS_HEADER = [
    "no",
    "curve",
    "H1",
    "H2",
    "units",
    "H1_vs_modified_sine",
    "H2_vs_modified_sine",
    "feasible",
    "Vm",
    "A_max",
    "A_min",
    "J_abs_max",
    "AV_abs_max",
    "source",
]


def _seed_values(evaluation: Evaluation, names, samples, population_csv, verdicts_csv) -> tuple[dict, dict, int]:
    """Each seed's (H1, H2) by name, where they come from, and how many seeds generation 0 left out.

    A seed's H1, H2 are its generation-0 verdict when it is among the first individuals of generation 0
    (parent1 names it); a seed left out of generation 0 is evaluated here when the evaluation is the
    surrogate's (NaN, not evaluated, on a CFD study).
    """
    by_name = {p["parent1"]: p["id"] for p in _read_csv(population_csv) if p["parent1"] not in ("bred", "")}
    verdicts = {r["id"]: r for r in _read_csv(verdicts_csv)}
    values, sources = {}, {}
    for name in names:
        v = verdicts.get(by_name.get(name, ""))
        if v is not None:
            values[name] = (float(v["H1"]), float(v["H2"])) if v["status"] == Status.OK else (np.nan, np.nan)
            sources[name] = f"generation 0 ({by_name[name]}, {v['status']})"
    missing = [k for k, n in enumerate(names) if n not in values]
    if missing and evaluation.evaluator == "surrogate":
        with NUMBA_LOCK:
            results = evaluate_batch(evaluation, [Curve(samples[k], names[k]) for k in missing])
        for k, r in zip(missing, results):
            values[names[k]] = (r.H1, r.H2) if r.ok else (np.nan, np.nan)
            sources[names[k]] = f"evaluated for the report ({r.status}; not in generation 0)"
    for k in missing:
        values.setdefault(names[k], (np.nan, np.nan))
        sources.setdefault(names[k], "not evaluated (not in generation 0 of this study)")
    return values, sources, len(missing)


def _standards_row(no, name, h, *, ref, units, why, curve: Curve, source) -> dict:
    """One row of the standards table: curve ``name``'s H1, H2 ``h`` and their ratios to ``ref`` (the
    modified sine's), why it is infeasible (``why``; "" if feasible), its maxima and ``source``."""
    m = curve.maxima()
    return {
        "no": no,
        "curve": name,
        "H1": _fnum(h[0]),
        "H2": _fnum(h[1]),
        "units": units,
        "H1_vs_modified_sine": _fnum(h[0] / ref[0]) if np.isfinite(ref[0]) else "",
        "H2_vs_modified_sine": _fnum(h[1] / ref[1]) if np.isfinite(ref[1]) else "",
        "feasible": "yes" if not why else f"no: {why}",
        "Vm": f"{m['Vm']:.4f}",
        "A_max": f"{m['Am']:.4f}",
        "A_min": f"{-m['Am-']:.4f}",
        "J_abs_max": f"{m['Jm']:.2f}",
        "AV_abs_max": f"{m['AVm']:.4f}",
        "source": source,
    }


def _optimum_row(opt: dict, curve: Curve, ref, confirmed_csv, confirm_mesh: str) -> dict:
    """The optimum's row of the standards table: its ratios are to ``ref`` (the modified sine's H1, H2 in
    the loop), or, when the optimum was chosen from a confirmation's table ``confirmed_csv``, to the
    modified sine confirmed on the same mesh."""
    name, h, source = f"optimum {opt['id']}", (opt["H1"], opt["H2"]), f"Pareto set, rule {opt['rule']}"
    if confirmed_csv is None:
        return _standards_row("opt", name, h, ref=ref, units=opt["units"], why="", curve=curve, source=source)
    ms = next(r for r in _read_csv(confirmed_csv) if r["slot"] == "modified-sine")
    zero = opt.get("values") == "extrapolated"  # chosen on the zero-step values: the ratios are of those
    h1, h2 = ("H1_extrapolated", "H2_extrapolated") if zero else ("H1", "H2")
    source = (
        f"{source}, confirmed on mesh {confirm_mesh}"
        + (", extrapolated to zero step" if zero else "")
        + "; its ratios are to the modified sine confirmed there "
        f"(H1 {_fnum(float(ms[h1]))}, H2 {_fnum(float(ms[h2]))} {opt['units']})"
    )
    ref = (float(ms[h1]), float(ms[h2]))
    return _standards_row("opt", name, h, ref=ref, units=opt["units"], why="", curve=curve, source=source)


def standards_step(
    *,
    facts: StudyFacts,
    evaluation: Evaluation,
    optimum: OptimumFiles,
    population_csv,
    verdicts_csv,
    confirmed_csv,
    out_csv,
    log=None,
) -> list[dict]:
    """Table of H1, H2 of the optimum and every seed curve (the 16 standard curves and any extras).

    A seed's H1, H2 are its generation-0 verdict, or, for a seed left out of generation 0 (population <
    number of seeds), its evaluation here with the surrogate (``evaluation``, the study's; a CFD study
    reports it as not evaluated).  A seed is feasible when it keeps the shape constraints
    (``facts.max_end_A``) and ``evaluation.drive``.  ``confirmed_csv`` (a confirmation's table, or None):
    the optimum was chosen from it, so its row is compared with the modified sine confirmed on the same
    mesh, not with the loop's.
    """
    names, samples = optimum.seeds()
    values, sources, n_missing = _seed_values(evaluation, names, samples, population_csv, verdicts_csv)
    feasible = [
        infeasibility(v, evaluation.drive.broken(x))
        for v, x in zip(shape_violations(samples, facts.max_end_A), samples)
    ]
    ref = values.get("modified-sine", (np.nan, np.nan))
    opt, opt_curve = optimum.optimum()
    numbers = _standard_numbers()
    rows = [_optimum_row(opt, opt_curve, ref, confirmed_csv, facts.confirm_mesh)]
    for k, name in enumerate(names):
        rows.append(
            _standards_row(
                numbers.get(name, "extra"),
                name,
                values[name],
                ref=ref,
                units=opt["units"],
                why=feasible[k],
                curve=Curve(samples[k]),
                source=sources[name],
            )
        )
    with open(out_csv, "w", newline="") as fh:
        writer = csv.DictWriter(fh, STANDARDS_HEADER)
        writer.writeheader()
        writer.writerows(rows)
    write_log(log, f"{len(rows)} rows: optimum and {len(names)} seed curves ({n_missing} not in generation 0)")
    return rows


def _generation_points(population_npzs, verdicts_csvs, max_end_A: float):
    """Per generation: (feasible ok points (m, 2)); and all infeasible ok points (shape constraints with
    ``max_end_A``)."""
    gens, bad = [], []
    for pop_path, ver_path in zip(population_npzs, verdicts_csvs):
        pop = read_population(pop_path)
        ver = _read_csv(ver_path)
        F = np.array([[float(v["H1"]), float(v["H2"])] if v["status"] == Status.OK else [np.nan, np.nan] for v in ver])
        ok = np.all(np.isfinite(F), axis=1)
        feasible = np.all(shape_violations(pop["samples"], max_end_A) <= 0, axis=1)
        gens.append(F[ok & feasible])
        bad.append(F[ok & ~feasible])
    return gens, np.vstack(bad) if bad else np.empty((0, 2))


def pareto_step(
    *, facts: StudyFacts, population_npzs, verdicts_csvs, pareto_csv, standards_csv, optimum_json, out_png, log=None
):
    """The Pareto figure of a study from its generation files, pareto.csv and the standards table."""
    gens, bad = _generation_points(population_npzs, verdicts_csvs, facts.max_end_A)
    front = np.array([[float(r["H1"]), float(r["H2"])] for r in _read_csv(pareto_csv)]).reshape(-1, 2)
    std = [
        (
            r["no"],
            float(r["H1"] or "nan"),
            float(r["H2"] or "nan"),
            r["feasible"].removeprefix("no: ").removeprefix("yes"),
        )
        for r in _read_csv(standards_csv)
        if r["no"] != "opt"
    ]
    opt = _read_json(optimum_json)
    pareto = ParetoData(
        gens,
        front,
        units=opt["units"],
        standards=std,
        optimum=(opt["id"], opt["H1"], opt["H2"]),
        infeasible=bad,
        rule=opt["rule"],
        title=f"study {facts.study}: {len(gens)} generations × {facts.population} ({facts.evaluator})",
    )
    data = plot_pareto(pareto, out_png)
    write_log(
        log,
        f"Pareto figure: {sum(len(g) for g in gens)} feasible points, front of {len(front)}, {len(std)} seed curves",
    )
    return data


def curves_step(*, optimum: OptimumFiles, out_png, out_csv=None, log=None) -> dict:
    """The paper's Fig. 6: S, V, A, J of the optimum and the modified sine; the optimum's curve CSV."""
    opt, curve = optimum.optimum()
    ms = optimum.modified_sine()
    data = plot_curves(
        [curve, ms],
        out_png,
        [f"optimum {opt['id']}", "modified sine"],
        title=f"optimum ({opt['rule']}) and the modified sine",
    )
    if out_csv is not None:
        write_curve_csv(curve, out_csv)
    write_log(log, "; ".join(data["legend"]))
    return data


def series_step(
    *, evaluation: Evaluation, optimum: OptimumFiles, reference_json, results_dir, out_png, log=None
) -> dict:
    """The paper's Fig. 7: the evaluator's series (phi(t) or h_max(t)) of the optimum and the modified sine.

    Surrogate: both curves re-evaluated with ``evaluation`` (the study's).  CFD: the
    optimum's run is the optimum record's ``result_json`` (under
    ``results_dir``), the modified sine's is ``reference_json`` (None when the
    study has no run of it).
    """
    opt, curve = optimum.optimum()
    ms = optimum.modified_sine()
    labels = [f"optimum {opt['id']}", "modified sine"]
    if evaluation.evaluator == "surrogate":
        with NUMBA_LOCK:
            results = evaluation.new_evaluator().evaluate([curve, ms])
    else:
        paths = [Path(results_dir) / opt["result_json"]] + ([Path(reference_json)] if reference_json else [])
        results = [read_result(p) for p in paths]
        labels = labels[: len(results)]
    kept = [(lab, r) for lab, r in zip(labels, results) if r.series.size]
    units = results[0].units if results else opt["units"]
    data = plot_series(
        [(lab, r.t, r.series) for lab, r in kept],
        units,
        evaluation.motion.t_f,
        evaluation.t_r,
        out_png,
        title=f"{quantity_label(units)} over one cycle",
        objectives=[(r.H1, r.H2) for _, r in kept],
    )
    write_log(
        log,
        "; ".join(
            f"{lab}: H1 {h1:.6g} H2 {h2:.6g} {units}" for lab, h1, h2 in zip(data["labels"], data["H1"], data["H2"])
        ),
    )
    return data


def convergence_step(*, study: str, history_csv, out_png, log=None) -> dict:
    """Hypervolume and best H1, H2 per generation from history.csv, of the study named ``study``."""
    rows = _read_csv(history_csv)

    def col(key):
        return [float(r[key]) if r[key] not in ("", "None") else np.nan for r in rows]

    units = rows[-1]["units"] if rows else ""
    data = plot_convergence(
        col("generation"),
        col("hypervolume"),
        col("best_H1"),
        col("best_H2"),
        units,
        out_png,
        title=f"study {study}: convergence over {len(rows)} generations",
    )
    write_log(log, f"convergence: {len(rows)} generations, final hypervolume {data['hypervolume'][-1]:.6g} {units}²")
    return data


# -- screened studies and their confirmation ---------------------------------------------

ACCURACY_HEADER = [
    "generation",
    "evaluated",
    "model_rho_H1",
    "model_rho_H2",
    "model_rel_err_H1",
    "model_rel_err_H2",
    "cumulative_rho_H1",
    "cumulative_rho_H2",
    "cumulative_n",
    "surrogate_rho_H1",
    "surrogate_rho_H2",
    "model_f1_Hz",
]


def model_accuracy_step(
    *, study: str, history_csv, predictions_csvs, verdicts_csvs, out_csv, out_png, log=None
) -> list[dict]:
    """The model's held-out accuracy per generation and over all its predictions so far, as a table and a figure.

    ``predictions_csvs``, ``verdicts_csvs``: generations 1 .. last (the screened ones).  A
    prediction counts when the model (not the fallback rule) made it and the run is ok.
    """
    history = {int(r["generation"]): r for r in _read_csv(history_csv)}
    rows, pred_all, true_all = [], [], []
    for pred_path, ver_path in zip(predictions_csvs, verdicts_csvs):
        pred = read_predictions(pred_path)
        for r in read_verdicts(ver_path):
            p = pred[r.info.id]
            if p["model"] == "gp":
                pred_all.append([p["pred_H1"], p["pred_H2"]])
                true_all.append([r.H1, r.H2] if r.ok else [np.nan, np.nan])
        g = int(Path(ver_path).parent.name.removeprefix("gen"))
        cum = accuracy(np.array(pred_all).reshape(-1, 2), np.array(true_all).reshape(-1, 2))
        h = history[g]
        rows.append(
            {
                "generation": g,
                "evaluated": len(pred),
                **{k: h.get(k) for k in ACCURACY_HEADER[2:6]},
                "cumulative_rho_H1": cum["rho_H1"],
                "cumulative_rho_H2": cum["rho_H2"],
                "cumulative_n": int(np.isfinite(np.array(true_all).reshape(-1, 2)).all(axis=1).sum()),
                "surrogate_rho_H1": h.get("surrogate_rho_H1"),
                "surrogate_rho_H2": h.get("surrogate_rho_H2"),
                "model_f1_Hz": h.get("model_f1_Hz"),
            }
        )
    write_csv(
        out_csv,
        ACCURACY_HEADER,
        ([r[k] if not isinstance(r[k], float) else float_repr(r[k]) for k in ACCURACY_HEADER] for r in rows),
    )
    plot_model_accuracy(
        [{k: ("" if v is None else str(v)) for k, v in r.items()} for r in rows],
        out_png,
        title=f"study {study}: held-out accuracy of the model",
    )
    if log is not None and rows:
        last = rows[-1]
        Path(log).write_text(
            f"last generation: model rho H1 {last['model_rho_H1']} H2 {last['model_rho_H2']}; over all "
            f"{last['cumulative_n']} predictions: rho H1 {last['cumulative_rho_H1']} H2 "
            f"{last['cumulative_rho_H2']}; surrogate rho H1 {last['surrogate_rho_H1']} "
            f"H2 {last['surrogate_rho_H2']}\n"
        )
    return rows


def confirmation_step(*, loop_mesh: str, confirm_mesh: str, confirmed_csv, optimum_json, out_png, log=None) -> dict:
    """The confirmation figure from confirmed.csv and the chosen optimum: the loop's mesh against the
    confirmation's (their names)."""
    opt = _read_json(optimum_json)
    data = plot_confirmation(
        _read_csv(confirmed_csv),
        loop_mesh,
        confirm_mesh,
        out_png,
        optimum=opt.get("slot") or None,
    )
    if log is not None:
        Path(log).write_text(f"{len(data['pairs'])} confirmed curves; optimum {opt['id']}\n")
    return data


# -- the liquid itself (CFD studies with ``render``) --------------------------------------


def liquid_step(
    *, evaluation: Evaluation, optimum: OptimumFiles, out_pair, out_same, out_frames, out_dir, log=None
) -> dict:
    """Run the optimum and the modified sine again with their fields kept (``render.FIELD_SETTINGS``) and
    draw the liquid: each at its own H1, H2 instants (``out_pair``), both at the modified sine's
    (``out_same``), the optimum over one cycle (``out_frames``); the free-surface series of both and the
    trimmed cases go to ``out_dir``.  ``evaluation``: ``StudySettings.evaluation()`` of the mesh to show (its
    ``t_r`` the start of H2's window)."""
    opt, curve = optimum.optimum()
    ms = optimum.modified_sine()
    t_r = evaluation.t_r
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    cfd = dataclasses.replace(evaluation.cfd, work_dir=out_dir, **render.FIELD_SETTINGS)
    runs = []
    for name, label, c in (("optimum", f"optimum {opt['id']}", curve), ("modified-sine", "modified sine", ms)):
        case = out_dir / f"{name}.case"
        result = CFDEvaluator(cfd).evaluate_one(c, case_dir=case)
        if not result.ok:
            raise RuntimeError(f"{case}: the rerun for the pictures ended {result.status}: {result.message}")
        runs.append((label, case, result))
    render.render_instants(runs, out_pair, t_r=t_r)
    common = [render.instant_of(runs[1][2], "H1", t_r), render.instant_of(runs[1][2], "H2", t_r)]
    render.render_instants(runs, out_same, instants=common)
    render.frame_strip(runs[0][1], out_frames, result=runs[0][2])
    for name, (_, case, _) in zip(("optimum", "modified-sine"), runs):
        render.surface_series(case, out_dir / f"{name}.surface.pvd")
        trim_case(case)
    line = "; ".join(f"{lab}: H1 {r.H1 * 1e3:.2f} mm H2 {r.H2 * 1e3:.2f} mm ({r.info.mesh})" for lab, _, r in runs)
    write_log(log, line)
    return {"runs": [(lab, str(case), r.H1, r.H2) for lab, case, r in runs]}


def _none_for_nan(value):
    """``value`` with every NaN float (a run that did not measure) made None, for strict JSON."""
    if isinstance(value, dict):
        return {k: _none_for_nan(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_none_for_nan(v) for v in value]
    if isinstance(value, (float, np.floating)):
        return None if np.isnan(value) else float(value)
    return value


def speedup_step(
    *, evaluation: Evaluation, tolerance: float, optimum: OptimumFiles, out_json, out_png, out_dir, log=None, threads=1
) -> dict:
    """The optimum's speed-up against the modified sine (``study.speedup.find_speedup``, to ``tolerance`` x t_f)
    and the modified sine at each of the search's index times, ``threads`` runs at a time; ``out_json``:
    the search's answer (``Speedup.as_dict()``, with ``curve``, ``reference``, ``mesh`` and the modified
    sine's runs), ``out_png``: ``figures.speedup.plot_speedup``.  Runs go to ``out_dir`` (trimmed)."""
    opt, curve = optimum.optimum()
    ms = optimum.modified_sine()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    design = evaluation.motion
    lines = []

    def run(c: Curve, motion: MotionParams):
        point = OperatingPoint(motion.t_f / design.t_f)
        ev = evaluation.at_point(point)
        if ev.cfd is not None:
            ev = ev._replace(cfd=dataclasses.replace(ev.cfd, work_dir=str(out_dir / f"{c.name}.{point.label}")))
        result = ev.new_evaluator().evaluate([c])[0]
        lines.append(
            f"{c.name} at t_f = {motion.t_f:.4g} s: {result.status}, H1 {result.H1:.5g} H2 {result.H2:.5g} "
            f"{result.units}"
        )
        return result

    found = find_speedup(lambda c, m, t_r: run(c, m), curve, ms, SpeedupSearch(design, evaluation.t_r, tolerance))
    others = sorted({p.t_f for p in found.probes} - {design.t_f})
    with ThreadPoolExecutor(max(1, threads)) as pool:
        ms_runs = list(pool.map(lambda t: run(ms, shifted_motion(design, evaluation.t_r, t)[0]), others))
    reference = [(design.t_f, found.reference_H1, found.reference_H2)] + [
        (t, r.H1 if r.ok else np.nan, r.H2 if r.ok else np.nan) for t, r in zip(others, ms_runs)
    ]
    out = {
        "curve": opt["id"],
        "reference": "modified-sine",
        "mesh": None if evaluation.cfd is None else evaluation.cfd.mesh_preset.name,
        **found.as_dict(),
        "reference_runs": [{"t_f": t, "H1": h1, "H2": h2} for t, h1, h2 in reference],
        "runs": found.evaluations + len(others),
    }
    Path(out_json).write_text(json.dumps(_none_for_nan(out), indent=2, allow_nan=False) + "\n")
    plot_speedup(
        design.t_f,
        probe_rows(out["probes"]),
        np.array(reference, dtype=float),
        out,
        out_png,
        units=found.units,
        labels=(f"optimum {opt['id']}", "modified sine"),
    )
    write_log(log, "\n".join(lines + [found.message]))
    return out
