"""Curves designed on the bottle's linear modal model, checked in CFD: does a richer family beat ~3 mm?

The optimum of the default study without drive limits (``curves/nolimits-g005-i011.csv``,
its rows named ``nolimits-g005-i011``) reaches H2 = 3.07 mm on the ``study`` mesh, 58 % below the
modified sine; linear theory gives it 3.11 mm.  Its
children are weighted sums of the standard curves, so a richer family might go lower.
This benchmark designs curves outside that span on the linear model alone and runs them
in interFoam:

* family: A(T) = sum_k a_k sin(pi k T), k = 1..K (A = 0 at both ends), with S(1) = 1 and
  V(1) = 0 as equality constraints (two linear conditions on a);
* design (scipy SLSQP, the epigraph form): minimise the largest linear residual wall rise over
  [t_r, t_c] at three mode-frequency scales (0.95, 1, 1.05: robust to the bottle's shoulder and
  to the shift at large amplitude), subject to the linear H1 <= ``h1`` over the cycle,
  V >= 0 and, if given, |A| <= ``amax``.  The linear model is ``modal.linear_levels`` for the
  cylinder of the default bottle's radius at the rest level and its depth (gradients by
  finite differences over a batch of curves);
* each design, the optimum and the modified sine are then run with the CFD evaluator
  (``study`` mesh, serial, one after another).

Writes ``benchmarks/results/modal_design.csv`` (a row as soon as a run ends),
``modal_design/`` (the designed curves as curve CSVs and their h_max(t) series),
``modal_design_azimuthal.csv`` (the residual's azimuthal modes at the wall: the rise at the
wall faces, ``levels.wall_face_levels``, fitted by cos/sin(m phi), m = 0..3, at every step;
the largest amplitude of each over [t_r, t_c]) and ``modal_design.png`` (CFD against linear
H2; the residual's spectrum; its azimuthal modes).

    .venv/bin/python benchmarks/studies/modal_design.py [--designs 12:10:11.5 16:10:11.5 20:10:11.5 20:none:11.5]
        [--mesh study] [--work-dir DIR]
    .venv/bin/python benchmarks/studies/modal_design.py --azimuthal   # only the modes, from the cases left in DIR
    .venv/bin/python benchmarks/studies/modal_design.py --plot        # only the figure
    .venv/bin/python benchmarks/studies/modal_design.py --modes-of CASE_DIR ...   # the modes of any run case

A design is ``K:amax:h1`` (harmonics, peak |A| or ``none``, linear H1 bound in mm).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np
from scipy import special
from scipy.linalg import null_space
from scipy.optimize import minimize
from sloshopt.curves.curve import Curve, grid, write_curve_csv
from sloshopt.curves.specs import resolve_spec
from sloshopt.evaluators.cfd import CFDEvaluator, CFDSettings
from sloshopt.foam import DEFAULT_BOTTLE, INSTALL_HINT, have_interfoam
from sloshopt.foam.levels import wall_face_levels
from sloshopt.physics.modal import CylinderModel, linear_levels
from sloshopt.physics.motion import MotionParams

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/common.py
from common import RESULTS, read_csv, write_csv  # noqa: E402

OUT = RESULTS / "modal_design"
OPTIMUM = RESULTS / "curves" / "nolimits-g005-i011.csv"
FIELDS = (
    "curve",
    "harmonics",
    "amax",
    "h1_bound_mm",
    "peak_A",
    "linear_H1_mm",
    "linear_H2_mm",
    "status",
    "H1_mm",
    "H2_mm",
    "H1_vs_ms_pct",
    "H2_vs_ms_pct",
    "wall_time_s",
    "load",
)
AZIMUTHAL = RESULTS / "modal_design_azimuthal.csv"
MODES = (0, 1, 2, 3)
SCALES = (0.95, 1.0, 1.05)
T_R = 0.6
RADIUS = float(DEFAULT_BOTTLE.radius(DEFAULT_BOTTLE.rest_level))
DEPTH = DEFAULT_BOTTLE.rest_level


def sine_series(a: np.ndarray, T: np.ndarray) -> np.ndarray:
    """S, V, A, J (4, n) of A(T) = sum_k a_k sin(pi k T), k = 1..len(a), from S(0) = V(0) = 0."""
    w = np.pi * np.arange(1, len(a) + 1)[:, None]
    a = np.asarray(a, dtype=float)[:, None]
    return np.stack(
        [
            (a * (T - np.sin(w * T) / w) / w).sum(0),
            (a * (1 - np.cos(w * T)) / w).sum(0),
            (a * np.sin(w * T)).sum(0),
            (a * w * np.cos(w * T)).sum(0),
        ]
    )


def design(K: int, amax: float | None, h1: float, motion: MotionParams, starts: int = 3, seed: int = 1) -> np.ndarray:
    """Coefficients a (K,) of the design with the least robust linear H2 found from ``starts`` starts."""
    T = grid()
    k = np.arange(1, K + 1)
    rows = np.stack([1 / (np.pi * k), np.where(k % 2 == 1, 2 / (np.pi * k), 0.0)])  # S(1), V(1) of a
    a0 = np.zeros(K)
    a0[1] = 2 * np.pi  # the cycloidal: S(1) = 1, V(1) = 0
    N = null_space(rows)
    m = N.shape[1]
    basis = np.stack([sine_series(N[:, j], T) for j in range(m)])  # (m, 4, n): S, V, A, J are linear in a
    base = sine_series(a0, T)
    inner = slice(4, -4, 4)  # V >= 0 and |A| <= amax checked on every 4th point (V = 0 at the ends)
    eps = 1e-4

    def rises(c):
        """Linear wall rise (scales, 1 + m, time) at c and at c + eps e_j."""
        curves = base + np.tensordot(np.vstack([c, c + eps * np.eye(m)]), basis, axes=1)
        return [linear_levels(curves, motion, CylinderModel(RADIUS, DEPTH, frequency_scale=f), T_R) for f in SCALES]

    bound = [h1]  # the H1 bound of the current stage, m

    cache = {}

    def parts(x):
        """Rise at x's c over all scales (scales * time,), its Jacobian (m, scales * time), the window mask."""
        key = x[:-1].tobytes()
        if key not in cache:
            cache.clear()
            cache[key] = _parts(x)
        return cache[key]

    def _parts(x):
        lv = rises(x[:-1])
        late = lv[0].t >= T_R
        h = np.concatenate([v.rise[0] for v in lv])
        J = np.concatenate([(v.rise[1:] - v.rise[0]) / eps for v in lv], axis=1)  # (m, scales * time)
        return h, J, np.concatenate([late] * len(lv))

    def sampled(L):
        """Every 3rd time sample of the window and of the whole cycle: indices into the rise."""
        return np.flatnonzero(L)[::3], np.arange(L.size)[::3]

    def fun(x):
        h, _, L = parts(x)
        late, every = sampled(L)
        c = x[:-1]
        out = [1e3 * (x[-1] - h[late]), 1e3 * (bound[0] - h[every]), (base[1] + c @ basis[:, 1])[inner]]
        if amax is not None:
            A = (base[2] + c @ basis[:, 2])[inner]
            out += [amax - A, amax + A]
        return np.concatenate(out)

    def jac(x):
        _, J, L = parts(x)
        late, every = sampled(L)
        z = np.zeros((basis[:, 1, inner].shape[1], 1))
        out = [
            np.hstack([-1e3 * J[:, late].T, 1e3 * np.ones((late.size, 1))]),
            np.hstack([-1e3 * J[:, every].T, np.zeros((every.size, 1))]),
            np.hstack([basis[:, 1, inner].T, z]),
        ]
        if amax is not None:
            out += [np.hstack([-basis[:, 2, inner].T, z]), np.hstack([basis[:, 2, inner].T, z])]
        return np.vstack(out)

    # Starts: the optimum and the modified sine projected on the family (least squares in A), and noise.
    B = basis[:, 2].T
    proj = [
        np.linalg.lstsq(B, resolve_spec(s).samples[2] - base[2], rcond=None)[0] for s in (str(OPTIMUM), "modified-sine")
    ]
    rng = np.random.default_rng(seed)
    best, best_h2 = None, np.inf
    for i in range(starts):
        c = proj[i] if i < len(proj) else proj[0] + rng.normal(0.0, 1.0, m)
        for bound[0] in (1.6 * h1, 1.3 * h1, 1.15 * h1, h1):  # tighten the H1 bound step by step
            h, _, L = parts(np.r_[c, 0.0])
            res = minimize(
                lambda x: 1e3 * x[-1],
                np.r_[c, h[L].max()],
                jac=lambda x: np.r_[np.zeros(m), 1e3],
                method="SLSQP",
                constraints=[{"type": "ineq", "fun": fun, "jac": jac}],
                options={"maxiter": 300, "ftol": 1e-9},
            )
            c = res.x[:-1]
        h, _, L = parts(np.r_[c, 0.0])
        feasible = fun(np.r_[c, h[L].max()]).min() > -1e-3
        if feasible and h[L].max() < best_h2:
            best, best_h2 = c, h[L].max()
    if best is None:
        raise RuntimeError(f"no feasible design for K={K}, amax={amax}, h1={1e3 * h1:g} mm")
    return a0 + N @ best


def run_cfd(curve: Curve, mesh: str, work: Path) -> dict:
    """One CFD evaluation of ``curve``; its h_max(t) series goes to OUT/<name>.series.csv (t s, h mm)."""
    load = os.getloadavg()[0]
    r = CFDEvaluator(CFDSettings(mesh=mesh, work_dir=work, wall_limit_s=3600)).evaluate([curve])[0]
    if r.series.size:
        np.savetxt(
            OUT / f"{curve.name}.series.csv",
            np.c_[r.t, 1e3 * r.series],
            delimiter=",",
            header="t_s,h_max_mm",
            comments="",
            fmt="%.6g",
        )
    return {
        "status": str(r.status),
        "H1_mm": round(1e3 * r.H1, 3),
        "H2_mm": round(1e3 * r.H2, 3),
        "wall_time_s": r.info.wall_time_s,
        "load": round(load, 2),
    }


def azimuthal_modes(case_dir: Path) -> dict:
    """Largest amplitude (mm) over [t_r, t_c] of each azimuthal mode m of the rise at the wall faces:
    least squares of the faces' rise on 1, cos(m phi), sin(m phi) at every time step."""
    t, xy, rise = wall_face_levels(case_dir)
    phi = np.arctan2(xy[:, 1], xy[:, 0])
    basis = np.column_stack([np.ones_like(phi)] + [f(m * phi) for m in MODES[1:] for f in (np.cos, np.sin)])
    coef = np.linalg.lstsq(basis, rise[t >= T_R].T, rcond=None)[0]  # (1 + 2 * 3, steps)
    amp = [np.abs(coef[0])] + [np.hypot(coef[2 * m - 1], coef[2 * m]) for m in MODES[1:]]
    return {f"m{m}_mm": round(1e3 * float(a.max()), 3) for m, a in zip(MODES, amp)}


def write_azimuthal(work_dir: Path, names: list[str]) -> None:
    """AZIMUTHAL from the cases of ``names`` under ``work_dir`` (one evaluator work dir per curve)."""
    rows = []
    for name in names:
        cases = sorted((work_dir / name).glob("*/sloshopt-case.json"))
        if cases:
            rows.append({"curve": name, **azimuthal_modes(cases[-1].parent)})
    write_csv(AZIMUTHAL, ["curve", *(f"m{m}_mm" for m in MODES)], rows)


def mode_frequency(xi: float, g: float = 9.81) -> float:
    """Frequency (Hz) of the cylinder's mode with k = xi / RADIUS (xi a zero of J_m'; J_0' = -J_1), depth DEPTH."""
    k = xi / RADIUS
    return float(np.sqrt(g * k * np.tanh(k * DEPTH)) / (2 * np.pi))


def plot(out_png: Path) -> None:
    """CFD against linear H2 of every row, and the spectrum of h_max(t) over [t_r, t_c] of the optimum and
    the designs, with the frequencies of the cylinder's first modes m = 0, 1, 2 marked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = read_csv(RESULTS / "modal_design.csv")
    fig, (left, right, modes) = plt.subplots(1, 3, figsize=(17, 4.8), constrained_layout=True)
    for k, r in enumerate(rows):
        x, y = float(r["linear_H2_mm"]), float(r["H2_mm"])
        left.plot(x, y, "o", color="C3" if r["harmonics"] else "k")
        left.annotate(r["curve"], (x, y), fontsize=7, xytext=(5, 6 if k % 2 else -9), textcoords="offset points")
    top = max(max(float(r["H2_mm"]), float(r["linear_H2_mm"])) for r in rows) * 1.1
    left.plot([0, top], [0, top], color="0.6", lw=0.8, ls="--", label="CFD = linear")
    ms = next(float(r["H2_mm"]) for r in rows if r["curve"] == "modified-sine")
    left.axhline(ms / 3, color="C2", lw=0.8, label="the paper's margin: 67 % below the modified sine")
    left.set(
        xlabel="linear theory H2 (mm)",
        ylabel="CFD H2, study mesh (mm)",
        xlim=(0, top),
        ylim=(0, top),
        title="designed curves (red), the optimum and the modified sine",
    )
    left.legend(fontsize=8)
    for r in rows:
        if r["curve"] == "modified-sine":
            continue
        d = np.loadtxt(OUT / f"{r['curve']}.series.csv", delimiter=",", skiprows=1)
        t, h = d[:, 0], d[:, 1]
        x = h[t >= T_R] - h[t >= T_R].mean()
        w = np.hanning(x.size)
        n = 8 * x.size  # zero-padded for a smooth line; the resolution stays 1 / (t_c - t_r)
        f = np.fft.rfftfreq(n, t[1] - t[0])
        right.plot(f, 2 * np.abs(np.fft.rfft(x * w, n)) / w.sum(), label=r["curve"], lw=1)
    for m in (0, 1, 2):  # first radial mode of azimuthal order m: k = the first zero of J_m' / R
        f = mode_frequency(special.jnp_zeros(m, 1)[0] if m else special.jn_zeros(1, 1)[0])
        right.axvline(f, color="0.5", lw=0.8, ls=":")
        right.text(f, right.get_ylim()[1] * 0.02, f" m={m} {f:.2f} Hz", rotation=90, fontsize=7, va="bottom")
    f1 = mode_frequency(special.jnp_zeros(1, 1)[0])
    right.axvline(2 * f1, color="0.5", lw=0.8, ls="--")
    right.text(
        2 * f1,
        right.get_ylim()[1] * 0.02,
        " twice m=1: a standing m=1 wave in h_max",
        rotation=90,
        fontsize=7,
        va="bottom",
    )
    right.set(
        xlim=(0, 15),
        xlabel=f"frequency (Hz; resolution {1 / (1.5 - T_R):.1f} Hz)",
        ylabel="amplitude of h_max(t) - mean over [t_r, t_c] (mm)",
        title="the residual's spectrum (t >= t_r)",
    )
    right.legend(fontsize=7)
    if AZIMUTHAL.exists():
        az = read_csv(AZIMUTHAL)
        width = 0.8 / len(az)
        for k, r in enumerate(az):
            modes.bar(
                np.array(MODES) + (k - (len(az) - 1) / 2) * width,
                [float(r[f"m{m}_mm"]) for m in MODES],
                width,
                label=r["curve"],
            )
        modes.set(
            xticks=MODES,
            xticklabels=[f"m = {m}" for m in MODES],
            ylabel="largest amplitude over [t_r, t_c] (mm)",
            title="the residual at the wall, by azimuthal mode",
        )
        modes.legend(fontsize=7)
    fig.savefig(out_png, dpi=130)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--designs", nargs="+", default=["12:10:11.5", "16:10:11.5", "20:10:11.5", "20:none:11.5"])
    ap.add_argument("--mesh", default="study")
    ap.add_argument("--work-dir", default="/tmp/sloshopt-modal-design")
    ap.add_argument("--plot", action="store_true", help="run nothing: draw modal_design.png from the CSVs")
    ap.add_argument(
        "--azimuthal",
        action="store_true",
        help="run nothing: the azimuthal modes of the cases left in --work-dir, then the figure",
    )
    ap.add_argument(
        "--modes-of",
        nargs="+",
        type=Path,
        metavar="CASE_DIR",
        help="run nothing: print the azimuthal modes of these run cases (e.g. sloshopt evaluate's)",
    )
    args = ap.parse_args(argv)
    if args.modes_of:
        for case in args.modes_of:
            print(case, " ".join(f"{k} {v}" for k, v in azimuthal_modes(case).items()))
        return 0
    if args.azimuthal:
        names = [r["curve"] for r in read_csv(RESULTS / "modal_design.csv")]
        write_azimuthal(Path(args.work_dir), names)
    if args.plot or args.azimuthal:
        plot(RESULTS / "modal_design.png")
        return 0
    if not have_interfoam():
        print(f"interFoam not found: {INSTALL_HINT}", file=sys.stderr)
        return 2
    motion = MotionParams()
    OUT.mkdir(parents=True, exist_ok=True)
    todo = []
    for spec in args.designs:
        K, amax, h1 = spec.split(":")
        amax = None if amax == "none" else float(amax)
        t0 = time.monotonic()
        a = design(int(K), amax, 1e-3 * float(h1), motion)
        name = f"sine{K}-A{'inf' if amax is None else f'{amax:g}'}-h{h1}"
        curve = Curve(sine_series(a, grid()), name=name)
        write_curve_csv(curve, OUT / f"{name}.csv")
        print(f"designed {name} in {time.monotonic() - t0:.0f} s: a = {np.round(a, 3).tolist()}", flush=True)
        todo.append((curve, {"harmonics": K, "amax": "" if amax is None else amax, "h1_bound_mm": h1}))
    todo += [(resolve_spec(str(OPTIMUM)), {}), (resolve_spec("modified-sine"), {})]
    out = RESULTS / "modal_design.csv"
    rows = []
    for curve, extra in todo:
        lin = linear_levels(curve.samples[None], motion, CylinderModel(RADIUS, DEPTH), T_R)
        cfd = run_cfd(curve, args.mesh, Path(args.work_dir) / curve.name)
        rows.append(
            {
                "curve": curve.name,
                **{"harmonics": "", "amax": "", "h1_bound_mm": ""},
                **extra,
                "peak_A": round(float(np.abs(curve.samples[2]).max()), 3),
                "linear_H1_mm": round(1e3 * float(lin.H1[0]), 3),
                "linear_H2_mm": round(1e3 * float(lin.H2[0]), 3),
                **cfd,
            }
        )
        ms = next((r for r in rows if r["curve"] == "modified-sine"), None)
        for r in rows:
            for q in ("H1", "H2"):
                r[f"{q}_vs_ms_pct"] = round(100 * (r[f"{q}_mm"] / ms[f"{q}_mm"] - 1), 1) if ms else ""
        write_csv(out, FIELDS, rows)
        print(
            f"{curve.name}: linear {rows[-1]['linear_H1_mm']} / {rows[-1]['linear_H2_mm']} mm, CFD {cfd['status']} "
            f"{cfd['H1_mm']} / {cfd['H2_mm']} mm, {cfd['wall_time_s']} s",
            flush=True,
        )
    write_azimuthal(Path(args.work_dir), [r["curve"] for r in rows])
    plot(RESULTS / "modal_design.png")
    print(f"written {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
