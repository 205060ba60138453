"""The report's speed-up figure: H1 and H2 of the optimum and the modified sine against the index time.

The optimum's points are the probes of the speed-up search (``study.speedup.find_speedup``), the
modified sine's its runs at the same index times; the dashed lines are the modified sine's H1, H2
at the design t_f (what the optimum must not exceed) and the shortest t_f found.
"""

from __future__ import annotations

import numpy as np

from .style import figure, save

__all__ = ["probe_rows", "plot_speedup"]


def probe_rows(probes: list[dict]) -> np.ndarray:
    """(n, 3) rows of (t_f s, H1, H2) from a search's probes (``Speedup.as_dict()["probes"]``), NaN where
    a probe's run did not end ``ok``."""
    return np.array(
        [(p["t_f"], p["H1"], p["H2"]) if p["status"] == "ok" else (p["t_f"], np.nan, np.nan) for p in probes],
        dtype=float,
    ).reshape(-1, 3)


def plot_speedup(
    t_f: float,
    optimum: np.ndarray,
    reference: np.ndarray,
    found: dict,
    path,
    units: str = "m",
    labels: tuple[str, str] = ("optimum", "modified sine"),
) -> dict:
    """``optimum``, ``reference``: (n, 3) rows of (t_f s, H1, H2) in ``units`` (NaN where a run did not
    measure); ``t_f``: the design index time (s); ``found``: ``Speedup.as_dict()``.  H1, H2 in mm when
    ``units`` is m."""
    scale, unit = (1e3, "mm") if units == "m" else (1.0, units)
    fig = figure(10.0, 4.2)
    axes = fig.subplots(1, 2, sharex=True)
    data = {}
    for ax, col, name in zip(axes, (1, 2), ("H1", "H2")):
        for rows, label, style in ((optimum, labels[0], "o-"), (reference, labels[1], "s--")):
            rows = rows[np.argsort(rows[:, 0])] if len(rows) else rows.reshape(0, 3)
            ax.plot(rows[:, 0], scale * rows[:, col], style, lw=1.2, ms=5, label=label)
            data[f"{label} {name}"] = (rows[:, 0], scale * rows[:, col])
        ax.axhline(
            scale * found[f"reference_{name}"], color="0.4", lw=0.8, ls=":", label=f"{labels[1]} at t_f = {t_f:g} s"
        )
        ax.axvline(t_f, color="0.6", lw=0.8)
        if found.get("t_f_s") is not None:
            ax.axvline(found["t_f_s"], color="C2", lw=1.2, ls="-.", label=f"shortest t_f, {found['t_f_s']:.4g} s")
        ax.set_xlabel("index time t_f (s), dwell kept")
        ax.set_ylabel(f"{name} ({unit})")
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=7)
    if found.get("status") == "found":
        title = (
            f"{labels[0]} at the modified sine's sloshing: index time {-100 * found['index_time_reduction']:+.1f} %, "
            f"throughput {100 * found['throughput_gain']:+.1f} % ({found['evaluations']} runs of the search)"
        )
    else:
        title = f"speed-up: {found.get('status')}: {found.get('message')}"
    fig.suptitle(title, fontsize=10)
    save(fig, path)
    return data
