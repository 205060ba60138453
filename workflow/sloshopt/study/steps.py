"""The steps of a study, one function per workflow rule (the files they read and write: ``records``).

Every random draw comes from ``Breeding.rng(generation, step)``, so a step
gives the same output whenever and wherever it runs.  Each step takes the
settings its rule declares as ``params`` (``Breeding``, the evaluation's
plain data, the screening section, the features' inputs), not the whole study.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, replace
from pathlib import Path
from typing import NamedTuple

import numpy as np

from ..curves.curve import Curve, write_curve_csv
from ..evaluators.base import BOUNDED, PointResult, Result, RunInfo, Status, read_result, write_result
from ..evaluators.early_stop import front_of
from ..optimize.features import FEATURE_NAMES, FeatureSettings, curve_features
from ..optimize.frequency_fit import fit_frequency
from ..optimize.genetics import breed, initial_population, shape_violations
from ..optimize.model import accuracy, fit_model
from ..optimize.nsga import constraint_violation, hypervolume, non_dominated, select_parents, survive
from ..optimize.operators import objectives_and_constraints
from ..optimize.optimum import OptimumRule, check_optimum_config
from ..optimize.proposal import Proposal, propose_by_model
from ..optimize.screening import Picks, select_by_features, select_by_model
from ..physics.pendulum import NUMBA_LOCK
from .config import Breeding, StudySettings
from .confirm import REFERENCE
from .envelope import OperatingPoint, Reference, WorstCaseEvaluator, as_ratio, worst_case
from .evaluation import Evaluation
from .records import (
    CURVE_COLUMNS,
    PREDICTION_HEADER,
    curve_rows,
    float_repr,
    individual_ids,
    load_seeds,
    read_population,
    read_predictions,
    read_seeds,
    read_verdicts,
    result_json,
    save_npz,
    seed_result,
    verdict_header,
    verdict_row,
    write_csv,
    write_log,
    write_population,
)
from .reference import read_reference, reference_of
from .settings import ScreeningSettings

__all__ = [
    "STEP_SEED",
    "STEP_BREED",
    "STEP_SURVIVE",
    "STEP_SCREEN",
    "STEP_PROPOSE",
    "write_seeds",
    "seed_step",
    "breed_step",
    "training_data",
    "fitted_mode",
    "ScreenSettings",
    "ScreenFiles",
    "screen_step",
    "make_evaluator",
    "over_the_drive",
    "evaluate_step",
    "known_results",
    "evaluate_one_step",
    "gather_step",
    "SurviveFiles",
    "survive_step",
    "solver_cost",
    "progress_line",
    "finalize_step",
]

STEP_SEED, STEP_BREED, STEP_SURVIVE, STEP_SCREEN, STEP_PROPOSE = 0, 1, 2, 3, 4


# -- seeds ---------------------------------------------------------------------------


def write_seeds(extra_seeds, n_points: int, out_npz, out_csv, log=None, surrogate_npz=None) -> None:
    """seeds.npz / .csv: the 16 standard curves, the ``extra_seeds`` CSVs on ``n_points`` samples and
    the surrogate study's seeds (``surrogate_seeds.seeds_step``), if given."""
    names, samples = load_seeds(extra_seeds, n_points)
    if surrogate_npz is not None:
        more_names, more = read_seeds(surrogate_npz)
        names, samples = names + [str(n) for n in more_names], np.concatenate([samples, more])
    save_npz(out_npz, names=np.array(names), samples=samples)
    write_csv(out_csv, ["name", *CURVE_COLUMNS], curve_rows(names, samples))
    write_log(log, f"{len(names)} seed curves: {', '.join(names)}")


# -- population ----------------------------------------------------------------------


def seed_step(b: Breeding, seeds_npz, out_npz, out_csv, log=None) -> None:
    """Generation 0: the seed curves, filled up with children bred from them."""
    names, seeds = read_seeds(seeds_npz)
    size = b.population
    samples = initial_population(seeds, size, b.operators, b.rng(0, STEP_SEED))
    parents = [(str(n), "") for n in names[: min(size, len(names))]] + [("bred", "seeds")] * max(size - len(names), 0)
    write_population(out_npz, out_csv, individual_ids(0, size), samples, parents, [0] * size)
    write_log(log, f"generation 0: {min(size, len(names))} seed curves + {max(size - len(names), 0)} bred from them")


def breed_step(b: Breeding, generation: int, survivors_npz, seeds_npz, out_npz, out_csv, log=None) -> None:
    """Generation g >= 1: crowded tournament on the survivors, crossover, mutation.

    Plain studies breed the population; screened ones the pool (``screening.pool``
    candidates, ids ``gNNN-pKKK``) that ``screen_step`` picks from.
    """
    surv = read_population(survivors_npz)
    _, seeds = read_seeds(seeds_npz)
    rng = b.rng(generation, STEP_BREED)
    size, kind = (b.population, "i") if b.pool is None else (b.pool, "p")
    pairs = select_parents(surv["F"], surv["G"], surv["rank"], surv["crowding"], size, rng)
    children, draws = breed(surv["samples"][pairs[:, 0]], surv["samples"][pairs[:, 1]], seeds, b.operators, rng)
    parents = [(str(surv["ids"][a]), str(surv["ids"][b])) for a, b in pairs]
    write_population(out_npz, out_csv, individual_ids(generation, size, kind), children, parents, draws)
    infeasible = int(np.sum(np.any(shape_violations(children, b.max_end_A) > 0, axis=1)))
    over = int(np.sum(b.drive.violations(children) > 0))
    write_log(
        log,
        f"generation {generation}: {len(children)} children, {int(draws.sum())} draws, "
        f"{infeasible} still violating eq 4 or 24" + (f", {over} over the drive limits" if b.drive.active else ""),
    )


# -- pre-screening -------------------------------------------------------------------


def training_data(max_end_A: float, population_npzs, verdicts_csvs):
    """Samples (N, 4, n), objectives F (N, 2) (+inf where not ok) and ids of every result so far.

    A stopped run's lower bounds are left out (+inf): they say only that the curve is worse
    than a known result, and fitted as values they would make its neighbours look better."""
    samples, F, ids = [], [], []
    for pop_path, ver_path in zip(population_npzs, verdicts_csvs):
        pop = read_population(pop_path)
        results = read_verdicts(ver_path)
        samples.append(pop["samples"])
        F.append(np.array([[r.H1, r.H2] if r.ok else [np.inf, np.inf] for r in results], dtype=float).reshape(-1, 2))
        ids += [str(i) for i in pop["ids"]]
    return np.concatenate(samples), np.concatenate(F), ids


def point_objectives(verdicts_csvs, n_points: int) -> np.ndarray:
    """Each result's objectives at each operating point, (N, n_points, 2) (+inf where not ``ok`` there), in
    the order of ``training_data``: from the verdicts' ``points`` (``envelope.worst_case``)."""
    rows = []
    for path in verdicts_csvs:
        for r in read_verdicts(path):
            points = r.info.points or [None] * n_points
            rows.append([[p.H1, p.H2] if p is not None and p.status == Status.OK else [np.inf, np.inf] for p in points])
    return np.array(rows, dtype=float).reshape(-1, n_points, 2)


def envelope_prediction(predictions: list, reference: Reference | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The worst case of per-point predictions (``model.Prediction``, log objectives (B, 2) each): per
    curve and objective the largest mean over the points, with that point's std; shapes (B, 2).

    With the ``reference``'s values at the same points (same order): the worst ratio, the largest
    predicted log H - log H_ref over the points."""
    mean = np.stack([p.mean for p in predictions])  # (P, B, 2)
    if reference is not None:
        mean = mean - np.log(np.array(list(reference.values()), dtype=float))[:, None, :]
    std = np.stack([p.std for p in predictions])
    worst = np.argmax(np.where(np.isfinite(mean), mean, -np.inf), axis=0)[None]  # (1, B, 2)
    out_mean = np.take_along_axis(mean, worst, axis=0)[0]
    out_mean[~np.isfinite(mean).all(axis=0)] = np.nan
    return out_mean, np.take_along_axis(std, worst, axis=0)[0]


def fitted_mode(fs, samples: np.ndarray, F: np.ndarray, screening: dict):
    """``fs`` with the fitted-pendulum features' mode fitted to the results (``frequency_fit``) and a
    line saying what was used.

    The cylinder's own frequency stays when ``screening.fit_frequency`` is off, with fewer than
    ``screening.min_results`` usable results, or when the fit fails.
    """
    cylinder = f"fitted-pendulum features at the cylinder's first mode {fs.cylinder_mode_hz:.3f} Hz"
    if not screening.fit_frequency:
        return fs, cylinder + " (screening.fit_frequency is off)"
    usable = int(np.isfinite(F).all(axis=1).sum())
    if usable < screening.min_results:
        return fs, cylinder + f" ({usable} usable results < screening.min_results = {screening.min_results})"
    try:
        fit = fit_frequency(samples, F, fs)
    except ValueError as exc:
        return fs, cylinder + f" (fit failed: {exc})"
    fitted = replace(fs, frequency_scale=fit.scale)
    return fitted, (
        f"fitted-pendulum features at a first mode of {fitted.first_mode_hz:.3f} Hz, fitted to "
        f"{fit.n} results ({fit.scale:.2f} x the cylinder's {fs.cylinder_mode_hz:.3f} Hz; rank "
        f"correlation H1 {fit.rho_H1:.3f}, H2 {fit.rho_H2:.3f})"
    )


def _focus_bound(optimum: OptimumRule, gen0_population_npz, gen0_verdicts_csv) -> tuple[float | None, str]:
    """The H1 bound of the focus picks on the loop mesh (None without the margin rule or a measured
    modified sine in generation 0) and what the log says of it."""
    if not optimum.needs_reference:
        return None, ""
    ms_id, ms = seed_result(gen0_population_npz, gen0_verdicts_csv, REFERENCE)
    bound = optimum.bound(ms.H1 if ms is not None and ms.ok else None)
    if bound is None:
        return None, f"no focus picks: generation 0 has no measured {REFERENCE}"
    return bound, f"H1 <= {bound:.6g} = {1 - optimum.H1_margin:.2f} x {REFERENCE} {ms_id}'s {ms.H1:.6g}"


class ScreenSettings(NamedTuple):
    """What the screen step reads of a study (its rule's ``params``): the ``screening`` section, the
    model's features (``features.FeatureSettings``; under an envelope also at each point:
    ``point_features``, one model per point, in the envelope's order), the optimum rule (the margin rule
    adds focus picks) and the breeding (seed, drive limits, the end-acceleration bound).  A ``NamedTuple``:
    Snakemake compares it between runs by its repr."""

    screening: ScreeningSettings
    features: FeatureSettings
    breeding: Breeding
    optimum: OptimumRule
    point_features: tuple[FeatureSettings, ...] = ()

    def as_dict(self) -> dict:
        """Plain data (the rule's ``params``); ``from_dict`` gives the settings back."""
        return {
            "screening": self.screening.as_dict(),
            "features": self.features.as_dict(),
            "breeding": self.breeding.as_dict(),
            "optimum": self.optimum.as_dict(),
            "point_features": [f.as_dict() for f in self.point_features],
        }

    @classmethod
    def from_dict(cls, data: dict) -> ScreenSettings:
        return cls(
            ScreeningSettings.from_dict(data["screening"]),
            FeatureSettings.from_dict(data["features"]),
            Breeding.from_dict(data["breeding"]),
            check_optimum_config(data["optimum"]),
            tuple(FeatureSettings.from_dict(f) for f in data["point_features"]),
        )


@dataclass(frozen=True)
class ScreenFiles:
    """The screen step's files: this generation's ``pool``, the ``seeds`` mutation mixes in and the previous
    ``survivors`` (npz), every earlier generation's ``populations`` (npz) and ``verdicts`` (CSV), generations
    0 .. g-1; it writes the generation's ``population`` (npz), ``population_csv`` and ``predictions`` (CSV).
    ``reference``: the reference.csv of ``aggregate: worst_ratio`` (None: the absolute worst case)."""

    pool: str | Path
    seeds: str | Path
    survivors: str | Path
    populations: list
    verdicts: list
    population: str | Path
    population_csv: str | Path
    predictions: str | Path
    reference: str | Path | None = None


@dataclass(frozen=True)
class _Views:
    """The pool's and the training curves' features, worst case over the points (``X_pool`` (B, k),
    ``X_train`` (N, k)), each point's pool and training features and objectives, the first point's fitted
    features' settings, the line saying which mode they use and every point's fitted settings."""

    X_pool: np.ndarray
    X_train: np.ndarray
    X_pools: list
    X_trains: list
    F_views: list
    features: FeatureSettings
    mode_line: str
    fitted: tuple = ()


def _feature_views(settings: ScreenSettings, pool_samples, train_samples, train_F, verdicts) -> _Views:
    """Features of the pool and of every earlier result, at the design point or at each operating point
    (each with its mode fitted to that point's results: ``fitted_mode``)."""
    pf = settings.point_features
    views = (
        [(settings.features, train_F)]
        if not pf
        else list(zip(pf, point_objectives(verdicts, len(pf)).transpose(1, 0, 2)))
    )
    fitted, X_pools, X_trains, F_views, mode_lines = [], [], [], [], []
    with NUMBA_LOCK:
        for fs_v, F_v in views:
            fs_v, line_v = fitted_mode(fs_v, train_samples, F_v, settings.screening)
            fitted.append(fs_v)
            X_pools.append(curve_features(pool_samples, fs_v))
            X_trains.append(curve_features(train_samples, fs_v))
            F_views.append(F_v)
            mode_lines.append(line_v)
    mode_line = mode_lines[0] if len(views) == 1 else f"{len(views)} operating points, first: {mode_lines[0]}"
    # the worst case of each feature (NaN if any point is NaN)
    X_pool, X_train = np.max(X_pools, axis=0), np.max(X_trains, axis=0)
    return _Views(X_pool, X_train, X_pools, X_trains, F_views, fitted[0], mode_line, tuple(fitted))


def _predicted(model, fitted, samples: np.ndarray, reference: Reference | None):
    """The models' worst-case prediction (``envelope_prediction``, against ``reference`` if given) of new curves
    ``samples`` (B, 4, n), their features taken with each point's fitted settings ``fitted``: log objectives'
    mean and std, (B, 2) each."""
    with NUMBA_LOCK:
        X = [curve_features(samples, fs_v) for fs_v in fitted]
    return envelope_prediction([m.predict(X_v) for m, X_v in zip(model, X)], reference)


def _with_proposals(settings: ScreenSettings, files: ScreenFiles, generation: int, cand: dict, model, views: _Views):
    """The pool and its views with the model's in-silico proposals (``optimize.proposal``) appended: ids
    ``gNNN-mKKK``, parents ``("model", "proposed")``."""
    b, sc = settings.breeding, settings.screening
    _, seeds = read_seeds(files.seeds)
    reference = None if files.reference is None else read_reference(files.reference)
    proposal = Proposal(sc.propose_generations, sc.propose_population, sc.kappa)
    rng = b.rng(generation, STEP_PROPOSE)
    samples, draws = propose_by_model(
        lambda x: _predicted(model, views.fitted, x, reference), cand["samples"], seeds, b.operators, proposal, rng
    )
    with NUMBA_LOCK:
        X_new = [curve_features(samples, fs_v) for fs_v in views.fitted]
    extended = {
        "ids": np.concatenate([cand["ids"], individual_ids(generation, len(samples), "m")]),
        "samples": np.concatenate([cand["samples"], samples]),
        "parents": np.concatenate([cand["parents"], np.array([("model", "proposed")] * len(samples))]),
        "draws": np.concatenate([cand["draws"], draws]),
    }
    X_pools = [np.concatenate([X_v, X_n]) for X_v, X_n in zip(views.X_pools, X_new)]
    return extended, replace(views, X_pool=np.max(X_pools, axis=0), X_pools=X_pools)


def _eligible(samples: np.ndarray, X_pool: np.ndarray, b: Breeding) -> np.ndarray:
    """Which candidates may be picked: finite features, within the drive limits (never evaluated otherwise)
    and keeping eqs 4 and 24; loosened in that order when no candidate is left."""
    finite = np.isfinite(X_pool).all(axis=1)
    within_drive = b.drive.violations(samples) <= 0
    eligible = finite & within_drive & ~np.any(shape_violations(samples, b.max_end_A) > 0, axis=1)
    if not eligible.any():
        eligible = finite & within_drive
    if not eligible.any():
        eligible = finite
    return eligible


def _fit_models(views: _Views, train_F: np.ndarray, sc: ScreeningSettings, seed: int):
    """One model per view fitted to the results so far, or None and why not."""
    usable = int((np.isfinite(views.X_train).all(axis=1) & np.isfinite(train_F).all(axis=1)).sum())
    if usable < sc.min_results:
        return None, f"{usable} usable results < screening.min_results = {sc.min_results}"
    try:
        return [fit_model(X_v, F_v, seed) for X_v, F_v in zip(views.X_trains, views.F_views)], ""
    except (ValueError, np.linalg.LinAlgError) as exc:
        return None, f"model fit failed: {exc}"


def _model_picks(settings: ScreenSettings, files: ScreenFiles, model, views: _Views, train_F, eligible, rng):
    """The model's picks, the predicted log objectives' mean and std (B, 2) and the log's words of them."""
    sc = settings.screening
    reference = None if files.reference is None else read_reference(files.reference)
    mean, std = envelope_prediction([m.predict(X_v) for m, X_v in zip(model, views.X_pools)], reference)
    eligible = eligible & np.isfinite(mean).all(axis=1)
    surv = read_population(files.survivors)
    bound, focus_line = _focus_bound(settings.optimum, files.populations[0], files.verdicts[0])
    picks = Picks(sc.evaluations, sc.explore_count, sc.kappa, bound, sc.focus)
    sel = select_by_model(mean, std, train_F, surv["hv_ref"], eligible, picks, rng)
    if bound is not None:
        focus_line = f" + {sel.reason.count('focus')} focus ({focus_line})"
    elif focus_line:
        focus_line = f" ({focus_line})"
    words = (
        f"model of {model[0].n_train} results"
        + (f" at each of {len(model)} operating points (worst case predicted)" if len(model) > 1 else "")
        + f" picked {sel.reason.count('exploit')} exploit{focus_line} + {sel.reason.count('explore')} explore of "
        f"{len(views.X_pool)} candidates; {views.mode_line}; kernels: {'; '.join(model[0].kernels())}"
    )
    return sel, mean, std, words


def screen_step(generation: int, settings: ScreenSettings, files: ScreenFiles, log=None) -> None:
    """Pick ``screening.evaluations`` of the pool for evaluation (see ``sloshopt.screening``).

    The model is fitted to every earlier result of the study; with fewer than
    ``screening.min_results`` usable results the fallback rule picks, and the log says so.
    Under an operating envelope one model per point is fitted to that point's results, and the
    worst case of their predictions ranks the pool (``envelope_prediction``).
    """
    b = settings.breeding
    cand = read_population(files.pool)
    train_samples, train_F, _ = training_data(b.max_end_A, files.populations, files.verdicts)
    views = _feature_views(settings, cand["samples"], train_samples, train_F, files.verdicts)
    eligible = _eligible(cand["samples"], views.X_pool, b)
    rng = b.rng(generation, STEP_SCREEN)
    model, why = _fit_models(views, train_F, settings.screening, b.seed + generation)
    if model is not None and settings.screening.propose_generations:
        cand, views = _with_proposals(settings, files, generation, cand, model, views)
        eligible = _eligible(cand["samples"], views.X_pool, b)
    if model is None:
        cols = (FEATURE_NAMES.index("pendulum_H1"), FEATURE_NAMES.index("pendulum_H2"))
        sel = select_by_features(views.X_pool, cols, settings.screening.evaluations, eligible, rng)
        mean = std = np.full((len(views.X_pool), 2), np.nan)
        words = f"fallback rule (rank and crowding of the tuned pendulum's H1, H2): {why}; {views.mode_line}"
    else:
        sel, mean, std, words = _model_picks(settings, files, model, views, train_F, eligible, rng)
    _write_picks(generation, cand, sel, model, (mean, std), views.features, files)
    write_log(log, f"generation {generation}: {words}")


def _write_picks(generation: int, cand: dict, sel, model, prediction, features: FeatureSettings, files) -> None:
    """The picked candidates as the generation's population, and their predictions (``PREDICTION_HEADER``)."""
    mean, std = prediction
    k = sel.index
    ids = individual_ids(generation, len(k))
    parents = [(str(p1), str(p2)) for p1, p2 in cand["parents"][k]]
    write_population(files.population, files.population_csv, ids, cand["samples"][k], parents, cand["draws"][k])
    rows = (
        [
            i,
            str(cand["ids"][j]),
            r,
            "fallback" if model is None else "gp",
            0 if model is None else model[0].n_train,
            float_repr(np.exp(mean[j, 0])),
            float_repr(np.exp(mean[j, 1])),
            float_repr(std[j, 0]),
            float_repr(std[j, 1]),
            float_repr(features.first_mode_hz),
        ]
        for i, j, r in zip(ids, k, sel.reason)
    )
    write_csv(files.predictions, PREDICTION_HEADER, rows)


# -- evaluation ----------------------------------------------------------------------


def make_evaluator(settings: StudySettings, mesh: str | None = None):
    """The study's evaluator (CFD settings: ``StudySettings.cfd_settings``, on ``mesh`` if given)."""
    return settings.evaluation(mesh).new_evaluator()


def over_the_drive(evaluation: Evaluation, curve: Curve) -> Result | None:
    """The ``invalid`` verdict of a curve over the evaluation's drive limits (None when it keeps them):
    such a curve is never run."""
    broken = evaluation.drive.broken(curve.samples)
    if not broken:
        return None
    return Result(
        Status.INVALID,
        np.nan,
        np.nan,
        evaluation.units,
        message="over the drive limits: " + "; ".join(broken),
        info=RunInfo(evaluator=evaluation.evaluator),
    )


def _rejected(evaluation: Evaluation, curve: Curve, reference: Reference | None) -> Result | None:
    """``over_the_drive``'s verdict, in the objectives' units (``ratio`` against a reference)."""
    result = over_the_drive(evaluation, curve)
    if result is not None and reference is not None:
        result.units = "ratio"
    return result


def evaluate_batch(evaluation: Evaluation, curves: list[Curve], reference: Reference | None = None) -> list[Result]:
    """Results of ``curves`` in one batch (the surrogate's path): at the design point, or the worst case over
    the evaluation's ``envelope`` (``envelope.worst_case``; against ``reference``: the worst ratio), every
    curve at every point."""
    points = evaluation.envelope
    if not points:
        return evaluation.new_evaluator().evaluate(curves)
    evaluators = [evaluation.at_point(p).new_evaluator() for p in points]
    return WorstCaseEvaluator(points, evaluators, reference).evaluate(curves)


def evaluate_step(evaluation: Evaluation, population_npz, out_csv, log=None, reference_csv=None) -> None:
    """Evaluate a whole generation in one job (the surrogate's batch path); ``evaluation``:
    ``StudySettings.evaluation()``; ``reference_csv``: the reference.csv of ``aggregate: worst_ratio``.
    Curves over the drive limits are not evaluated (``over_the_drive``)."""
    pop = read_population(population_npz)
    curves = [Curve(s, str(i)) for i, s in zip(pop["ids"], pop["samples"])]
    reference = None if reference_csv is None else read_reference(reference_csv)
    results = [_rejected(evaluation, c, reference) for c in curves]
    todo = [k for k, r in enumerate(results) if r is None]
    with NUMBA_LOCK:
        for k, r in zip(todo, evaluate_batch(evaluation, [curves[k] for k in todo], reference) if todo else []):
            results[k] = r
    _write_verdicts(out_csv, list(pop["ids"]), results)
    counts = {s: sum(r.status == s for r in results) for s in sorted({r.status for r in results})}
    write_log(
        log,
        f"{len(results)} evaluations ({evaluation.evaluator}): " + ", ".join(f"{n} {s}" for s, n in counts.items()),
    )


def known_results(verdicts_csvs) -> np.ndarray:
    """(H1, H2) of every ``ok`` result in ``verdicts_csvs``, shape (k, 2): what a run may be stopped against."""
    rows = [[r.H1, r.H2] for path in verdicts_csvs for r in read_verdicts(path) if r.ok]
    return np.array(rows, dtype=float).reshape(-1, 2)


def evaluate_one_step(
    evaluation: Evaluation, population_npz, ident: str, out_json, known_verdicts=(), reference_csv=None
) -> None:
    """Evaluate one individual (the CFD path: one job per individual); ``evaluation``: ``StudySettings.evaluation()``.

    ``known_verdicts``: the earlier generations' verdicts.csv (early stopping; empty: the run
    goes to the end); ``reference_csv``: the reference.csv of ``aggregate: worst_ratio`` (None: the
    absolute worst case).  Only earlier generations count, never this one's finished runs: what
    stops a run is then the same whatever order the jobs run in, so a study reruns to the same
    result on any number of cores or nodes."""
    pop = read_population(population_npz)
    k = list(pop["ids"]).index(ident)
    curve = Curve(pop["samples"][k], ident)
    known = known_results(known_verdicts) if known_verdicts else None
    reference = None if reference_csv is None else read_reference(reference_csv)
    case_dir = Path(out_json).with_suffix(".case")
    result = _rejected(evaluation, curve, reference)
    if result is None and evaluation.envelope:
        result = evaluate_envelope(evaluation, curve, case_dir, known, reference)
    elif result is None:
        result = evaluation.new_evaluator().evaluate_one(curve, case_dir=case_dir, stop_against=known)
    write_result(result, out_json)


def evaluate_envelope(
    evaluation: Evaluation, curve: Curve, case_dir: Path, known: np.ndarray | None, reference: Reference | None = None
) -> Result:
    """One curve's worst case over the evaluation's ``envelope`` (the CFD path), one case per point
    (``case_dir``/``<point label>``), the fastest point first (it most often decides the worst case);
    against ``reference`` (the reference's values at every point): the worst ratio.

    With ``known`` results (early stopping; in the objectives' units, ratios against a reference) a point's
    run stops once one of them dominates its running bounds (a known ratio scaled by the reference at that
    point: ``_known_at``), and once a point's values (finished or stopped: lower bounds of the worst case)
    are dominated by a known result the points still to run are not run: the curve is ``stopped``."""
    points = sorted(evaluation.envelope, key=lambda p: p.t_f_scale)
    done, results = [], []
    case_dir.mkdir(parents=True, exist_ok=True)
    for p in points:
        ev = evaluation.at_point(p)
        stop_against = _known_at(known, reference, p)
        r = ev.new_evaluator().evaluate_one(curve, case_dir=case_dir / p.label, stop_against=stop_against)
        r.info.saved_s = _saved_seconds(r, ev.motion.t_c)
        done.append(p)
        results.append(r)
        bounds = worst_case(done, results, reference)
        if known is not None and bounds.status in (Status.OK, Status.STOPPED) and _dominated(bounds, known):
            break
    result = worst_case(done, results, reference)
    skipped = [p for p in points if p not in done]
    if skipped and result.status == Status.OK:
        result.status = Status.STOPPED
    # a point not run saves about one whole run: the mean of the points run, each scaled to its cycle
    full = float(np.mean([(r.info.steps or {}).get("log.interFoam", 0.0) + r.info.saved_s for r in results]))
    result.info.points += [
        PointResult(p.t_f_scale, p.rest_level, "not run", None, None, bottle=p.bottle, saved_s=round(full, 3))
        for p in skipped
    ]
    order = list(evaluation.envelope)  # the envelope's order, as the model reads it
    result.info.points.sort(key=lambda q: order.index(OperatingPoint(q.t_f_scale, q.rest_level, q.bottle)))
    return result


def _known_at(known: np.ndarray | None, reference: Reference | None, p: OperatingPoint) -> np.ndarray | None:
    """The known results (k, 2) a run at point ``p`` stops against, in its own units: as they are, or, known
    ratios, times the reference's (H1, H2) at ``p`` (a run's bounds over the reference's there are lower
    bounds of its ratios)."""
    if known is None or reference is None:
        return known
    return known * np.asarray(reference[p.label], dtype=float)


def _dominated(r: Result, known: np.ndarray) -> bool:
    """Whether a row of ``known`` (k, 2) dominates (H1, H2) of ``r``."""
    K, f = front_of(known), np.array([r.H1, r.H2])
    return bool(K.size and np.any(np.all(K <= f, axis=1) & np.any(K < f, axis=1)))


def _saved_seconds(r: Result, t_c: float) -> float:
    """The solver seconds a stop saved a run: its seconds scaled to the rest of its cycle (0 if it ran to t_c)."""
    t, solver = r.info.last_time_s, (r.info.steps or {}).get("log.interFoam")
    if r.status not in BOUNDED or not t or solver is None:
        return 0.0
    return _scaled_to_cycle(solver, t, t_c)


def _scaled_to_cycle(solver_s: float, t: float, t_c: float) -> float:
    """A stopped run's solver seconds ``solver_s`` to simulated time ``t``, scaled to the rest of its cycle."""
    return solver_s * (t_c - t) / t


def gather_step(result_jsons, out_csv, log=None, reference_json=None) -> None:
    """Collect per-individual results into the generation's verdicts.csv; with ``reference_json`` (the
    confirmation's run of the reference curve, at every point) each result as its worst ratio to it
    (``envelope.as_ratio``)."""
    results = [read_result(p) for p in result_jsons]
    if reference_json is not None:
        reference = reference_of(reference_json)
        results = [as_ratio(r, reference) for r in results]
    _write_verdicts(out_csv, [Path(p).stem for p in result_jsons], results)
    words = f" as worst ratios to {Path(reference_json).stem}" if reference_json is not None else ""
    write_log(log, f"gathered {len(results)} results{words}: {sum(r.ok for r in results)} ok")


def _write_verdicts(out_csv, ids: list, results: list[Result]) -> None:
    """A verdicts.csv of ``results`` by id (the aggregates column when any result has both aggregates)."""
    header = verdict_header(results)
    write_csv(out_csv, header, (verdict_row(i, r, header) for i, r in zip(ids, results)))


# -- survival ------------------------------------------------------------------------


SURVIVORS_HEADER = [
    "id",
    "H1",
    "H2",
    "min_V_violation",
    "end_A_violation",
    "failed",
    "drive_violation",
    "stopped",
    "rank",
    "crowding",
]


@dataclass(frozen=True)
class SurviveFiles:
    """The survive step's files: this generation's ``population`` (npz) and ``verdicts`` (CSV), the
    previous generation's survivors (``previous``, npz; None for generation 0) and this generation's
    ``predictions`` (CSV; screened studies from generation 1, else None: the model's held-out accuracy);
    it writes ``survivors`` (npz), ``survivors_csv`` and ``summary`` (JSON)."""

    population: str | Path
    verdicts: str | Path
    previous: str | Path | None
    predictions: str | Path | None
    survivors: str | Path
    survivors_csv: str | Path
    summary: str | Path


@dataclass(frozen=True)
class _Candidates:
    """What survival chooses from: the previous survivors and this generation, their objectives F (n, 2),
    constraints G (n, 4), stopped flags, samples and ids; the evaluations and CFD cost so far and the
    hypervolume's reference point; against a reference curve ``F_abs`` (n, 2), the absolute worst case
    beside the ratios F (NaN where unknown; None: F is the absolute worst case)."""

    F: np.ndarray
    G: np.ndarray
    stopped: np.ndarray
    samples: np.ndarray
    ids: np.ndarray
    evaluations: int
    cost: dict
    ref: np.ndarray
    F_abs: np.ndarray | None = None


def _absolute(results: list[Result]) -> np.ndarray | None:
    """The absolute worst case (n, 2) of results against a reference curve (``RunInfo.aggregates``; NaN where
    a result has none); None when no result has one."""
    if not any(r.info.aggregates for r in results):
        return None
    worst = [(r.info.aggregates or {}).get("worst", {}) for r in results]
    return np.array([[np.nan if w.get(k) is None else w[k] for k in ("H1", "H2")] for w in worst], dtype=float)


def _candidates(b: Breeding, t_c: float, pop: dict, results: list[Result], previous_npz) -> _Candidates:
    """This generation's results joined to the previous survivors (the reference point is generation 0's:
    1.1 x the largest feasible objectives)."""
    F, G = objectives_and_constraints(results, pop["samples"], b.max_end_A, b.drive)
    stopped = np.array([r.status in BOUNDED for r in results], dtype=bool)
    cost, F_abs = solver_cost(results, t_c), _absolute(results)
    if previous_npz is None:
        feasible = constraint_violation(G) <= 0
        ref = 1.1 * F[feasible].max(axis=0) if feasible.any() else np.array([np.inf, np.inf])
        return _Candidates(F, G, stopped, pop["samples"], pop["ids"], len(results), cost, ref, F_abs)
    prev = read_population(previous_npz)
    return _Candidates(
        np.concatenate([prev["F"], F]),
        np.concatenate([prev["G"], G]),
        np.concatenate([prev.get("stopped", np.zeros(len(prev["F"]), bool)), stopped]),
        np.concatenate([prev["samples"], pop["samples"]]),
        np.concatenate([prev["ids"], pop["ids"]]),
        len(results) + int(prev["evaluations"]),
        {k: v + float(prev[k]) if k in prev else v for k, v in cost.items()},
        prev["hv_ref"],
        None if F_abs is None else np.concatenate([prev.get("F_abs", np.full((len(prev["F"]), 2), np.nan)), F_abs]),
    )


def _write_survivors(files: SurviveFiles, c: _Candidates, idx, rank, crowding) -> None:
    """survivors.npz and survivors.csv of the survivors ``idx`` of ``c``."""
    save_npz(
        files.survivors,
        ids=c.ids[idx],
        samples=c.samples[idx],
        F=c.F[idx],
        G=c.G[idx],
        stopped=c.stopped[idx],
        rank=rank,
        crowding=crowding,
        hv_ref=c.ref,
        evaluations=c.evaluations,
        **c.cost,
        **({} if c.F_abs is None else {"F_abs": c.F_abs[idx]}),
    )
    rows = (
        [
            i,
            float_repr(f[0]),
            float_repr(f[1]),
            float_repr(max(g[0], 0.0)),
            float_repr(max(g[1], 0.0)),
            int(g[2] > 0),
            float_repr(max(g[3], 0.0)),
            int(st),
            r,
            float_repr(cr),
        ]
        for i, f, g, st, r, cr in zip(c.ids[idx], c.F[idx], c.G[idx], c.stopped[idx], rank, crowding)
    )
    write_csv(files.survivors_csv, SURVIVORS_HEADER, rows)


def survive_step(
    generation: int, breeding: Breeding, evaluation: Evaluation, budget: int, files: SurviveFiles, log=None
) -> dict:
    """NSGA-II survival over the previous survivors and this generation; reports the progress line.

    ``evaluation`` gives the pendulum surrogate's accuracy on this generation; ``budget``: the
    study's loop evaluations.
    """
    b = breeding
    pop = read_population(files.population)
    results = read_verdicts(files.verdicts)
    if [r.info.id for r in results] != list(pop["ids"]):
        raise ValueError(f"{files.verdicts}: ids do not match {files.population}")
    c = _candidates(b, evaluation.motion.t_c, pop, results, files.previous)
    idx, rank, crowding = survive(c.F, c.G, b.population, b.rng(generation, STEP_SURVIVE))
    _write_survivors(files, c, idx, rank, crowding)
    Fs = c.F[idx]
    feasible = constraint_violation(c.G[idx]) <= 0
    measured = feasible & ~c.stopped[idx]  # a stopped run's bounds are never a best value or on the front
    record = {
        "generation": generation,
        "evaluations": c.evaluations,
        **{k: int(v) if k in ("stopped_runs", "cfd_runs", "stored_runs") else round(v, 3) for k, v in c.cost.items()},
        "best_H1": float(Fs[measured, 0].min()) if measured.any() else None,
        "best_H2": float(Fs[measured, 1].min()) if measured.any() else None,
        "hypervolume": hypervolume(Fs, measured, c.ref),
        "hv_ref": [float(v) for v in c.ref],
        "feasible_survivors": int(feasible.sum()),
        "failed_this_generation": int(sum(not (r.ok or r.status in BOUNDED) for r in results)),
        "units": results[0].units if results else "",
        **_best_absolute(c.F_abs, idx, measured),
        "budget": budget,
        "run_budget": budget * max(len(evaluation.envelope), 1),
        **_generation_accuracy(evaluation, pop, results, files.predictions),
    }
    Path(files.summary).write_text(json.dumps(record, indent=2) + "\n")
    write_log(log, progress_line(record), echo=True)
    return record


def _best_absolute(F_abs: np.ndarray | None, idx, measured: np.ndarray) -> dict:
    """Against a reference curve: the least absolute worst-case H1 and H2 of the measured feasible
    survivors (``best_abs_H1``, ``best_abs_H2``; None where none is known); nothing otherwise."""
    if F_abs is None:
        return {}
    F = F_abs[idx][measured]
    return {f"best_abs_H{k + 1}": float(np.nanmin(F[:, k])) if np.isfinite(F[:, k]).any() else None for k in (0, 1)}


def solver_cost(results: list[Result], t_c: float) -> dict:
    """This generation's CFD solver seconds, stopped runs, the solver seconds the stops saved
    (each stopped run's seconds scaled to the rest of its cycle: solver_s (t_c - t) / t at the
    simulated time t it was stopped), interFoam runs (one per operating point run; a result taken from the
    store of results is no run) and, when any, ``stored_runs``, the results taken from the store; empty for the
    surrogate."""
    timed = [r for r in results if r.info.solver_s is not None]
    stored = sum(
        sum(p.stored for p in r.info.points) if r.info.points is not None else r.info.stored is not None
        for r in results
    )
    if not timed and not stored:
        return {}
    saved = sum(
        sum(p.saved_s or 0.0 for p in r.info.points)
        if r.info.points is not None
        else _scaled_to_cycle(r.info.solver_s, r.info.solved_to_s, t_c)
        for r in timed
        if r.status in BOUNDED and ((r.info.solved_to_s or 0) > 0 or r.info.points is not None)
    )
    runs = sum(
        sum(p.status != "not run" and not p.stored for p in r.info.points) if r.info.points is not None else 1
        for r in timed
    )
    return {
        "stopped_runs": sum(r.status in BOUNDED for r in results),
        "solver_s": sum(r.info.solver_s for r in timed),
        "solver_saved_s": saved,
        "cfd_runs": runs,
        **({"stored_runs": stored} if stored else {}),
    }


def _generation_accuracy(evaluation: Evaluation, pop: dict, results: list[Result], predictions_csv) -> dict:
    """Held-out accuracy of the model (its predictions made before this generation was evaluated)
    and, on the same curves, of the study's pendulum surrogate; None where not available."""
    actual = np.array([[r.H1, r.H2] if r.ok else [np.nan, np.nan] for r in results], dtype=float).reshape(-1, 2)
    out = {f"model_{k}": None for k in ("rho_H1", "rho_H2", "rel_err_H1", "rel_err_H2", "f1_Hz")}
    if predictions_csv is not None:
        pred = read_predictions(predictions_csv)
        rows = [pred[str(i)] for i in pop["ids"]]
        out["model_f1_Hz"] = rows[0]["f1_Hz"] if rows else None
        if all(r["model"] == "gp" for r in rows):
            predicted = np.array([[r["pred_H1"], r["pred_H2"]] for r in rows])
            out.update({f"model_{k}": v for k, v in accuracy(predicted, actual).items()})
    with NUMBA_LOCK:
        pend = evaluation.as_surrogate().new_evaluator().evaluate([Curve(x) for x in pop["samples"]], with_series=False)
    surrogate = np.array([[r.H1, r.H2] for r in pend], dtype=float)
    acc = accuracy(surrogate, actual)
    return {**out, "surrogate_rho_H1": acc["rho_H1"], "surrogate_rho_H2": acc["rho_H2"]}


def progress_line(summary: dict) -> str:
    """The generation's one-line report; levels in mm (hypervolume in mm²) when the evaluator's unit is m."""
    scale, units = (1e3, "mm") if summary["units"] == "m" else (1.0, summary["units"])

    def f(x, k=1):
        return "-" if x is None else f"{x * scale**k:.4g}"

    line = (
        f"generation {summary['generation']:>3}  evaluations {summary['evaluations']:>5}/{summary['budget']}  "
        f"best H1 {f(summary['best_H1'])} best H2 {f(summary['best_H2'])} {units}  "
        f"hypervolume {f(summary['hypervolume'], 2)} {units}²"
    )
    if summary.get("solver_s") is not None:
        if summary.get("run_budget", summary["budget"]) != summary["budget"]:  # an envelope: runs per curve
            line += f"  CFD runs {summary.get('cfd_runs', 0)}/{summary['run_budget']} at most"
        line += f"  interFoam {summary['solver_s']:.0f} s"
        if summary.get("stopped_runs"):
            line += f" ({summary['stopped_runs']} stopped early, ~{summary['solver_saved_s']:.0f} s saved)"
        if summary.get("stored_runs"):
            line += f"  {summary['stored_runs']} from the store (not run)"
    if summary.get("model_rho_H1") is not None or summary.get("model_rho_H2") is not None:
        line += f"  model rho H1 {f(summary['model_rho_H1'], 0)} H2 {f(summary['model_rho_H2'], 0)}"
    return line


# -- final outputs -------------------------------------------------------------------


def finalize_step(
    evaluator: str, survivors_npz, summaries, out_pareto_csv, out_pareto_dir, out_history_csv, log=None
) -> None:
    """The final non-dominated set as pareto.csv (with each curve's CSV and, for CFD, its result) and one
    curve CSV each; the history table."""
    surv = read_population(survivors_npz)
    feasible = (constraint_violation(surv["G"]) <= 0) & ~surv.get("stopped", np.zeros(len(surv["F"]), bool))
    front = non_dominated(surv["F"], feasible)
    front = front[np.argsort(surv["F"][front, 0])]
    out_dir = Path(out_pareto_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    rows = []
    for k in front:
        ident = str(surv["ids"][k])
        write_curve_csv(Curve(surv["samples"][k], ident), out_dir / f"{ident}.csv")
        rows.append(
            [
                ident,
                float_repr(surv["F"][k, 0]),
                float_repr(surv["F"][k, 1]),
                f"pareto/{ident}.csv",
                result_json(ident) if evaluator == "cfd" else "",
            ]
        )
    write_csv(out_pareto_csv, ["id", "H1", "H2", "curve_csv", "result_json"], rows)
    history = [json.loads(Path(p).read_text()) for p in summaries]
    keys = [
        "generation",
        "evaluations",
        "budget",
        "best_H1",
        "best_H2",
        "hypervolume",
        "feasible_survivors",
        "failed_this_generation",
        "stopped_runs",
        "cfd_runs",
        "solver_s",
        "solver_saved_s",
        "units",
        "model_rho_H1",
        "model_rho_H2",
        "model_rel_err_H1",
        "model_rel_err_H2",
        "surrogate_rho_H1",
        "surrogate_rho_H2",
        "model_f1_Hz",
    ]
    keys += [k for k in ("best_abs_H1", "best_abs_H2") if any(k in h for h in history)]  # against a reference
    keys += ["stored_runs"] if any("stored_runs" in h for h in history) else []  # results taken from the store
    write_csv(out_history_csv, keys, ([h.get(k) for k in keys] for h in history))
    write_log(log, f"Pareto set: {len(rows)} curves; written to {out_pareto_csv}", echo=True)
