"""How well the tuned pendulum ranks a study's CFD results, against the first mode's frequency.

    .venv/bin/python benchmarks/validation/frequency_fit.py RESULTS_DIR [RESULTS_DIR ...] [--config config/config.yaml]
        [--out benchmarks/results/frequency_fit]

Each RESULTS_DIR is a finished study's ``results/<study>/`` (its ``genNNN/population.npz``
and ``verdicts.csv``), for example the two CFD studies of ``benchmarks/studies/cfd_study.py``.
For every factor of ``sloshopt.optimize.frequency_fit.SCALES`` on the cylinder's frequencies
(bottle and machine from ``--config``), the Spearman coefficient of the features'
pendulum H1, H2 against the results' H1, H2; the fit's choice marked.  Writes
``frequency_fit.csv`` and ``frequency_fit.png`` in ``--out``.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import yaml
from sloshopt.optimize.features import feature_pendulum
from sloshopt.optimize.frequency_fit import SCALES, fit_frequency
from sloshopt.optimize.operators import objectives_and_constraints
from sloshopt.physics.pendulum import simulate
from sloshopt.study.config import StudySettings, validate_config
from sloshopt.study.records import read_population, read_verdicts

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/common.py
from common import RESULTS, ROOT, write_rows  # noqa: E402


def study_results(root: Path, with_generation: bool = False):
    """Samples (N, 4, n) and objectives (N, 2) (+inf for failed runs) of every generation of a study,
    and with ``with_generation`` each row's generation (N,)."""
    samples, F, gens = [], [], []
    for k, gen in enumerate(sorted(root.glob("gen[0-9][0-9][0-9]"))):
        pop = read_population(gen / "population.npz")
        samples.append(pop["samples"])
        F.append(objectives_and_constraints(read_verdicts(gen / "verdicts.csv"), pop["samples"])[0])
        gens.append(np.full(len(pop["samples"]), k))
    if not samples:
        raise SystemExit(f"{root}: no genNNN/population.npz: not a study's results folder")
    out = (np.concatenate(samples), np.concatenate(F))
    return (*out, np.concatenate(gens)) if with_generation else out


def main() -> None:
    from scipy.stats import spearmanr

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("results", nargs="+", type=Path)
    ap.add_argument("--config", type=Path, default=ROOT / "config" / "config.yaml")
    ap.add_argument("--out", type=Path, default=RESULTS / "frequency_fit")
    args = ap.parse_args()
    fs = StudySettings.from_config(validate_config(yaml.safe_load(args.config.read_text()))).feature_settings()
    parts = [study_results(r) for r in args.results]
    samples, F = np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])
    ok = np.isfinite(F).all(axis=1)
    samples, F = samples[ok], F[ok]
    rows = []
    for s in SCALES:
        at = replace(fs, frequency_scale=float(s))
        sim = simulate(samples, at.motion, feature_pendulum(at), at.t_r)
        rows.append(
            [float(s), at.first_mode_hz]
            + [float(spearmanr(sim.H[sim.finite, j], F[sim.finite, j]).statistic) for j in range(2)]
        )
    fit = fit_frequency(samples, F, fs)
    args.out.mkdir(parents=True, exist_ok=True)
    write_rows(
        args.out / "frequency_fit.csv",
        ["scale", "f1_Hz", "pendulum_rho_H1", "pendulum_rho_H2"],
        ([f"{v:.6g}" for v in r] for r in rows),
    )
    plot(np.array(rows), fit, fs.first_mode_hz, len(F), args.out / "frequency_fit.png")
    cylinder = rows[list(SCALES).index(1.0)]
    print(
        f"{len(F)} results: fitted first mode {fit.first_mode_hz:.3f} Hz ({fit.scale:.2f} x the cylinder's "
        f"{fs.first_mode_hz:.3f} Hz): pendulum rho H1 {fit.rho_H1:.3f}, H2 {fit.rho_H2:.3f}; at the cylinder's: "
        f"H1 {cylinder[2]:.3f}, H2 {cylinder[3]:.3f}"
    )


def plot(rows: np.ndarray, fit, cylinder_hz: float, n: int, out_png: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 4.2))
    ax.plot(rows[:, 1], rows[:, 2], "-", color="tab:blue", label="H1")
    ax.plot(rows[:, 1], rows[:, 3], "-", color="tab:red", label="H2")
    ax.axvline(cylinder_hz, color="0.5", ls="--", label=f"cylinder's first mode, {cylinder_hz:.2f} Hz")
    ax.axvline(fit.first_mode_hz, color="k", ls="-", lw=0.8, label=f"fitted, {fit.first_mode_hz:.2f} Hz")
    ax.set_xlabel("first-mode frequency of the tuned pendulum (Hz)")
    ax.set_ylabel("Spearman coefficient, pendulum vs CFD")
    ax.set_title(f"how the tuned pendulum ranks {n} CFD results")
    ax.set_ylim(-1, 1)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower left", fontsize=8)
    fig.tight_layout()
    fig.savefig(out_png, dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    main()
