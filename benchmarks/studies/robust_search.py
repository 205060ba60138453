"""Which search levers let a robust study reach its target in few expensive runs? (on the surrogate)

    PYTHONPATH=workflow NUMBA_NUM_THREADS=1 .venv/bin/python benchmarks/studies/robust_search.py levers \
        [--truths 0.95 1.06] [--seeds 1 2 3 4 5] [--levers plain seeded band-seeded gp gp-mf seeded+gp ...]
    PYTHONPATH=workflow NUMBA_NUM_THREADS=1 .venv/bin/python benchmarks/studies/robust_search.py reach \
        [--truths 0.95 1.06] [--seeds 1 2 3] [--factors 1.25 1.5 1.75 2.0 0] [--reach-budget 40x50]
    PYTHONPATH=workflow .venv/bin/python benchmarks/studies/robust_search.py plot

The envelope: t_f x {0.9, 1.0, 1.1} x rest level {20, 25, 30} mm of the default bottle, 9 points.  A curve's
objectives are its worst ratios, max over the points p of H1(c, p) / H1(MS, p) and of H2(c, p) / H2(MS, p), MS the
modified sine at the same point.  Target: both at most 0.85 and 0.60.  Drive limits: the config's (peak |A| <= 1.25
x 5.528, |J| <= 10 x 69.47 at the design t_f) held at t_f x 0.9: |A| <= 5.60, |J| <= 506 on the curve.

The test bed: the *truth* (what the budget counts, one run = one curve at one point) is each point's dual pendulum
tuned to the bottle's first mode at the point's fill (``surrogate_seeds.tuned_pendulum``, as
``StudySettings.surrogate_seeding`` tunes it), its frequency times ``--truths`` (l / f^2) and its c/m times
``--damping`` (2: 0.1 1/s); the *cheap model* (free) is the nominal tuned pendulum (frequency x 1, c/m 0.05 1/s).

Levers (``--levers``; a ``+es`` suffix adds early stopping to any of them):
``plain``        NSGA-II (the library's breed / survive / select_parents, population 16) on the truth from the 16
                 standard curves (curves over the drive limits cost nothing, as in the study: 5 run, 45 runs).
``seeded``       the same NSGA-II; generation 0 the modified sine and ``--robust-seeds`` curves spread along the
                 front of a free worst-ratio NSGA-II (``--cheap-budget``) on the cheap model.
``band-seeded``  as ``seeded``, the cheap study's worst ratio also over the cheap pendulum at frequency x
                 ``--band`` at every point (27 virtual points): seeds insensitive across a wider band.
``gp``           generation 0 of ``plain``; then each round a Gaussian process (``optimize.model.fit_model``, one
                 over all points: the point's t_f factor and fill and the cheap pendulum's log H1, H2 at frequency x
                 ``--bank`` as inputs) fitted to every truth run so far proposes: NSGA-II on the lower confidence
                 bound of its worst ratio (``--insilico``), its last population and children screened by
                 ``optimize.screening.select_by_model`` (hypervolume with believer, ``--kappa``) to ``--batch`` curves.
``gp-mf``        as ``gp``, the GP learning log(truth / cheap nominal) at each point (the cheap model as its mean).
``seeded+gp``, ``seeded+gp-mf``, ``band-seeded+gp``: robust seeds as generation 0, then the GP proposes.
``+es``          each curve runs its points one at a time, the points most often worst so far first (fastest
                 first on a tie); it stops once its partial worst ratio (a lower bound) is dominated by the front of
                 the fully run curves of earlier rounds.  Saved runs buy more curves within the budget.

``levers`` writes ``runs.csv`` (one row per truth, lever, seed and run count), ``summary.csv`` (mean and std over
seeds at ``--budgets``) and ``wall.csv``; ``reach`` writes ``reach.csv`` (large plain NSGA-II studies on the truth
and on the cheap model at drive reserves ``--factors``, 0 = no limit); ``plot`` draws ``robust_search.png``.
All under ``--out`` (default benchmarks/results/robust_search).
"""

from __future__ import annotations

import argparse
import csv
import sys
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from sloshopt.foam.geometry import DEFAULT_BOTTLE
from sloshopt.optimize.drive import DriveLimits
from sloshopt.optimize.genetics import DEFAULT_MAX_END_A, Operators, breed, initial_population, shape_violations
from sloshopt.optimize.model import ObjectiveModel, fit_model
from sloshopt.optimize.nsga import constraint_violation, hypervolume, non_dominated, select_parents, survive
from sloshopt.optimize.screening import Picks, select_by_model
from sloshopt.physics.motion import MotionParams
from sloshopt.physics.pendulum import PendulumParams, simulate
from sloshopt.study.confirm import spread_along_front
from sloshopt.study.envelope import drive_at_fastest, operating_points
from sloshopt.study.records import load_seeds
from sloshopt.study.speedup import shifted_motion
from sloshopt.study.surrogate_seeds import tuned_pendulum

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "benchmarks" / "results" / "robust_search"
ENVELOPE = {"t_f_scale": [0.9, 1.0, 1.1], "rest_level": [0.020, 0.025, 0.030]}
MOTION = MotionParams(R_w=0.45, theta_f=0.35, t_f=0.45, t_c=1.5, tau=0.02)  # config/config.yaml
T_R, C_M, N_POINTS = 0.6, 0.05, 1025
SIGMA_C, SIGMA_M, REDRAWS = 1.0, 0.1, 100
MS_PEAK_A, MS_PEAK_J = 5.528, 69.47
TARGET = np.array([0.85, 0.60])
HV_REF = np.array([1.2, 1.2])
MS = "modified-sine"


# -- the test bed ------------------------------------------------------------------------------------------------


def drive_limits(factor: float) -> DriveLimits:
    """|A| <= factor x the modified sine's, |J| <= 10 x its, at the design t_f, held at the fastest point
    (factor 0: no limit)."""
    if not factor:
        return DriveLimits()
    points = operating_points(ENVELOPE)
    return drive_at_fastest(DriveLimits(round(factor * MS_PEAK_A, 4), round(10 * MS_PEAK_J, 2)), points)


@dataclass(frozen=True)
class Pendulums:
    """One dual pendulum per (virtual) point: its motion, t_r and parameters; ``H`` runs them all."""

    items: tuple  # (label, t_f_scale, rest_level, motion, t_r, PendulumParams)

    @classmethod
    def envelope(cls, frequency: float = 1.0, damping: float = 1.0, band=(1.0,)) -> Pendulums:
        """Each envelope point's pendulum tuned to the default bottle at its fill, frequency x ``frequency``
        x each factor of ``band``, c/m x ``damping``."""
        items = []
        for p in operating_points(ENVELOPE):
            motion, t_r = shifted_motion(MOTION, T_R, p.t_f_scale * MOTION.t_f)
            tuned = tuned_pendulum(DEFAULT_BOTTLE.mode_wavenumber(p.rest_level), p.rest_level, PendulumParams(c_m=C_M))
            for b in band:
                f = frequency * b
                items.append(
                    (
                        p.label + ("" if b == 1.0 else f"-x{b:g}"),
                        p.t_f_scale,
                        p.rest_level,
                        motion,
                        t_r,
                        replace(tuned, l=tuned.l / f**2, c_m=tuned.c_m * damping),
                    )
                )
        return cls(tuple(items))

    def __len__(self):
        return len(self.items)

    def H(self, samples: np.ndarray, which=None) -> np.ndarray:
        """(H1, H2) rad of curves ``samples`` (B, 4, n) at the points ``which`` (default all): (B, P, 2);
        +inf where the pendulum diverged."""
        which = range(len(self.items)) if which is None else which
        out = []
        for k in which:
            _, _, _, motion, t_r, pend = self.items[k]
            sim = simulate(samples, motion, pend, t_r)
            out.append(np.where(sim.finite[:, None], sim.H, np.inf))
        return np.stack(out, axis=1) if out else np.empty((len(samples), 0, 2))


def constraints(X: np.ndarray, drive: DriveLimits) -> np.ndarray:
    """G (B, 4) as ``operators.objectives_and_constraints`` builds it (column 2, failed runs, filled later)."""
    return np.column_stack([shape_violations(X, DEFAULT_MAX_END_A), np.zeros(len(X)), drive.violations(X)])


def worst_ratio(H: np.ndarray, H_ms: np.ndarray) -> np.ndarray:
    """(B, 2): max over points of H / H_ms (NaN points, not run, left out; +inf for a curve with none)."""
    R = H / H_ms[None]
    out = np.where(np.isnan(R), -np.inf, R).max(axis=1)
    return np.where(out > -np.inf, out, np.inf)


class Cheap:
    """The free model: worst ratio over its points against the modified sine's on the same model."""

    def __init__(self, pendulums: Pendulums, ms: np.ndarray):
        self.pendulums = pendulums
        self.H_ms = pendulums.H(ms[None])[0]

    def __call__(self, X: np.ndarray) -> np.ndarray:
        return worst_ratio(self.pendulums.H(X), self.H_ms)


class Truth:
    """The expensive evaluator: counts runs (curve x point), keeps every curve it ran (``log``)."""

    def __init__(self, pendulums: Pendulums, ms: np.ndarray, budget: int, early_stop: bool = False):
        self.pendulums, self.budget, self.early_stop = pendulums, budget, early_stop
        self.runs, self.saved = 0, 0
        self.X, self.Hp, self.full, self.runs_at = [], [], [], []  # per curve: samples, (P, 2), all points run, runs
        self.known = {}  # a curve run before (the modified sine in generation 0): its F, no new runs
        self.H_ms = self._run(ms[None], range(len(pendulums)))[0]  # the modified sine: 9 runs, always first
        self._keep(ms, self.H_ms, True)

    def _run(self, X, which):
        self.runs += len(X) * len(which)
        return self.pendulums.H(X, which)

    def _keep(self, x, H, full):
        self.known[x.tobytes()] = worst_ratio(H[None], self.H_ms)[0]
        self.X.append(x)
        self.Hp.append(H)
        self.full.append(full)
        self.runs_at.append(self.runs)

    @property
    def left(self) -> int:
        return self.budget - self.runs

    def front(self) -> np.ndarray:
        """Worst ratios of the fully run curves on their front (m, 2)."""
        F = self.F()[np.array(self.full)]
        return F[non_dominated(F, np.isfinite(F).all(axis=1))] if len(F) else F

    def F(self) -> np.ndarray:
        return worst_ratio(np.array(self.Hp), self.H_ms)

    def order(self) -> list[int]:
        """Points most often worst so far first (either objective), fastest then emptiest on a tie."""
        P = len(self.pendulums)
        count = np.zeros(P)
        for H, full in zip(self.Hp, self.full):
            if full and len(self.Hp) > 1:
                R = H / self.H_ms
                for j in range(2):
                    if np.isfinite(R[:, j]).any():
                        count[int(np.nanargmax(R[:, j]))] += 1
        keys = [(-count[k], self.pendulums.items[k][1], self.pendulums.items[k][2]) for k in range(P)]
        return sorted(range(P), key=lambda k: keys[k])

    def __call__(self, X: np.ndarray, G: np.ndarray) -> np.ndarray:
        """Worst ratios (B, 2) of the curves X that keep the constraints G, while the budget lasts (+inf for the
        others, G[:, 2] = 1 for those not run); stopped curves get their partial worst ratio (a lower bound)."""
        P = len(self.pendulums)
        F = np.full((len(X), 2), np.inf)
        ok = constraint_violation(G) <= 0
        front = self.front()
        order = self.order()
        for b in np.flatnonzero(ok):
            if X[b].tobytes() in self.known:
                F[b] = self.known[X[b].tobytes()]
                continue
            if self.left < P and not (self.early_stop and self.left > 0):
                G[b, 2] = 1.0
                continue
            if not self.early_stop:
                H = self._run(X[b : b + 1], range(P))[0]
                self._keep(X[b], H, True)
                F[b] = worst_ratio(H[None], self.H_ms)[0]
                continue
            H = np.full((P, 2), np.nan)
            done = 0
            for k in order:
                if self.left <= 0:
                    break
                H[k] = self._run(X[b : b + 1], [k])[0, 0]
                done += 1
                lb = worst_ratio(H[None], self.H_ms)[0]
                if done < P and len(front) and np.any(np.all(front <= lb, axis=1) & np.any(front < lb, axis=1)):
                    break
            if done == 0:
                G[b, 2] = 1.0
                continue
            self.saved += P - done
            self._keep(X[b], H, done == P)
            F[b] = worst_ratio(H[None], self.H_ms)[0]
        G[~np.isfinite(F).all(axis=1) & ok, 2] = 1.0
        return F


# -- NSGA-II on plain arrays (the library's operators) ------------------------------------------------------------


def nsga(
    evaluate,
    seeds: np.ndarray,
    population: int,
    generations: int,
    rng,
    drive: DriveLimits,
    init=None,
    stop=lambda: False,
):
    """NSGA-II as the plain study runs it: generation 0 ``init`` (default the seeds filled up with children),
    then ``population`` children a generation (``genetics.breed`` with redraws under the drive limits).
    ``evaluate(X, G)`` -> F (may flag G[:, 2]).  Returns the survivors' X, F, G, rank, crowding and the last
    children's X, F, G."""
    operators = Operators(SIGMA_C, SIGMA_M, REDRAWS, DEFAULT_MAX_END_A, drive)
    X = initial_population(seeds, population, operators, rng) if init is None else init
    G = constraints(X, drive)
    F = evaluate(X, G)
    kids = (X, F, G)
    idx, rank, crowd = survive(F, G, min(population, len(X)), rng)
    X, F, G = X[idx], F[idx], G[idx]
    for _ in range(1, generations):
        if stop():
            break
        pairs = select_parents(F, G, rank, crowd, population, rng)
        C, _ = breed(X[pairs[:, 0]], X[pairs[:, 1]], seeds, operators, rng)
        GC = constraints(C, drive)
        FC = evaluate(C, GC)
        kids = (C, FC, GC)
        XA, FA, GA = np.concatenate([X, C]), np.concatenate([F, FC]), np.concatenate([G, GC])
        idx, rank, crowd = survive(FA, GA, population, rng)
        X, F, G = XA[idx], FA[idx], GA[idx]
    return X, F, G, rank, crowd, kids


def robust_seeds(cheap: Cheap, seeds: np.ndarray, count: int, budget: tuple, seed: int, drive: DriveLimits):
    """``count`` curves spread along the front of a free worst-ratio NSGA-II on ``cheap`` (population x
    generations ``budget``) from the standard curves."""
    rng = np.random.default_rng([seed, 11])
    X, F, G, rank, _, _ = nsga(lambda X, G: cheap(X), seeds, budget[0], budget[1], rng, drive)
    return X[spread_along_front(F, G, rank, count)]


# -- the model proposes --------------------------------------------------------------------------------------------


class Features:
    """Per (curve, point) inputs of the GP: the point's t_f factor and fill, log H1, H2 of the cheap pendulum at
    frequency x each factor of ``bank`` there; and the cheap nominal's log H (the mean of ``gp-mf``)."""

    def __init__(self, bank):
        self.bank = tuple(bank)
        self.pend = Pendulums.envelope(band=self.bank)
        self.nominal = self.bank.index(1.0)
        self.coords = np.array([[p[1], 1e3 * p[2]] for p in self.pend.items[:: len(self.bank)]])

    def __call__(self, X: np.ndarray):
        """(B, 9, d) features and (B, 9, 2) cheap nominal H."""
        nb = len(self.bank)
        H = self.pend.H(X).reshape(len(X), -1, nb, 2)
        logH = np.log(np.maximum(H, 1e-9))
        feats = np.concatenate(
            [np.broadcast_to(self.coords, (len(X),) + self.coords.shape), logH.reshape(len(X), H.shape[1], 2 * nb)],
            axis=2,
        )
        return feats, H[:, :, self.nominal]


def fit_subsampled(X: np.ndarray, H: np.ndarray, seed: int, rows: int) -> ObjectiveModel:
    """``fit_model`` with its kernels' hyperparameters fitted on at most ``rows`` random rows, then the GPs
    conditioned on every row with those kernels fixed (the fit is O(N^3) per optimiser step: at 450 rows one
    ``fit_model`` takes about a minute, this a few seconds).  A candidate for the library: ``fit_model(...,
    max_fit_rows=)`` in ``optimize/model.py``."""
    from sklearn.base import clone

    use = np.flatnonzero(np.isfinite(X).all(axis=1) & np.isfinite(H).all(axis=1) & (H > 0).all(axis=1))
    if len(use) <= rows:
        return fit_model(X, H, seed)
    sub = np.random.default_rng(seed).choice(use, rows, replace=False)
    model = fit_model(X[sub], H[sub], seed)
    pipes = []
    for j, pipe in enumerate(model.pipelines):
        full = clone(pipe)
        full[-1].set_params(kernel=pipe[-1].kernel_, optimizer=None)
        full.fit(X[use], np.log(H[use, j]))
        pipes.append(full)
    return ObjectiveModel(tuple(pipes), len(use))


def propose(
    truth: Truth,
    features: Features,
    seeds: np.ndarray,
    drive: DriveLimits,
    rng,
    seed: int,
    residual: bool,
    batch: int,
    kappa: float,
    insilico: tuple,
    explore: int,
    fit_rows: int = 90,
) -> np.ndarray:
    """``batch`` curves for the truth: a GP fitted to every truth run so far, NSGA-II in silico on its optimistic
    worst ratio, the last population and children screened by hypervolume (``select_by_model``)."""
    Xs = np.array(truth.X)
    Fx, cheapH = features(Xs)
    Hp = np.array(truth.Hp)
    run = np.isfinite(Hp).all(axis=2)
    target = Hp / cheapH if residual else Hp
    model = fit_subsampled(Fx[run], target[run], seed, fit_rows)
    log_ms = np.log(truth.H_ms)

    def predicted(X):
        f, c = features(X)
        pred = model.predict(f.reshape(-1, f.shape[-1]))
        mu = pred.mean.reshape(len(X), -1, 2) + (np.log(np.maximum(c, 1e-9)) if residual else 0.0)
        sd = pred.std.reshape(len(X), -1, 2)
        mean = np.nanmax(mu - log_ms, axis=1)
        lcb = np.nanmax(mu - kappa * sd - log_ms, axis=1)
        return mean, lcb, (mean - lcb) / kappa if kappa > 0 else np.zeros_like(mean)

    def evaluate(X, G):
        _, lcb, _ = predicted(X)
        return np.where(np.isfinite(lcb), np.exp(lcb), np.inf)

    F_truth = truth.F()
    full = np.array(truth.full)
    G0 = constraints(Xs, drive)
    G0[~full, 2] = 1.0
    idx, _, _ = survive(np.where(full[:, None], F_truth, np.inf), G0, min(insilico[0], len(Xs)), rng)
    init = Xs[idx]  # the truth's best so far start the in-silico study
    X, _, _, _, _, kids = nsga(evaluate, seeds, insilico[0], insilico[1], rng, drive, init=init)
    pool = np.concatenate([X, kids[0]])
    mean, _, sd = predicted(pool)
    feasible = constraint_violation(constraints(pool, drive)) <= 0
    dist = np.abs(pool[:, None, 0] - Xs[None, :, 0]).max(axis=2).min(axis=1)
    _, uniq = np.unique(np.round(pool[:, 0], 6), axis=0, return_index=True)
    eligible = feasible & np.isfinite(mean).all(axis=1) & (dist > 1e-4) & np.isin(np.arange(len(pool)), uniq)
    archive = np.where(full[:, None], F_truth, np.inf)
    sel = select_by_model(mean, sd, archive, HV_REF, eligible, Picks(batch, explore, kappa), rng)
    return pool[sel.index]


# -- one study ------------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Options:
    budget: int = 450
    population: int = 16
    robust_seeds: int = 8
    cheap_budget: tuple = (40, 50)
    band: tuple = (0.92, 1.0, 1.08)
    bank: tuple = (0.92, 1.0, 1.08)
    batch: int = 4
    kappa: float = 1.0
    insilico: tuple = (32, 15)
    explore: int = 0
    damping: float = 2.0


def run_lever(lever: str, frequency: float, seed: int, o: Options, drive: DriveLimits) -> Truth:
    names, standard = load_seeds([], N_POINTS)
    ms = standard[names.index(MS)]
    base, early = lever.removesuffix("+es"), lever.endswith("+es")
    truth = Truth(Pendulums.envelope(frequency, o.damping), ms, o.budget, early)
    rng = np.random.default_rng([seed, 1])
    seeds = standard
    if base.split("+")[0] in ("seeded", "band-seeded"):
        band = o.band if base.startswith("band") else (1.0,)
        cheap = Cheap(Pendulums.envelope(band=band), ms)
        robust = robust_seeds(cheap, standard, o.robust_seeds, o.cheap_budget, seed, drive)
        seeds = np.concatenate([standard, robust])
        init = np.concatenate([ms[None], robust])
    else:
        init = standard
    if "gp" not in base:
        nsga(truth, seeds, o.population, 10**6, rng, drive, init=init, stop=lambda: truth.left <= 0)
        return truth
    truth(init, constraints(init, drive))
    features = Features(o.bank)
    k = 0
    while truth.left > 0:
        X = propose(
            truth,
            features,
            seeds,
            drive,
            rng,
            seed + 100 * k,
            base.endswith("gp-mf"),
            o.batch,
            o.kappa,
            o.insilico,
            o.explore,
        )
        before = truth.runs
        truth(X, constraints(X, drive))
        if truth.runs == before:
            break
        k += 1
    return truth


def metrics(truth: Truth, runs: int) -> dict:
    """Of the fully run curves within ``runs`` runs: the best achievement max(r1 / 0.85, r2 / 0.60) and its
    curve's ratios, the least r1, r2, the hypervolume of the worst-ratio front under HV_REF, target met."""
    k = [i for i, r in enumerate(truth.runs_at) if r <= runs and truth.full[i]]
    F = truth.F()[k]
    ach = (F / TARGET).max(axis=1)
    b = int(np.argmin(ach))
    return {
        "curves": len(k),
        "achievement": ach[b],
        "r1": F[b, 0],
        "r2": F[b, 1],
        "min_r1": F[:, 0].min(),
        "min_r2": F[:, 1].min(),
        "hv": hypervolume(F, np.isfinite(F).all(axis=1), HV_REF),
        "met": bool(ach[b] <= 1.0),
    }


# -- the commands --------------------------------------------------------------------------------------------------

RUN_COLUMNS = [
    "truth_frequency",
    "lever",
    "seed",
    "runs",
    "curves",
    "achievement",
    "r1",
    "r2",
    "min_r1",
    "min_r2",
    "hv",
    "met",
    "saved_runs",
    "wall_s",
]


def write_rows(path: Path, columns, rows, append: bool) -> None:
    new = not (append and path.exists())
    with path.open("w" if new else "a", newline="") as fh:
        w = csv.DictWriter(fh, columns)
        if new:
            w.writeheader()
        w.writerows(rows)


def fmt(v):
    return f"{v:.4f}" if isinstance(v, float) else v


def cmd_levers(args, o: Options) -> None:
    drive = drive_limits(args.factor)
    path = args.out / "runs.csv"
    for freq in args.truths:
        for lever in args.levers:
            for seed in args.seeds:
                t0 = time.perf_counter()
                truth = run_lever(lever, freq, seed, o, drive)
                wall = time.perf_counter() - t0
                rows = [
                    {
                        "truth_frequency": freq,
                        "lever": lever,
                        "seed": seed,
                        "runs": r,
                        **metrics(truth, r),
                        "saved_runs": truth.saved,
                        "wall_s": round(wall, 1),
                    }
                    for r in range(50, o.budget + 1, 25)
                ]
                write_rows(path, RUN_COLUMNS, [{k: fmt(v) for k, v in row.items()} for row in rows], True)
                last = rows[-1]
                print(
                    f"truth x{freq} {lever:18s} seed {seed}: {last['curves']} curves, r1 {last['r1']:.3f} "
                    f"r2 {last['r2']:.3f} ach {last['achievement']:.3f} hv {last['hv']:.4f} met {last['met']} "
                    f"saved {truth.saved} ({wall:.1f} s)",
                    flush=True,
                )
    summarize(args.out)


def summarize(out: Path, budgets=(150, 300, 450)) -> None:
    with (out / "runs.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    write_rows(out / "summary.csv", *summary_table(rows, budgets), False)


def summary_table(rows: list[dict], budgets, key: str = "lever") -> tuple[list[str], list[dict]]:
    """Columns and rows of the mean and std (over seeds) of ``runs.csv``-style ``rows`` at each run count of
    ``budgets``, one row per truth, lever (named ``key``) and budget."""
    groups = {}
    for r in rows:
        if int(r["runs"]) in budgets:
            groups.setdefault((r["truth_frequency"], r["lever"], int(r["runs"])), []).append(r)
    cols = [
        "truth_frequency",
        key,
        "runs",
        "seeds",
        "curves",
        "r1_mean",
        "r1_std",
        "r2_mean",
        "r2_std",
        "achievement_mean",
        "achievement_std",
        "met_fraction",
        "hv_mean",
        "hv_std",
        "saved_runs_mean",
        "wall_s_mean",
    ]
    table = []
    for (freq, lever, runs), g in groups.items():

        def col(name, g=g):
            return np.array([float(x[name]) for x in g])

        table.append(
            {
                "truth_frequency": freq,
                key: lever,
                "runs": runs,
                "seeds": len(g),
                "curves": f"{col('curves').mean():.1f}",
                **{
                    f"{n}_{s}": f"{getattr(col(n), s)():.3f}"
                    for n in ("r1", "r2", "achievement")
                    for s in ("mean", "std")
                },
                "met_fraction": f"{np.mean([x['met'] == 'True' for x in g]):.2f}",
                "hv_mean": f"{col('hv').mean():.4f}",
                "hv_std": f"{col('hv').std():.4f}",
                "saved_runs_mean": f"{col('saved_runs').mean():.0f}",
                "wall_s_mean": f"{col('wall_s').mean():.1f}",
            }
        )
    return cols, table


REACH_COLUMNS = [
    "model",
    "truth_frequency",
    "factor",
    "max_abs_A",
    "max_abs_J",
    "population",
    "generations",
    "seed",
    "curves",
    "achievement",
    "r1",
    "r2",
    "min_r1",
    "min_r2",
    "hv",
    "met",
    "wall_s",
]


def cmd_reach(args, o: Options) -> None:
    names, standard = load_seeds([], N_POINTS)
    ms = standard[names.index(MS)]
    pop, gens = (int(n) for n in args.reach_budget.split("x"))
    for factor in args.factors:
        drive = drive_limits(factor)
        for model, freq in [("cheap", 1.0)] + [("truth", f) for f in args.truths]:
            for seed in args.seeds:
                t0 = time.perf_counter()
                ev = Cheap(Pendulums.envelope(freq, 1.0 if model == "cheap" else o.damping), ms)
                _, F, G, _, _, _ = nsga(
                    lambda X, G, ev=ev: ev(X), standard, pop, gens, np.random.default_rng([seed, 7]), drive
                )
                ok = constraint_violation(G) <= 0
                ach = np.where(ok, (F / TARGET).max(axis=1), np.inf)
                b = int(np.argmin(ach))
                row = {
                    "model": model,
                    "truth_frequency": freq,
                    "factor": factor,
                    "max_abs_A": drive.max_abs_A or "",
                    "max_abs_J": drive.max_abs_J or "",
                    "population": pop,
                    "generations": gens,
                    "seed": seed,
                    "curves": pop * gens,
                    "achievement": ach[b],
                    "r1": F[b, 0],
                    "r2": F[b, 1],
                    "min_r1": F[ok, 0].min(),
                    "min_r2": F[ok, 1].min(),
                    "hv": hypervolume(F, ok, HV_REF),
                    "met": bool(ach[b] <= 1),
                    "wall_s": round(time.perf_counter() - t0, 1),
                }
                write_rows(args.out / "reach.csv", REACH_COLUMNS, [{k: fmt(v) for k, v in row.items()}], True)
                print({k: fmt(v) for k, v in row.items()}, flush=True)


def cmd_plot(args) -> None:
    from sloshopt.figures.style import figure, save

    with (args.out / "runs.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    freqs = list(dict.fromkeys(r["truth_frequency"] for r in rows))
    levers = list(dict.fromkeys(r["lever"] for r in rows))
    fig = figure(4.2 * len(freqs), 7.0)
    axes = fig.subplots(2, len(freqs), squeeze=False, sharex=True)
    for c, freq in enumerate(freqs):
        for i, lever in enumerate(levers):
            sel = [r for r in rows if r["truth_frequency"] == freq and r["lever"] == lever]
            if not sel:
                continue
            runs = sorted({int(r["runs"]) for r in sel})
            for ax, key in zip(axes[:, c], ("achievement", "hv")):
                v = np.array([[float(r[key]) for r in sel if int(r["runs"]) == n] for n in runs])
                m, s = v.mean(axis=1), v.std(axis=1)
                ax.plot(runs, m, color=f"C{i % 10}", ls="-" if i < 10 else "--", label=lever, lw=1.2)
                ax.fill_between(runs, m - s, m + s, color=f"C{i % 10}", alpha=0.12)
        axes[0, c].axhline(1.0, color="k", lw=0.8, ls=":")
        axes[0, c].set_title(f"truth: pendulum frequency x {freq}, c/m x 2", fontsize=8)
        axes[0, c].set_ylabel("best max(r1 / 0.85, r2 / 0.60)  (≤ 1: target met)", fontsize=7)
        axes[1, c].set_ylabel(f"hypervolume of worst-ratio front, ref ({HV_REF[0]:g}, {HV_REF[1]:g})", fontsize=7)
        axes[1, c].set_xlabel("truth runs (curve × point)")
    axes[0, 0].legend(fontsize=6)
    fig.suptitle("Robust search levers on the surrogate test bed: mean ± std over seeds", fontsize=9)
    save(fig, args.out / "robust_search.png")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("command", choices=["levers", "reach", "plot", "summary"])
    ap.add_argument("--truths", type=float, nargs="+", default=[0.95, 1.06], help="truth frequency factors")
    ap.add_argument("--damping", type=float, default=2.0, help="truth c/m factor")
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4, 5])
    ap.add_argument("--levers", nargs="+", default=["plain", "seeded", "band-seeded", "gp", "gp-mf", "seeded+gp"])
    ap.add_argument("--factor", type=float, default=1.25, help="drive reserve of the lever studies")
    ap.add_argument("--factors", type=float, nargs="+", default=[1.25, 1.5, 1.75, 2.0, 0.0])
    ap.add_argument("--reach-budget", default="40x50")
    ap.add_argument("--budget", type=int, default=450)
    ap.add_argument("--population", type=int, default=16)
    ap.add_argument("--robust-seeds", type=int, default=8)
    ap.add_argument("--cheap-budget", default="40x50")
    ap.add_argument("--band", type=float, nargs="+", default=[0.92, 1.0, 1.08])
    ap.add_argument("--bank", type=float, nargs="+", default=[0.92, 1.0, 1.08])
    ap.add_argument("--batch", type=int, default=4)
    ap.add_argument("--kappa", type=float, default=1.0)
    ap.add_argument("--insilico", default="32x15", help="in-silico NSGA-II population x generations")
    ap.add_argument("--explore", type=int, default=0, help="random picks per batch")
    ap.add_argument("--out", type=Path, default=OUT)
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    o = Options(
        args.budget,
        args.population,
        args.robust_seeds,
        tuple(int(n) for n in args.cheap_budget.split("x")),
        tuple(args.band),
        tuple(args.bank),
        args.batch,
        args.kappa,
        tuple(int(n) for n in args.insilico.split("x")),
        args.explore,
        args.damping,
    )
    if args.command == "levers":
        cmd_levers(args, o)
    elif args.command == "reach":
        cmd_reach(args, o)
    elif args.command == "summary":
        summarize(args.out)
    else:
        cmd_plot(args)
    return 0


if __name__ == "__main__":
    sys.exit(main())
