"""What is still reachable after a finished screened study: its model's front, and linear theory's.

    .venv/bin/python benchmarks/studies/model_front.py RESULTS_DIR [--config config/config.yaml]
        [--predictor model|linear] [--generations 40] [--population 64] [--cfd K]
        [--out benchmarks/results/model_front]

``--predictor model`` fits the study's model to all its results (as the ``screen``
step does before each generation); ``linear`` takes the bottle's linear modal response
(``modal.linear_levels``, the model's first two features) instead.  Both use the
first mode the ``screen`` step would use (fitted to the results unless the config's
``screening.fit_frequency`` is off).  NSGA-II (pymoo, the
study's crossover and mutation, its seeds as the mutation pool) then runs for
``--generations`` on the predicted H1, H2, started from the study's final survivors:
thousands of predictions, no CFD.  If the model's front lies well below the study's,
more budget would likely pay; if it does not, the study has found what this family of
curves (mixtures of the seeds) gives.  ``--cfd K`` runs interFoam (the study's loop
mesh) on the K predicted curves of least H2 with H1 at most 0.75 x the modified sine's,
to see whether the predictor is right there.

Writes ``OUT-PREDICTOR.csv`` (the predicted front, H1, H2 in mm, and the CFD values of
the checked curves), ``OUT-PREDICTOR-checkK.csv`` (each checked curve, least predicted H2
first, for ``sloshopt evaluate``) and ``OUT-PREDICTOR.png`` (every result of the study, its front,
the predicted front, the CFD checks, the modified sine and the paper's margins against
it, all on the loop's mesh).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/common.py
from common import RESULTS, ROOT  # noqa: E402


class PredictingEvaluator:
    """An evaluator (``evaluate(curves) -> [Result]``) whose H1, H2 (m) come from ``predict(samples) -> (B, 2)``."""

    def __init__(self, predict):
        self.predict = predict

    def evaluate(self, curves):
        from sloshopt.evaluators.base import Result

        H = self.predict(np.array([c.samples for c in curves]))
        return [
            Result("ok", float(h[0]), float(h[1]), "m")
            if np.isfinite(h).all()
            else Result("failed", np.nan, np.nan, "m")
            for h in H
        ]


def predictor(name: str, samples: np.ndarray, F: np.ndarray, settings):
    """predict(samples (B, 4, n)) -> H (B, 2) in m: the study's model fitted to (samples, F), or linear theory."""
    from sloshopt.optimize.features import curve_features
    from sloshopt.optimize.model import fit_model
    from sloshopt.physics.modal import CylinderModel, linear_levels
    from sloshopt.study.steps import fitted_mode

    fs, mode_line = fitted_mode(settings.feature_settings(), samples, F, settings.screening)
    print(mode_line)
    if name == "linear":

        def linear(x):
            model = CylinderModel(fs.radius, fs.depth, fs.zeta, fs.g, frequency_scale=fs.frequency_scale)
            lev = linear_levels(x, fs.motion, model, fs.t_r)
            return np.column_stack([lev.H1, lev.H2])

        return linear
    model = fit_model(curve_features(samples, fs), F, settings.seed)
    return lambda x: model.predict(curve_features(x, fs)).H


def predicted_front(results: Path, settings, name: str, generations: int, population: int):
    """(study F (N, 2) m, study ids, predicted front samples (k, 4, n), predicted F (k, 2) m)."""
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.optimize import minimize
    from sloshopt.optimize.nsga import non_dominated
    from sloshopt.optimize.operators import CurveCrossover, CurveMutation, CurveProblem, SeedSampling, to_samples
    from sloshopt.study.records import read_population, read_seeds
    from sloshopt.study.steps import training_data

    b = settings.breeding()
    pops = sorted(results.glob("gen[0-9][0-9][0-9]/population.npz"))
    if not pops:
        raise SystemExit(f"{results}: no genNNN/population.npz (not a finished study's results directory)")
    samples, F, ids = training_data(b.max_end_A, pops, [p.parent / "verdicts.csv" for p in pops])
    predict = predictor(name, samples, F, settings)
    survivors = read_population(pops[-1].parent / "survivors.npz")
    _, seeds = read_seeds(results / "seeds.npz")
    algorithm = NSGA2(
        pop_size=population,
        sampling=SeedSampling(survivors["samples"], settings.sigma_c, settings.sigma_m),
        crossover=CurveCrossover(settings.sigma_c),
        mutation=CurveMutation(seeds, settings.sigma_m),
        eliminate_duplicates=False,
    )
    res = minimize(
        CurveProblem(PredictingEvaluator(predict), samples.shape[-1]),
        algorithm,
        ("n_gen", generations),
        seed=settings.seed,
        verbose=False,
    )
    Fm, G, X = res.pop.get("F"), res.pop.get("G"), to_samples(res.pop.get("X"))
    front = non_dominated(Fm, (G <= 0).all(axis=1))
    front = front[np.argsort(Fm[front, 0])]
    return F, ids, X[front], Fm[front]


def cfd_check(samples: np.ndarray, settings) -> np.ndarray:
    """H1, H2 (m) of curves (K, 4, n) from interFoam on the study's loop mesh, (K, 2)."""
    from sloshopt.curves.curve import Curve
    from sloshopt.study.steps import make_evaluator

    results = make_evaluator(settings).evaluate([Curve(x, f"check{k}") for k, x in enumerate(samples)])
    return np.array([[r.H1, r.H2] if r.ok else [np.nan, np.nan] for r in results])


def plot(out_png: Path, F, Fm, checked, ms, label: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import FormatStrFormatter
    from sloshopt.optimize.nsga import non_dominated

    ok = np.isfinite(F).all(axis=1)
    front = non_dominated(F, ok)
    front = front[np.argsort(F[front, 0])]
    fig, ax = plt.subplots(figsize=(7.5, 5.5), constrained_layout=True)
    ax.scatter(1e3 * F[ok, 0], 1e3 * F[ok, 1], s=10, color="0.6", label="every CFD result of the study")
    ax.plot(1e3 * F[front, 0], 1e3 * F[front, 1], "o-", color="C0", ms=4, label="the study's front")
    ax.plot(1e3 * Fm[:, 0], 1e3 * Fm[:, 1], "s--", color="C3", ms=3, label=f"{label}'s front (predicted)")
    if len(checked):
        ax.plot(1e3 * checked[:, 0], 1e3 * checked[:, 1], "D", color="C2", ms=6, label=f"{len(checked)} of them in CFD")
    if ms is not None:
        ax.plot(1e3 * ms[0], 1e3 * ms[1], "k*", ms=12, label="modified sine")
        ax.axvline(0.75e3 * ms[0], color="k", lw=0.8, ls=":")
        ax.axhline(0.33e3 * ms[1], color="k", lw=0.8, ls=":", label="H1 -25 %, H2 -67 % against it")
    ax.set(
        xlabel="H1 (mm, loop mesh)",
        ylabel="H2 (mm, loop mesh)",
        yscale="log",
        title=f"what {label} predicts is reachable",
    )
    ax.yaxis.set_major_formatter(FormatStrFormatter("%g"))
    ax.yaxis.set_minor_formatter(FormatStrFormatter("%g"))
    ax.legend(fontsize=8)
    fig.savefig(out_png, dpi=110)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("results", type=Path, help="a screened study's results/<study> directory")
    ap.add_argument("--config", type=Path, default=ROOT / "config" / "config.yaml", help="the study's config")
    ap.add_argument("--predictor", choices=["model", "linear"], default="model")
    ap.add_argument("--generations", type=int, default=40)
    ap.add_argument("--population", type=int, default=64)
    ap.add_argument("--cfd", type=int, default=0, metavar="K", help="run interFoam on K predicted curves")
    ap.add_argument("--out", type=Path, default=RESULTS / "model_front")
    args = ap.parse_args(argv)
    import yaml
    from sloshopt.study.config import StudySettings
    from sloshopt.study.confirm import REFERENCE
    from sloshopt.study.records import individual_ids, seed_index

    settings = StudySettings.from_config(yaml.safe_load(args.config.read_text()))
    F, ids, X, Fm = predicted_front(args.results, settings, args.predictor, args.generations, args.population)
    ms_id = individual_ids(0, seed_index(REFERENCE) + 1)[-1]  # generation 0 holds the standard curves in order
    ms = F[ids.index(ms_id)] if ms_id in ids else None
    bound = 0.75 * ms[0] if ms is not None else np.inf
    inside = np.flatnonzero(Fm[:, 0] <= bound)
    picks = inside[np.argsort(Fm[inside, 1])][: args.cfd]
    checked = cfd_check(X[picks], settings) if len(picks) else np.empty((0, 2))
    cfd = np.full((len(Fm), 2), np.nan)
    cfd[picks] = checked
    out = args.out.with_name(f"{args.out.name}-{args.predictor}")
    out.parent.mkdir(parents=True, exist_ok=True)
    np.savetxt(
        out.with_suffix(".csv"),
        np.column_stack([1e3 * Fm, 1e3 * cfd]),
        delimiter=",",
        fmt="%.6g",
        comments="",
        header="predicted_H1_mm,predicted_H2_mm,cfd_H1_mm,cfd_H2_mm",
    )
    from sloshopt.curves.curve import Curve, write_curve_csv

    for rank, k in enumerate(picks):  # the checked curves, to run on another mesh (sloshopt evaluate CSV)
        write_curve_csv(Curve(X[k], f"{args.predictor}-check{rank}"), out.parent / f"{out.name}-check{rank}.csv")
    label = "the fitted model" if args.predictor == "model" else "linear theory"
    plot(out.with_suffix(".png"), F, Fm, checked, ms, label)
    ok = np.isfinite(F).all(axis=1)
    print(
        f"{len(F)} results, least H2 {1e3 * F[ok, 1].min():.3f} mm; {label}'s front: {len(Fm)} curves, "
        f"least predicted H2 {1e3 * Fm[:, 1].min():.3f} mm"
    )
    if len(inside):
        print(
            f"at H1 <= 0.75 x the modified sine's ({1e3 * bound:.2f} mm): least predicted H2 "
            f"{1e3 * Fm[inside, 1].min():.3f} mm"
        )
    for k in picks:
        print(
            f"  predicted {1e3 * Fm[k, 0]:.2f} / {1e3 * Fm[k, 1]:.3f} mm, CFD {1e3 * cfd[k, 0]:.2f} / "
            f"{1e3 * cfd[k, 1]:.3f} mm"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
