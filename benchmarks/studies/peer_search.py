"""Does the robust search beat a peer optimiser at the same budget? (on the surrogate test bed of robust_search.py)

    PYTHONPATH=workflow NUMBA_NUM_THREADS=1 .venv-peer/bin/python benchmarks/studies/peer_search.py run \
        [--truths 0.95 1.06] [--seeds 1 2 3 4 5] [--peers qNEHVI qNParEGO] [--random-init 0]
    PYTHONPATH=workflow .venv-peer/bin/python benchmarks/studies/peer_search.py table

The peers are BoTorch's multi-objective Bayesian optimisers (qNEHVI and qNParEGO, both in the log form BoTorch
recommends: qLogNEHVI, qLogNParEGO), run on ``robust_search.py``'s test bed unchanged: its truths, its budget in
runs (the modified sine's 9 runs first), its worst ratios against the modified sine, its drive limits and its
metrics.  ``.venv-peer`` is the environment of the ``peer`` extra (benchmarks/README.md).

Parametrisation: a curve is sum_k w_k S_k over the standard curves S_k, w on the simplex (w >= 0, sum 1), so
S(0) = 0, S(1) = 1 and the dwell ends hold, and every constraint of the test bed (peak |A|, |J| within the drive
limits, V >= 0, A = 0 at the ends) is linear in w.  The cubic is left out: its end accelerations of +-6 let it in
only at weights under 1.7e-7.  The peers search the other 15 weights with the equality sum w = 1 (the simplex
itself, not a box mapped onto it: no two inputs give one curve, and the standard curves are its vertices) and
the drive limits as linear inequalities at every ``STRIDE``-th sample (pruned to the irredundant ones), so that
no candidate is proposed that the test bed would refuse; the test bed's own check decides, and a candidate that
breaks it between the samples or by the optimiser's rounding is moved towards the modified sine until it keeps
it.  The GPs (one ``SingleTaskGP`` per worst ratio) learn -log(ratio): positive ratios spread by factors, and
BoTorch maximises.  Reference point: ``robust_search.HV_REF``, in log.  Each evaluation is one curve at all 9
points (9 runs, no early stopping); the initial design is the 16 standard curves (the study's start: 11 of them
break the drive limits and cost nothing) and ``--random-init`` random feasible curves (hit-and-run on the
polytope); then batches of ``--batch`` curves until the budget is spent.  The acquisition's optimiser runs with
BoTorch's usual settings cut for a shared 2-core machine (``PeerOptions``: 4 restarts from 256 raw samples, 64
quasi-MC samples, 100 SLSQP iterations): about 10 s of CPU a batch.

``run`` appends the per-seed rows to ``peer_runs.csv`` (robust_search.py's run columns, ``lever`` the peer);
``table`` writes ``robust_search.csv`` and ``robust_search.png`` into the folder above ``--out``
(benchmarks/results/): the study's levers from ``runs.csv`` and the peers, mean and std over seeds at 150, 300
and 450 runs.
"""

from __future__ import annotations

import argparse
import csv
import sys
import time
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np
import robust_search as rs
import torch
from botorch.acquisition.multi_objective.logei import qLogNoisyExpectedHypervolumeImprovement
from botorch.acquisition.multi_objective.parego import qLogNParEGO
from botorch.fit import fit_gpytorch_mll
from botorch.models import ModelListGP, SingleTaskGP
from botorch.models.transforms.outcome import Standardize
from botorch.optim.optimize import optimize_acqf, optimize_acqf_list
from botorch.sampling import SobolQMCNormalSampler
from botorch.utils.sampling import get_polytope_samples, sample_simplex
from gpytorch.mlls import SumMarginalLogLikelihood
from scipy.optimize import linprog
from sloshopt.optimize.genetics import DEFAULT_MAX_END_A, MIN_V_ROUNDING, shape_violations
from sloshopt.optimize.nsga import constraint_violation
from sloshopt.study.records import load_seeds

PEERS = ("qNEHVI", "qNParEGO")
STUDY_LEVERS = ("plain", "seeded", "gp", "seeded+gp")  # drawn beside the peers; the table has every lever
MARGIN = 1e-6  # relative tightening of the linear constraints, so the optimiser's tolerance stays inside
DTYPE = torch.float64
POOL = 8192
STRIDE = 4  # the linear constraints at every STRIDE-th sample: SLSQP's cost grows with their number


# -- the weights of the standard curves -------------------------------------------------------------------------


@dataclass(frozen=True)
class WeightSpace:
    """Curves sum_k w_k S_k of the standard curves ``basis`` (K, 4, n) under ``drive``, w on the simplex."""

    basis: np.ndarray
    drive: rs.DriveLimits

    def curves(self, W: np.ndarray) -> np.ndarray:
        """Samples (B, 4, n) of the weights W (B, K)."""
        return np.einsum("bk,kij->bij", W, self.basis)

    def feasible(self, W: np.ndarray) -> np.ndarray:
        """(B,) bool: the test bed's constraints hold (the authority; the linear rows only restate them)."""
        return constraint_violation(rs.constraints(self.curves(W), self.drive)) <= 0

    @cached_property
    def rows(self) -> tuple[np.ndarray, np.ndarray]:
        """The irredundant linear constraints (M, K) w <= (M,) over the simplex: peak |A|, |J| within the
        drive limits, V >= -MIN_V_ROUNDING, |A| <= DEFAULT_MAX_END_A at both ends, each rhs tightened by
        MARGIN."""
        if self.drive.max_AV is not None:
            raise ValueError("peak |A V| is not linear in the weights: drive.max_AV is not supported")
        V, A, J = (self.basis[:, i, ::STRIDE].T for i in (1, 2, 3))  # (n / STRIDE, K)
        ends = self.basis[:, 2, [0, -1]].T
        blocks = [(-V, MIN_V_ROUNDING), (ends, DEFAULT_MAX_END_A), (-ends, DEFAULT_MAX_END_A)]
        for M, limit in ((A, self.drive.max_abs_A), (J, self.drive.max_abs_J)):
            if limit is not None:
                blocks += [(M, limit), (-M, limit)]
        G = np.concatenate([M for M, _ in blocks])
        h = np.concatenate([np.full(len(M), b * (1 - MARGIN)) for M, b in blocks])
        return irredundant(G, h)

    def botorch_constraints(self) -> dict:
        """``optimize_acqf``'s equality (sum w = 1) and inequality constraints, as (indices, coefficients, rhs)
        of sum coefficients * w[indices] >= rhs."""
        K = len(self.basis)
        idx = torch.arange(K)
        G, h = self.rows
        return {
            "equality_constraints": [(idx, torch.ones(K, dtype=DTYPE), 1.0)],
            "inequality_constraints": [(idx, torch.tensor(-g, dtype=DTYPE), float(-b)) for g, b in zip(G, h)],
        }

    @cached_property
    def pool(self) -> torch.Tensor:
        """POOL weights (POOL, K) drawn once on the feasible polytope (hit-and-run): the raw samples from which
        the acquisition's optimiser picks its starting points (BoTorch would run a new chain each time)."""
        K = len(self.basis)
        bounds = torch.stack([torch.zeros(K, dtype=DTYPE), torch.ones(K, dtype=DTYPE)])
        return get_polytope_samples(POOL, bounds, seed=0, n_thinning=8, **self.botorch_constraints())

    def raw_samples(self, n: int, q: int, seed: int | None) -> torch.Tensor:
        """(n, q, K) weights of the pool (BoTorch's ``generator`` of initial conditions)."""
        rng = torch.Generator().manual_seed(0 if seed is None else seed)
        return self.pool[torch.randint(len(self.pool), (n * q,), generator=rng)].view(n, q, -1)

    def repair(self, W: np.ndarray, anchor: np.ndarray) -> np.ndarray:
        """W clipped to the simplex, each row that breaks a constraint moved towards the feasible ``anchor`` (K,)
        by the least fraction that keeps them (the feasible set is convex: bisection)."""
        W = np.clip(W, 0.0, None)
        W = W / W.sum(axis=1, keepdims=True)
        for b in np.flatnonzero(~self.feasible(W)):
            lo, hi = 0.0, 1.0
            for _ in range(40):
                t = 0.5 * (lo + hi)
                lo, hi = (lo, t) if self.feasible(((1 - t) * W[b] + t * anchor)[None])[0] else (t, hi)
            W[b] = (1 - hi) * W[b] + hi * anchor
        return W


def irredundant(G: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The rows of G w <= h that cut the simplex: first those some vertex breaks, then each one whose maximum
    over the simplex and the other kept rows exceeds its rhs (one LP a row)."""
    keep = np.flatnonzero(G.max(axis=1) > h)
    K = G.shape[1]
    for i in list(keep):
        others = keep[keep != i]
        res = linprog(
            -G[i],
            A_ub=np.vstack([G[others], G[i]]),
            b_ub=np.append(h[others], h[i] + 1.0),
            A_eq=np.ones((1, K)),
            b_eq=[1.0],
            bounds=(0, 1),
            method="highs",
        )
        if res.status == 0 and -res.fun <= h[i] + 1e-12:
            keep = others
    return G[keep], h[keep]


# -- one peer study ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class PeerOptions:
    budget: int = 450
    batch: int = 4
    random_init: int = 0
    num_restarts: int = 4
    raw_samples: int = 256
    mc_samples: int = 64
    damping: float = 2.0


class PeerStudy:
    """A peer on the truth: the weights it ran (W) and their -log worst ratios (Y), for the GP."""

    def __init__(self, space: WeightSpace, truth: rs.Truth, anchor: np.ndarray):
        self.space, self.truth, self.anchor = space, truth, anchor
        self.W, self.Y = np.empty((0, len(space.basis))), np.empty((0, 2))

    def evaluate(self, W: np.ndarray) -> None:
        """Run the curves of weights W on the truth; keep those it ran to a finite worst ratio."""
        X = self.space.curves(W)
        F = self.truth(X, rs.constraints(X, self.space.drive))
        ran = np.isfinite(F).all(axis=1)
        self.W = np.concatenate([self.W, W[ran]])
        self.Y = np.concatenate([self.Y, -np.log(F[ran])])

    def model(self) -> ModelListGP:
        X = torch.tensor(self.W, dtype=DTYPE)
        gps = [
            SingleTaskGP(X, torch.tensor(self.Y[:, [j]], dtype=DTYPE), outcome_transform=Standardize(1)) for j in (0, 1)
        ]
        model = ModelListGP(*gps)
        fit_gpytorch_mll(SumMarginalLogLikelihood(model.likelihood, model))
        return model


def propose(study: PeerStudy, peer: str, o: PeerOptions, seed: int) -> np.ndarray:
    """``o.batch`` weights (batch, K) from the peer's acquisition on a GP of every run so far."""
    model = study.model()
    X = torch.tensor(study.W, dtype=DTYPE)
    K = X.shape[1]
    bounds = torch.stack([torch.zeros(K, dtype=DTYPE), torch.ones(K, dtype=DTYPE)])
    sampler = SobolQMCNormalSampler(torch.Size([o.mc_samples]), seed=seed)
    common = {"num_restarts": o.num_restarts, "raw_samples": o.raw_samples, **study.space.botorch_constraints()}
    options = {"batch_limit": 4, "maxiter": 100}
    generator = {"generator": study.space.raw_samples}
    if peer == "qNEHVI":
        acq = qLogNoisyExpectedHypervolumeImprovement(
            model, ref_point=(-np.log(rs.HV_REF)).tolist(), X_baseline=X, sampler=sampler, prune_baseline=True
        )
        W, _ = optimize_acqf(acq, bounds, q=o.batch, sequential=True, options=options, **common, **generator)
    elif peer == "qNParEGO":
        weights = sample_simplex(2, o.batch, seed=seed, dtype=DTYPE)
        acqs = [
            qLogNParEGO(model, X_baseline=X, scalarization_weights=w, sampler=sampler, prune_baseline=True)
            for w in weights
        ]
        W, _ = optimize_acqf_list(acqs, bounds, options=options, ic_gen_kwargs=generator, **common)
    else:
        raise ValueError(f"--peers: got {peer!r}, allowed: {', '.join(PEERS)}")
    return study.space.repair(W.detach().numpy(), study.anchor)


def weight_space(drive: rs.DriveLimits) -> tuple[WeightSpace, np.ndarray]:
    """The weight space of the standard curves that keep the shape constraints on their own (all but the cubic,
    whose end accelerations of +-6 would let it in only at weights under 1.7e-7: a sliver of the simplex that
    stalls hit-and-run sampling), and the modified sine's weights (K,)."""
    names, standard = load_seeds([], rs.N_POINTS)
    alone = (shape_violations(standard, DEFAULT_MAX_END_A) <= 0).all(axis=1)
    names = [n for n, ok in zip(names, alone) if ok]
    return WeightSpace(standard[alone], drive), np.eye(len(names))[names.index(rs.MS)]


def run_peer(peer: str, frequency: float, seed: int, o: PeerOptions, space: WeightSpace, ms: np.ndarray) -> rs.Truth:
    """One peer study on the truth of pendulum frequency x ``frequency`` (``search``)."""
    torch.manual_seed(seed)
    truth = rs.Truth(rs.Pendulums.envelope(frequency, o.damping), space.curves(ms[None])[0], o.budget)
    search(PeerStudy(space, truth, ms), peer, o, seed)
    return truth


def search(study: PeerStudy, peer: str, o: PeerOptions, seed: int) -> None:
    """The peer's search on ``study.truth``: the standard curves (vertices of the weight space, ``study.anchor``
    the modified sine's weights) and ``o.random_init`` random feasible curves, then batches until fewer runs are
    left than a curve needs."""
    truth = study.truth
    study.evaluate(np.eye(len(study.anchor)))
    if o.random_init:
        study.evaluate(random_feasible(study.space, o.random_init, seed, study.anchor))
    k, idle = 0, 0
    while truth.left >= len(truth.pendulums) and idle < 3:
        before, t0 = truth.runs, time.perf_counter()
        study.evaluate(propose(study, peer, o, seed=1000 * seed + k))
        print(f"  {peer} batch {k}: {truth.runs} runs ({time.perf_counter() - t0:.1f} s)", flush=True)
        idle = idle + 1 if truth.runs == before else 0  # a batch of known curves runs nothing
        k += 1


def random_feasible(space: WeightSpace, count: int, seed: int, anchor: np.ndarray) -> np.ndarray:
    """``count`` weights (count, K) drawn uniformly on the feasible polytope (hit-and-run), repaired towards
    ``anchor``."""
    K = len(space.basis)
    bounds = torch.stack([torch.zeros(K, dtype=DTYPE), torch.ones(K, dtype=DTYPE)])
    W = get_polytope_samples(count, bounds, seed=seed, **space.botorch_constraints())
    return space.repair(W.numpy(), anchor)


# -- the commands -----------------------------------------------------------------------------------------------


def label(peer: str, o: PeerOptions) -> str:
    return peer + (f"+rand{o.random_init}" if o.random_init else "")


def cmd_run(args, o: PeerOptions) -> None:
    space, ms = weight_space(rs.drive_limits(args.factor))
    for freq in args.truths:
        for peer in args.peers:
            for seed in args.seeds:
                t0 = time.perf_counter()
                truth = run_peer(peer, freq, seed, o, space, ms)
                wall = time.perf_counter() - t0
                rows = [
                    {"truth_frequency": freq, "lever": label(peer, o), "seed": seed, "runs": r}
                    | rs.metrics(truth, r)
                    | {"saved_runs": 0, "wall_s": round(wall, 1)}
                    for r in range(50, o.budget + 1, 25)
                ]
                rows = [{k: rs.fmt(v) for k, v in row.items()} for row in rows]
                rs.write_rows(args.out / "peer_runs.csv", rs.RUN_COLUMNS, rows, True)
                last = rows[-1]
                print(
                    f"truth x{freq} {label(peer, o):14s} seed {seed}: {last['curves']} curves, r1 {last['r1']} "
                    f"r2 {last['r2']} ach {last['achievement']} hv {last['hv']} met {last['met']} ({wall:.1f} s)",
                    flush=True,
                )


def read_rows(*paths: Path) -> list[dict]:
    rows = []
    for path in paths:
        with path.open() as fh:
            rows += list(csv.DictReader(fh))
    return rows


def cmd_table(args) -> None:
    rows = read_rows(args.out / "runs.csv", args.out / "peer_runs.csv")
    columns, table = rs.summary_table(rows, (150, 300, 450), key="method")
    rs.write_rows(args.out.parent / "robust_search.csv", columns, table, False)
    plot(rows, args.out.parent / "robust_search.png")


def plot(rows: list[dict], path: Path) -> None:
    """Hypervolume and the best curve's worst ratios r1, r2 against runs: the study's levers and the peers."""
    from sloshopt.figures.style import figure, save

    freqs = list(dict.fromkeys(r["truth_frequency"] for r in rows))
    peers = [m for m in dict.fromkeys(r["lever"] for r in rows) if m.split("+")[0] in PEERS]
    panels = (("hv", f"hypervolume, ref ({rs.HV_REF[0]:g}, {rs.HV_REF[1]:g})", None), ("r1", "r1 (H1 ratio)", 0))
    panels += (("r2", "r2 (H2 ratio)", 1),)
    fig = figure(4.2 * len(freqs), 9.0)
    axes = fig.subplots(len(panels), len(freqs), squeeze=False, sharex=True)
    for c, freq in enumerate(freqs):
        for i, method in enumerate(STUDY_LEVERS + tuple(peers)):
            sel = [r for r in rows if r["truth_frequency"] == freq and r["lever"] == method]
            if not sel:
                continue
            runs = sorted({int(r["runs"]) for r in sel})
            style = {"color": f"C{i}", "ls": "--" if method in peers else "-", "lw": 1.2}
            for ax, (key, _, _) in zip(axes[:, c], panels):
                v = np.array([[float(r[key]) for r in sel if int(r["runs"]) == n] for n in runs])
                m, s = v.mean(axis=1), v.std(axis=1)
                ax.plot(runs, m, label=method, **style)
                ax.fill_between(runs, m - s, m + s, color=style["color"], alpha=0.12)
        for ax, (_, ylabel, target) in zip(axes[:, c], panels):
            if target is not None:
                ax.axhline(rs.TARGET[target], color="k", lw=0.8, ls=":")
            ax.set_ylabel(ylabel, fontsize=7)
        axes[0, c].set_title(f"truth: pendulum frequency x {freq}, c/m x 2", fontsize=8)
        axes[-1, c].set_xlabel("truth runs (curve × point)")
    axes[0, 0].legend(fontsize=6)
    fig.suptitle(
        "Robust search (solid) against BoTorch (dashed) on the surrogate: mean ± std over seeds; "
        "r1, r2 of the curve nearest the target (dotted)",
        fontsize=8,
    )
    save(fig, path)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("command", choices=["run", "table"])
    ap.add_argument("--truths", type=float, nargs="+", default=[0.95, 1.06], help="truth frequency factors")
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4, 5])
    ap.add_argument("--peers", nargs="+", default=list(PEERS), choices=PEERS)
    ap.add_argument("--factor", type=float, default=1.25, help="drive reserve, as robust_search.py's")
    ap.add_argument("--damping", type=float, default=2.0, help="truth c/m factor")
    ap.add_argument("--budget", type=int, default=450)
    ap.add_argument("--batch", type=int, default=4)
    ap.add_argument("--random-init", type=int, default=0, help="random feasible curves after the standard ones")
    ap.add_argument("--num-restarts", type=int, default=4)
    ap.add_argument("--raw-samples", type=int, default=256)
    ap.add_argument("--out", type=Path, default=rs.OUT)
    args = ap.parse_args(argv)
    torch.set_num_threads(1)
    args.out.mkdir(parents=True, exist_ok=True)
    o = PeerOptions(
        budget=args.budget,
        batch=args.batch,
        random_init=args.random_init,
        num_restarts=args.num_restarts,
        raw_samples=args.raw_samples,
        damping=args.damping,
    )
    if args.command == "run":
        cmd_run(args, o)
    else:
        cmd_table(args)
    return 0


if __name__ == "__main__":
    sys.exit(main())
