"""Figures of a study.

Each ``plot_*`` function takes plain arrays and an output path, draws one PNG
(matplotlib's Agg canvas, no pyplot state, so jobs may draw in parallel
threads) and returns the data it plotted, for tests.  The report's workflow
steps that read a study's files and call them are in ``figures.report``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import matplotlib as mpl
import numpy as np
from matplotlib.patches import Rectangle

from ..curves.curve import Curve
from .style import figure, save

__all__ = [
    "quantity_label",
    "legend_maxima",
    "plot_curves",
    "plot_series",
    "ParetoData",
    "plot_pareto",
    "plot_convergence",
]

QUANTITIES = ("S", "V", "A", "J")
QUANTITY_NAMES = {
    "S": "displacement S",
    "V": "velocity V = dS/dT",
    "A": "acceleration A = d²S/dT²",
    "J": "jerk J = d³S/dT³",
}


def quantity_label(units: str) -> str:
    """What the evaluator's series is, with its unit."""
    return {"rad": "pendulum tilt φ (rad)", "m": "rise of the highest liquid level h_max (m)"}.get(
        units, f"value ({units})"
    )


def legend_maxima(label: str, curve: Curve) -> str:
    """Legend entry of a curve: its label with Vm, Am, Jm (dimensionless)."""
    m = curve.maxima()
    return f"{label}: Vm {m['Vm']:.4f}, Am {m['Am']:.4f}, Jm {m['Jm']:.2f}"


# -- figures -------------------------------------------------------------------------

LINE_STYLES = ("-", "--", "-.", ":")
MAX_CURVES = math.lcm(10, len(LINE_STYLES))
"""Most curves ``plot_curves`` draws (20): curve k has colour C(k mod 10) and line style k mod 4, a
pair of its own up to the least common multiple."""
TOP_LEGEND_CURVES = 4
"""Up to this many curves the legend sits above the panels, beyond it to their right."""


def check_curve_count(n: int) -> None:
    """ValueError unless 1 <= n <= MAX_CURVES (what ``plot_curves`` draws legibly)."""
    if not 1 <= n <= MAX_CURVES:
        raise ValueError(f"plot: {n} curves given, allowed: 1 to {MAX_CURVES} (each its own colour and line style)")


def plot_curves(curves: Sequence[Curve], path, labels: Sequence[str] | None = None, title: str = "") -> dict:
    """S, V, A, J of ``curves`` against T on four stacked panels (the paper's Fig. 6).

    At most MAX_CURVES curves (ValueError beyond); the legend is outside the panels.
    Returns ``{"legend": [...], "maxima": [...], "T": [...], "samples": [...]}`` with
    one entry per curve, and ``"boxes"``: the legend's and the panels' extents
    (x0, y0, x1, y1) in inches from the figure's lower left corner.
    """
    check_curve_count(len(curves))
    labels = list(labels) if labels is not None else [c.name or f"curve {k + 1}" for k, c in enumerate(curves)]
    on_top = len(curves) <= TOP_LEGEND_CURVES
    fig = figure(8.0 if on_top else 13.0, 9.0 if on_top else 10.0)
    axes = fig.subplots(4, 1, sharex=True)
    legend = [legend_maxima(lab, c) for lab, c in zip(labels, curves)]
    for k, (c, text) in enumerate(zip(curves, legend)):
        for q, ax in enumerate(axes):
            ax.plot(
                c.T,
                c.samples[q],
                LINE_STYLES[k % len(LINE_STYLES)],
                lw=1.8 if k == 0 else 1.4,
                color=f"C{k % 10}",
                label=text if q == 0 else None,
            )
    for q, ax in zip(QUANTITIES, axes):
        ax.set_ylabel(f"{QUANTITY_NAMES[q]} (–)")
        ax.grid(True, alpha=0.3)
        ax.axhline(0.0, color="0.5", lw=0.6)
    axes[-1].set_xlabel("dimensionless time T = t / t_f (–)")
    axes[-1].set_xlim(0.0, 1.0)
    box = fig.legend(
        loc="outside upper center" if on_top else "outside right upper",
        ncols=1,
        fontsize=9,
        frameon=False,
        title=title or None,
        title_fontsize=10.5,
    )
    save(fig, path)
    inches = fig.dpi_scale_trans.inverted()
    boxes = [tuple(artist.get_window_extent().transformed(inches).extents) for artist in (box, *axes)]
    return {
        "legend": legend,
        "maxima": [c.maxima() for c in curves],
        "T": [c.T for c in curves],
        "samples": [c.samples for c in curves],
        "boxes": boxes,
    }


def plot_series(
    series: Sequence[tuple[str, np.ndarray, np.ndarray]],
    units: str,
    t_f: float,
    t_r: float,
    path,
    title: str = "",
    objectives: Sequence[tuple[float, float]] | None = None,
) -> dict:
    """phi(t) or h_max(t) of some curves over one cycle (the paper's Fig. 7).

    ``series`` holds ``(label, t, value)``; the move [0, t_f] and the H2 window
    [t_r, t_c] are marked.  The legend gives each curve's H1, H2: ``objectives``
    when given (the evaluator's values, which refine the peaks between
    samples), else the maxima of the series over the cycle and over t >= t_r.
    Returns the labels, arrays and those H1, H2.
    """
    fig = figure(8.0, 5.2)
    ax = fig.subplots()
    out = {"labels": [], "t": [], "value": [], "H1": [], "H2": []}
    t_end = max(float(t[-1]) for _, t, _ in series) if series else t_r
    ax.axvspan(0.0, t_f, color="0.92", zorder=0, label=f"move, 0 ≤ t ≤ t_f = {t_f:g} s")
    ax.axvspan(t_r, t_end, color="#fdebd0", zorder=0, label=f"H2 window, t ≥ t_r = {t_r:g} s")
    for k, (label, t, value) in enumerate(series):
        t, value = np.asarray(t, float), np.asarray(value, float)
        late = value[t >= t_r - 1e-12]
        H1, H2 = (
            objectives[k]
            if objectives is not None
            else (float(np.nanmax(value)), float(np.nanmax(late)) if late.size else float("nan"))
        )
        ax.plot(t, value, color=f"C{k}", lw=1.5, label=f"{label}: H1 {H1:.4g} {units}, H2 {H2:.4g} {units}")
        for key, v in (("labels", label), ("t", t), ("value", value), ("H1", H1), ("H2", H2)):
            out[key].append(v)
    ax.set_xlim(0.0, t_end)
    low = min([0.0] + [float(np.nanmin(v)) for v in out["value"] if np.size(v)])
    ax.set_ylim(bottom=low)
    ax.set_xlabel("time t (s)")
    ax.set_ylabel(quantity_label(units))
    ax.grid(True, alpha=0.3)
    fig.legend(loc="outside lower center", ncols=2, fontsize=8.5, frameon=False)
    if title:
        ax.set_title(title, fontsize=11)
    save(fig, path)
    return out


def _place_labels(ax, points: np.ndarray, texts: Sequence[str], avoid: np.ndarray, fontsize: float = 8.0, legend=None):
    """Annotate ``points`` with ``texts`` so that no two labels overlap each other or sit on
    a marker of ``avoid``; each label goes at the first free offset of a ring of
    candidates.  Returns (text, x, y, dx, dy, free) per label; free is False where only a spot
    near a marker was left."""
    fig = ax.figure
    renderer = fig.canvas.get_renderer()
    taken = [legend.get_window_extent(renderer)] if legend is not None else []
    ax_box = ax.get_window_extent(renderer)
    marker_px = ax.transData.transform(np.asarray(avoid, float).reshape(-1, 2)) if len(avoid) else np.empty((0, 2))
    offsets = [(5, 5), (5, -11), (-11, 5), (-11, -11), (8, -3), (-15, -3), (-3, 8), (-3, -14)]
    offsets += [(dx * 2, dy * 2) for dx, dy in offsets] + [(dx * 3, dy * 3) for dx, dy in offsets]
    placed = []

    def attempt(x, y, text, dx, dy):
        ann = ax.annotate(
            text,
            (x, y),
            xytext=(dx, dy),
            textcoords="offset points",
            fontsize=fontsize,
            color="0.1",
            zorder=6,
            arrowprops=dict(arrowstyle="-", color="0.5", lw=0.5) if max(abs(dx), abs(dy)) > 12 else None,
        )
        return ann, ann.get_window_extent(renderer).expanded(1.05, 1.1)

    for (x, y), text in zip(points, texts):
        chosen, fallback = None, None
        for dx, dy in offsets:
            ann, box = attempt(x, y, text, dx, dy)
            inside = ax_box.contains(box.x0, box.y0) and ax_box.contains(box.x1, box.y1)
            clash = any(box.overlaps(b) for b in taken)
            on_marker = bool(
                np.any(
                    (marker_px[:, 0] > box.x0 - 6)
                    & (marker_px[:, 0] < box.x1 + 6)
                    & (marker_px[:, 1] > box.y0 - 6)
                    & (marker_px[:, 1] < box.y1 + 6)
                )
            )
            ann.remove()
            if inside and not clash and not on_marker:
                chosen = (dx, dy)
                break
            if inside and not clash and fallback is None:
                fallback = (dx, dy)  # free of other labels, though near a marker
        dx, dy = chosen or fallback or offsets[0]
        ann, box = attempt(x, y, text, dx, dy)
        taken.append(box)
        placed.append((text, float(x), float(y), dx, dy, chosen is not None))
    return placed


def _limits(points: np.ndarray, pad_frac: float, min_pad: np.ndarray | None = None):
    """(xlim, ylim) around ``points`` (k, 2) with a margin of ``pad_frac`` of their span."""
    lo, hi = points.min(axis=0), points.max(axis=0)
    span = hi - lo
    if min_pad is None:
        min_pad = np.maximum(np.abs(hi), 1e-9) * 0.05
    pad = np.maximum(pad_frac * span, min_pad)
    return (lo[0] - pad[0], hi[0] + pad[0]), (max(0.0, lo[1] - pad[1]), hi[1] + pad[1])


@dataclass(frozen=True)
class ParetoData:
    """What the Pareto figure shows; objectives H1, H2 in ``units``.

    Parameters
    ----------
    generations : list of arrays (m_g, 2)
        H1, H2 of the feasible, successfully evaluated individuals of each generation.
    front : array (k, 2)
        The final Pareto set.
    units : str
        Unit of H1 and H2 (``"rad"``, ``"m"``).
    standards : (label, H1, H2, why)
        The seed curves; ``why`` is True or "" for a feasible one, else the reason it
        is infeasible (the cubic: end acceleration not 0), one marker per reason.
    optimum : (id, H1, H2)
        The chosen optimum.
    infeasible : array (r, 2)
        Evaluated individuals that break a shape constraint (drawn faint grey).
    rule : str
        The rule that chose the optimum, named in its legend entry.
    title : str
        Title of the left panel (default "objective space").
    """

    generations: Sequence[np.ndarray]
    front: np.ndarray
    units: str
    standards: Sequence[tuple[str, float, float, bool | str]] = ()
    optimum: tuple[str, float, float] | None = None
    infeasible: np.ndarray | None = None
    rule: str = ""
    title: str = ""


@dataclass(frozen=True)
class _ParetoMarks:
    """The points of a ``ParetoData`` as arrays (n, 2), the standards split by why they are infeasible."""

    gens: list
    front: np.ndarray
    bad: np.ndarray
    std: list  # (label, H1, H2, reason): reason "" for a feasible curve
    ok_pts: np.ndarray
    bad_by_reason: dict
    std_pts: np.ndarray
    opt_pt: np.ndarray

    @classmethod
    def of(cls, data: ParetoData) -> _ParetoMarks:
        bad = data.infeasible if data.infeasible is not None else np.empty((0, 2))
        # The 4th field is True / "" for a feasible curve, else False or the reason it is infeasible.
        std = [
            (lab, float(h1), float(h2), "" if why is True or not why else "infeasible" if why is False else str(why))
            for lab, h1, h2, why in data.standards
            if np.isfinite(h1) and np.isfinite(h2)
        ]
        reasons = sorted({why for *_, why in std if why})
        return cls(
            gens=[np.asarray(F, float).reshape(-1, 2) for F in data.generations],
            front=np.asarray(data.front, float).reshape(-1, 2),
            bad=np.asarray(bad, float).reshape(-1, 2),
            std=std,
            ok_pts=np.array([(h1, h2) for _, h1, h2, why in std if not why]).reshape(-1, 2),
            bad_by_reason={
                r: np.array([(h1, h2) for _, h1, h2, why in std if why == r]).reshape(-1, 2) for r in reasons
            },
            std_pts=np.array([(h1, h2) for _, h1, h2, _ in std]).reshape(-1, 2),
            opt_pt=np.array([data.optimum[1:]], float) if data.optimum is not None else np.empty((0, 2)),
        )


def _generation_colours(n_gen: int):
    """(colormap, norm) of the generations 0 .. n_gen - 1: one colour band each up to 20, else continuous."""
    cmap = mpl.colormaps["viridis"]
    norm = (
        mpl.colors.BoundaryNorm(np.arange(-0.5, n_gen + 0.5), cmap.N)
        if n_gen <= 20
        else mpl.colors.Normalize(0, n_gen - 1)
    )
    return cmap, norm


def _draw_evaluated(ax, marks: _ParetoMarks, cmap, norm) -> None:
    """The evaluated points: shape-infeasible ones faint grey, the feasible ones coloured by generation."""
    if len(marks.bad):
        ax.scatter(*marks.bad.T, s=10, marker=".", color="0.7", zorder=1, label="evaluated, breaks a shape constraint")
    for g, F in enumerate(marks.gens):
        if len(F):
            ax.scatter(
                F[:, 0],
                F[:, 1],
                s=18,
                color=cmap(norm(g)),
                alpha=0.85,
                lw=0,
                zorder=2,
                label="evaluated curves (colour: generation)" if g == 0 else None,
            )


def _draw_front(ax, front: np.ndarray) -> None:
    """The final Pareto front: open circles joined in order of H1."""
    order = np.argsort(front[:, 0])
    ax.plot(front[order, 0], front[order, 1], "-", color="k", lw=0.8, zorder=3)
    ax.scatter(
        front[:, 0],
        front[:, 1],
        s=46,
        facecolor="none",
        edgecolor="k",
        lw=1.3,
        zorder=4,
        label=f"final Pareto front ({len(front)} curves)",
    )


def _draw_standards(ax, marks: _ParetoMarks) -> None:
    """The standard curves: feasible ones as diamonds, infeasible ones one marker per reason."""
    if len(marks.ok_pts):
        ax.scatter(
            *marks.ok_pts.T,
            s=50,
            marker="D",
            facecolor="#fff3b0",
            edgecolor="#8a6d00",
            lw=1.1,
            zorder=5,
            label="standard curve (Table I no.)",
        )
    for k, (why, pts) in enumerate(marks.bad_by_reason.items()):
        ax.scatter(
            *pts.T,
            s=64,
            marker="XPs^v"[k % 5],
            facecolor=["#d62728", "#ff7f0e", "#9467bd"][k % 3],
            edgecolor="k",
            lw=0.6,
            zorder=5,
            label=f"standard curve, infeasible: {why}",
        )


def _draw_panel(ax, data: ParetoData, marks: _ParetoMarks, cmap, norm) -> None:
    """Every mark of the figure on one panel, with the axis labels and grid."""
    _draw_evaluated(ax, marks, cmap, norm)
    _draw_front(ax, marks.front)
    _draw_standards(ax, marks)
    if data.optimum is not None:
        ax.scatter(
            *marks.opt_pt.T,
            s=280,
            marker="*",
            color="#e41a1c",
            edgecolor="k",
            lw=0.8,
            zorder=7,
            label=f"chosen optimum {data.optimum[0]}" + (f" ({data.rule})" if data.rule else ""),
        )
    ax.set_xlabel(f"H1 = max over the cycle [0, t_c] ({data.units})")
    ax.set_ylabel(f"H2 = max over residual vibration [t_r, t_c] ({data.units})")
    ax.grid(True, alpha=0.3)


def _frame_panels(ax_all, ax_zoom, marks: _ParetoMarks, title: str):
    """Limits, legend and titles of the two panels, the zoom's extent outlined on the left one.
    Returns the zoom's limits (xlim, ylim)."""
    everything = np.vstack(marks.gens + [marks.front, marks.std_pts, marks.bad, marks.opt_pt])
    everything = everything[np.all(np.isfinite(everything), axis=1)]
    xlim, ylim = _limits(everything, 0.05)
    ax_all.set_xlim(*xlim)
    ax_all.set_ylim(ylim[0], ylim[1] + 0.45 * (ylim[1] - ylim[0]))  # headroom for the legend
    ax_all.legend(loc="upper left", fontsize=8, framealpha=0.92)
    zx, zy = _limits(
        np.vstack([marks.front, marks.opt_pt]),
        0.3,
        min_pad=0.02 * (everything.max(axis=0) - everything.min(axis=0) + 1e-12),
    )
    ax_zoom.set_xlim(*zx)
    ax_zoom.set_ylim(*zy)
    ax_zoom.set_title("zoom on the final Pareto front", fontsize=10)
    ax_all.set_title(title or "objective space", fontsize=10)
    ax_all.add_patch(
        Rectangle((zx[0], zy[0]), zx[1] - zx[0], zy[1] - zy[0], fill=False, ls="--", lw=0.9, edgecolor="0.3", zorder=8)
    )
    return zx, zy


def _generation_colourbar(fig, axes, cmap, norm, n_gen: int) -> None:
    """The colour bar of the generations beside ``axes``."""
    sm = mpl.cm.ScalarMappable(norm=norm, cmap=cmap)
    cbar = fig.colorbar(sm, ax=axes, pad=0.01, fraction=0.03)
    cbar.set_label("generation")
    if n_gen <= 20:
        cbar.set_ticks(range(0, n_gen, max(1, int(np.ceil(n_gen / 10)))))


def _label_standards(ax_all, ax_zoom, marks: _ParetoMarks, zoom) -> dict:
    """Name the standard curves inside each panel (those inside the zoom on the zoom only).
    Returns ``{"all": placed, "zoom": placed}`` as ``_place_labels`` gives them."""
    (zx, zy), placed = zoom, {}
    avoid = np.vstack([marks.std_pts, marks.front, marks.opt_pt])
    for key, ax in (("all", ax_all), ("zoom", ax_zoom)):
        (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
        inside = [
            (lab, p)
            for (lab, *_), p in zip(marks.std, marks.std_pts)
            if x0 <= p[0] <= x1
            and y0 <= p[1] <= y1
            and not (key == "all" and zx[0] <= p[0] <= zx[1] and zy[0] <= p[1] <= zy[1])
        ]  # labelled in the zoom
        placed[key] = (
            _place_labels(
                ax,
                np.array([p for _, p in inside]).reshape(-1, 2),
                [lab for lab, _ in inside],
                avoid,
                legend=ax.get_legend(),
            )
            if inside
            else []
        )
    return placed


def plot_pareto(data: ParetoData, path) -> dict:
    """Every evaluated point coloured by generation, the final front, the standard curves, the optimum.

    Two panels: the whole objective space (left) and a zoom on the final front (right).

    Returns
    -------
    dict with the plotted arrays, the zoom limits and the labels placed on each panel.
    """
    marks = _ParetoMarks.of(data)
    n_gen = max(len(marks.gens), 1)
    cmap, norm = _generation_colours(n_gen)
    fig = figure(14.0, 6.2)
    ax_all, ax_zoom = fig.subplots(1, 2)
    _draw_panel(ax_all, data, marks, cmap, norm)
    _draw_panel(ax_zoom, data, marks, cmap, norm)
    zoom = _frame_panels(ax_all, ax_zoom, marks, data.title)
    _generation_colourbar(fig, [ax_all, ax_zoom], cmap, norm, n_gen)
    fig.canvas.draw()
    placed = _label_standards(ax_all, ax_zoom, marks, zoom)
    save(fig, path)
    return {
        "generations": marks.gens,
        "front": marks.front,
        "standards": marks.std,
        "optimum": data.optimum,
        "infeasible": marks.bad,
        "zoom": zoom,
        "labels": placed,
    }


def plot_convergence(generation, hypervolume, best_H1, best_H2, units: str, path, title: str = "") -> dict:
    """Hypervolume and the best H1, H2 of the survivors against the generation."""
    g = np.asarray(generation, float)
    data = {
        "generation": g,
        "hypervolume": np.asarray(hypervolume, float),
        "best_H1": np.asarray(best_H1, float),
        "best_H2": np.asarray(best_H2, float),
    }
    fig = figure(8.0, 7.0)
    axes = fig.subplots(3, 1, sharex=True)
    rows = (
        ("hypervolume", f"hypervolume ({units}²)", "C0"),
        ("best_H1", f"best H1 ({units})", "C1"),
        ("best_H2", f"best H2 ({units})", "C2"),
    )
    for ax, (key, ylabel, color) in zip(axes, rows):
        ax.plot(g, data[key], "o-", color=color, ms=3.5, lw=1.4)
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
    axes[0].set_title(title or "convergence of the study", fontsize=11)
    axes[-1].set_xlabel("generation")
    if len(g) and g.max() < 30:
        axes[-1].set_xticks(np.arange(0, g.max() + 1, max(1, int(np.ceil((g.max() + 1) / 12)))))
    save(fig, path)
    return data
