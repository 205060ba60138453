"""Figures of the screened loop and the confirmation (their report steps: ``figures.report``).

``plot_model_accuracy``: the model's held-out accuracy per generation (rank
correlation and median relative error of the predictions made before the
generation was evaluated; and the rank correlation over all its predictions so
far, which spans a wider range of curves than one generation's picks), beside
the rank correlation of the study's pendulum surrogate on the same curves.  ``plot_confirmation``:
each confirmed curve's
H1, H2 on the loop's mesh and on the confirmation mesh, joined by an arrow.
"""

from __future__ import annotations

import numpy as np
from matplotlib.ticker import MaxNLocator

from .style import figure, save

__all__ = ["plot_model_accuracy", "plot_confirmation"]


def _column(rows: list[dict], key: str) -> np.ndarray:
    return np.array([float(r[key]) if r.get(key) not in (None, "", "None") else np.nan for r in rows])


def plot_model_accuracy(history: list[dict], path, title: str = "") -> dict:
    """Per generation (rows of ``ACCURACY_HEADER``): Spearman rho of the model (that generation, and all its
    predictions so far) and of the surrogate against the evaluator; the model's median relative error."""
    g = _column(history, "generation")
    data = {
        k: _column(history, k)
        for k in (
            "model_rho_H1",
            "model_rho_H2",
            "surrogate_rho_H1",
            "surrogate_rho_H2",
            "model_rel_err_H1",
            "model_rel_err_H2",
            "cumulative_rho_H1",
            "cumulative_rho_H2",
        )
    }
    fig = figure(8.0, 6.0)
    ax_rho, ax_err = fig.subplots(2, 1, sharex=True)
    for obj, color in (("H1", "C0"), ("H2", "C3")):
        ax_rho.plot(g, data[f"model_rho_{obj}"], "o-", color=color, label=f"model, {obj}: this generation")
        ax_rho.plot(
            g,
            data[f"cumulative_rho_{obj}"],
            "^-",
            color=color,
            lw=2.2,
            alpha=0.7,
            label=f"model, {obj}: all predictions so far",
        )
        ax_rho.plot(
            g,
            data[f"surrogate_rho_{obj}"],
            "s--",
            color=color,
            alpha=0.5,
            mfc="none",
            label=f"pendulum surrogate, {obj}",
        )
        ax_err.plot(g, 100 * data[f"model_rel_err_{obj}"], "o-", color=color, label=f"model, {obj}")
    ax_rho.axhline(0.9, color="0.5", lw=0.8, ls=":")
    ax_rho.set_ylim(-1.05, 1.05)
    ax_rho.set_ylabel("rank correlation (Spearman)\nwith the evaluated values")
    ax_rho.legend(fontsize=8, ncol=2, loc="lower right")
    ax_err.set_ylabel("median |predicted / evaluated − 1| (%)")
    ax_err.set_xlabel("generation (predicted before it was evaluated)")
    ax_err.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax_err.legend(fontsize=8)
    for ax in (ax_rho, ax_err):
        ax.grid(True, alpha=0.3)
    ax_rho.set_title(title or "held-out accuracy of the model", fontsize=11)
    save(fig, path)
    return {"generation": g, **data}


def plot_confirmation(rows: list[dict], loop_mesh: str, confirm_mesh: str, path, optimum: str | None = None) -> dict:
    """Loop (``loop_mesh``) and confirmed (``confirm_mesh``) H1, H2 in mm of each confirmed curve."""
    fig = figure(7.5, 5.5)
    ax = fig.subplots()
    pairs = []
    for r in rows:
        loop = np.array([float(r["loop_H1"]), float(r["loop_H2"])]) * 1e3
        conf = np.array([float(r["H1"]), float(r["H2"])]) * 1e3
        ref = r["slot"] == "modified-sine"
        color = "k" if ref else ("C3" if r["slot"] == optimum else "C0")
        label = "modified sine" if ref else (f"optimum {r['id']}" if r["slot"] == optimum else None)
        if np.isfinite(loop).all() and np.isfinite(conf).all():
            ax.annotate("", conf, loop, arrowprops=dict(arrowstyle="->", color=color, alpha=0.6))
        ax.plot(*loop, "o", mfc="none", color=color, ms=7)
        ax.plot(*conf, "o", color=color, ms=7, label=label)
        if np.isfinite(conf).all():
            ax.annotate(r["slot"], conf, textcoords="offset points", xytext=(5, 4), fontsize=8, color=color)
        if r.get("H1_extrapolated"):  # the zero-step value, and the GCI band of the refined run around which it lies
            fine = np.array([float(r["H1_refined"]), float(r["H2_refined"])]) * 1e3
            zero = np.array([float(r["H1_extrapolated"]), float(r["H2_extrapolated"])]) * 1e3
            ax.errorbar(
                *fine,
                xerr=1e3 * float(r["H1_u"]),
                yerr=1e3 * float(r["H2_u"]),
                fmt="none",
                ecolor=color,
                alpha=0.35,
                capsize=2,
            )
            ax.plot(*zero, "D", color=color, ms=5, alpha=0.8)
        pairs.append((r["slot"], loop, conf))
    ax.plot([], [], "o", mfc="none", color="0.4", label=f"loop mesh ({loop_mesh})")
    ax.plot([], [], "o", color="0.4", label=f"confirmed ({confirm_mesh})")
    if any(r.get("H1_extrapolated") for r in rows):
        ax.errorbar(
            [],
            [],
            xerr=[],
            yerr=[],
            fmt="D",
            color="0.4",
            ms=5,
            capsize=2,
            label="zero-step value; bars: GCI of the smaller step",
        )
    ax.set_xlabel("H1, highest level rise over the cycle (mm)")
    ax.set_ylabel("H2, highest level rise in the residual window (mm)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(f"the Pareto set re-evaluated on the {confirm_mesh} mesh", fontsize=11)
    save(fig, path)
    return {"pairs": pairs}
