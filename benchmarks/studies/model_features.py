"""Which features the model should get from the fitted first mode: held-out accuracy per generation.

    .venv/bin/python benchmarks/studies/model_features.py [LABEL=]RESULTS_DIR ... [--config config/config.yaml]
        [--out benchmarks/results/model_features.csv]

Each RESULTS_DIR is a finished study's ``results/<study>/`` (LABEL names it in the table;
default: the path).  For every generation g >= 1
the model (``model.fit_model``) is fitted to the study's results of generations < g and
ranks generation g's (Spearman, as the study's history does), with three feature sets:

* ``cylinder``: the cylinder's first mode only (``screening.fit_frequency: false``);
* ``replaced``: the linear model and the pendulum both at the first mode fitted to the
  results of generations < g (``frequency_fit``), in place of the cylinder's;
* ``added``: the cylinder's features plus the pendulum at the fitted mode (the shipped
  ``features.curve_features``).

The fit sees only the training generations, as in a study.  Writes one row per study,
variant and generation, and prints the means.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/common.py
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "validation"))
from common import RESULTS, ROOT, write_rows  # noqa: E402
from frequency_fit import study_results  # noqa: E402  (benchmarks/validation/frequency_fit.py)
from sloshopt.optimize.features import FEATURE_NAMES, curve_features
from sloshopt.optimize.frequency_fit import fit_frequency
from sloshopt.optimize.model import fit_model
from sloshopt.physics.modal import CylinderModel, linear_levels
from sloshopt.study.config import StudySettings, validate_config

VARIANTS = ("cylinder", "replaced", "added")


def features(variant: str, samples: np.ndarray, fs) -> np.ndarray:
    """Feature rows of ``samples`` (N, 4, n) for a variant; ``fs`` carries the fitted factor."""
    X = curve_features(samples, fs)
    fitted_cols = [FEATURE_NAMES.index("fitted_pendulum_H1"), FEATURE_NAMES.index("fitted_pendulum_H2")]
    cylinder = np.delete(X, fitted_cols, axis=1)
    if variant == "cylinder":
        return cylinder
    if variant == "added":
        return X
    model = CylinderModel(fs.radius, fs.depth, fs.zeta, fs.g, frequency_scale=fs.frequency_scale)
    lin = linear_levels(samples, fs.motion, model, fs.t_r)
    out = cylinder.copy()
    out[:, 0], out[:, 1] = np.log(lin.H1), np.log(lin.H2)
    out[:, 2:4] = X[:, fitted_cols]
    return out


def main() -> None:
    from scipy.stats import spearmanr

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("results", nargs="+", help="[LABEL=]RESULTS_DIR")
    ap.add_argument("--config", type=Path, default=ROOT / "config" / "config.yaml")
    ap.add_argument("--out", type=Path, default=RESULTS / "model_features.csv")
    args = ap.parse_args()
    settings = StudySettings.from_config(validate_config(yaml.safe_load(args.config.read_text())))
    fs0 = settings.feature_settings()
    studies = dict((a.split("=", 1) if "=" in a else (a, a)) for a in args.results)
    rows = []
    for label, root in studies.items():
        samples, F, gens = study_results(Path(root), with_generation=True)
        ok = np.isfinite(F).all(axis=1)
        for g in range(1, int(gens.max()) + 1):
            train, test = ok & (gens < g), ok & (gens == g)
            fs = replace(fs0, frequency_scale=fit_frequency(samples[train], F[train], fs0).scale)
            for variant in VARIANTS:
                X = features(variant, samples, fs)
                pred = fit_model(X[train], F[train], settings.seed + g).predict(X[test]).H
                rho = [float(spearmanr(pred[:, j], F[test, j]).statistic) for j in range(2)]
                rows.append(
                    [label, variant, g, int(train.sum()), f"{fs.frequency_scale:.2f}", f"{rho[0]:.4f}", f"{rho[1]:.4f}"]
                )
    args.out.parent.mkdir(parents=True, exist_ok=True)
    write_rows(args.out, ["study", "variant", "generation", "n_train", "fitted_scale", "rho_H1", "rho_H2"], rows)
    for label in studies:
        for variant in VARIANTS:
            r = np.array([[float(x[5]), float(x[6])] for x in rows if x[0] == label and x[1] == variant])
            print(
                f"{label} {variant:>9}: mean held-out rho H1 {r[:, 0].mean():.3f}, H2 {r[:, 1].mean():.3f}; "
                f"H2 per generation {' '.join(f'{v:.2f}' for v in r[:, 1])}"
            )


if __name__ == "__main__":
    main()
