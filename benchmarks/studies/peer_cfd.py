"""Does the robust search beat a peer optimiser in CFD? (BoTorch's qNEHVI on config/robust.yaml's problem, interFoam)

    PYTHONPATH=workflow NUMBA_NUM_THREADS=1 .venv-peer/bin/python benchmarks/studies/peer_cfd.py run \
        [--config config/robust.yaml] [--peer qNEHVI] [--seed 1] [--budget 450] [--workers 2] [--work DIR]
    PYTHONPATH=workflow .venv-peer/bin/python benchmarks/studies/peer_cfd.py table

The problem is the committed robust study's (config/robust.yaml over config/config.yaml): its 9 operating
points on its loop mesh, its worst ratios against the modified sine at each point, its drive limits held at the
fastest point.  The peer is ``peer_search.py``'s, unchanged (a curve is a weighted sum of the standard curves,
one GP per -log worst ratio, the acquisition's optimiser confined to the drive limits); only its truth is
interFoam here instead of the tuned pendulums: the modified sine at the 9 points first, then each curve at
all 9 points (no early stopping), ``--workers`` runs at a time, one core each.  Every run goes to the
config's store of results (docs/cfd.md), so a stopped ``run`` started again takes from the store every run it
had done instead of running it again.

``run`` rewrites ``robust_search/peer_cfd_curves.csv`` after every batch: each curve it ran, in order, with the
run count when it was done, its worst ratios, its levels at every point (mm) and its weights.  ``table`` writes
``robust_search_cfd.csv`` and ``.png``: at each generation's run count of the committed robust study, the
study's least worst ratios (``envelope/history.csv``) beside the peer's (``robust_search.metrics`` of its
curves), and at the study's last count the best-achievement curve and the hypervolume of both (the study's
from its front, ``envelope/pareto.csv``); the modified sine's 9 runs count in both.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/common.py
import numpy as np
import peer_search as ps
import robust_search as rs
import torch
from common import RESULTS, ROOT, study_settings  # noqa: E402
from sloshopt.curves.curve import Curve
from sloshopt.evaluators.base import MEASURED
from sloshopt.optimize.nsga import hypervolume
from sloshopt.study.records import load_seeds

STUDY = RESULTS / "envelope"
CURVE_COLUMNS = ["curve", "runs_at", "worst_H1_ratio", "worst_H2_ratio", "H1_mm", "H2_mm", "weights"]


class FoamPoints:
    """The operating points of ``settings`` (``StudySettings``) run in interFoam, in the shape of
    ``robust_search.Pendulums`` (``items``, ``H``) so that ``robust_search.Truth`` counts and keeps the runs: one
    case per curve and point under ``work``, ``workers`` at a time."""

    def __init__(self, settings, work: Path, workers: int):
        evaluation = settings.evaluation()
        evaluation = evaluation._replace(cfd=replace(evaluation.cfd, work_dir=str(work)))
        self.points = evaluation.envelope
        self.items = tuple((p.label, p.t_f_scale, p.rest_level) for p in self.points)
        self.evaluators = [evaluation.at_point(p).new_evaluator() for p in self.points]
        self.work, self.workers = work, workers
        self.curves = self.ran = self.stored = 0
        self.t0 = time.perf_counter()

    def __len__(self) -> int:
        return len(self.items)

    def H(self, samples: np.ndarray, which=None) -> np.ndarray:
        """(H1, H2) m of curves ``samples`` (B, 4, n) at the points ``which`` (default all): (B, P, 2); +inf
        where a run gave no level (failed, diverged, timed out)."""
        which = list(range(len(self.items)) if which is None else which)
        first, self.curves = self.curves, self.curves + len(samples)
        out = np.full((len(samples), len(which), 2), np.inf)

        def run(job):
            b, k = job
            curve = Curve(samples[b], f"c{first + b:03d}")
            return self.evaluators[which[k]].evaluate_one(
                curve, case_dir=self.work / curve.name / self.items[which[k]][0]
            )

        jobs = [(b, k) for b in range(len(samples)) for k in range(len(which))]
        with ThreadPoolExecutor(self.workers) as pool:
            for (b, k), r in zip(jobs, pool.map(run, jobs)):
                if r.status in MEASURED:
                    out[b, k] = (r.H1, r.H2)
                self.ran += 1
                self.stored += r.info.stored is not None
                print(
                    f"  run {self.ran} (stored {self.stored}): c{first + b:03d} {self.items[which[k]][0]} "
                    f"{r.status} H1 {1e3 * r.H1:.2f} mm H2 {1e3 * r.H2:.2f} mm, "
                    f"{time.perf_counter() - self.t0:.0f} s",
                    flush=True,
                )
        return out


class LoggedStudy(ps.PeerStudy):
    """``peer_search.PeerStudy`` that rewrites ``path`` (``CURVE_COLUMNS``) after every batch: each curve the
    truth ran, in the order it ran them, with its weights and its levels at every point."""

    def __init__(self, space: ps.WeightSpace, truth: rs.Truth, anchor: np.ndarray, path: Path):
        super().__init__(space, truth, anchor)
        self.path, self.weights = path, {}
        names, standard = load_seeds([], rs.N_POINTS)
        self.names = {x.tobytes(): n for n, x in zip(names, standard)}

    def evaluate(self, W: np.ndarray) -> None:
        for w, x in zip(W, self.space.curves(W)):
            self.weights.setdefault(x.tobytes(), " ".join(f"{v:.6f}" for v in w))
        super().evaluate(W)
        self.write()

    def write(self) -> None:
        t = self.truth
        F = t.F()
        rows = [
            {
                "curve": self.names.get(x.tobytes(), f"c{i:03d}"),
                "runs_at": at,
                "worst_H1_ratio": rs.fmt(float(F[i, 0])),
                "worst_H2_ratio": rs.fmt(float(F[i, 1])),
                "H1_mm": " ".join(f"{1e3 * v:.3f}" for v in H[:, 0]),
                "H2_mm": " ".join(f"{1e3 * v:.3f}" for v in H[:, 1]),
                "weights": self.weights.get(x.tobytes(), ""),
            }
            for i, (x, at, H) in enumerate(zip(t.X, t.runs_at, t.Hp))
        ]
        rs.write_rows(self.path, CURVE_COLUMNS, rows, False)


def cmd_run(args, o: ps.PeerOptions) -> None:
    settings = study_settings(args.config)
    space, ms = ps.weight_space(rs.drive_limits(1.25))
    if space.drive != settings.drive:
        raise SystemExit(f"{args.config}: drive limits {settings.drive} are not the test bed's {space.drive}")
    points = FoamPoints(settings, args.work, args.workers)
    mesh = settings.evaluation().cfd.mesh_preset.name
    print(
        f"{args.peer} seed {args.seed} in CFD ({mesh} mesh, {len(points)} points), budget {o.budget} runs", flush=True
    )
    torch.manual_seed(args.seed)
    truth = rs.Truth(points, space.curves(ms[None])[0], o.budget)
    ps.search(LoggedStudy(space, truth, ms, args.out / "peer_cfd_curves.csv"), args.peer, o, args.seed)
    last = rs.metrics(truth, truth.runs)
    print(
        f"done: {last['curves']} curves in {truth.runs} runs ({points.stored} stored), r1 {last['r1']:.3f} "
        f"r2 {last['r2']:.3f} hv {last['hv']:.4f}, {time.perf_counter() - points.t0:.0f} s",
        flush=True,
    )


TABLE_COLUMNS = ["search", "runs", "min_r1", "min_r2", "achievement", "r1", "r2", "hv", "met"]


def peer_rows(path: Path, peer: str, counts) -> list[dict]:
    """``robust_search.metrics`` of the peer's curves (``peer_cfd_curves.csv``) at each run count of ``counts``
    it reached and at its last run."""
    curves = ps.read_rows(path)
    F = np.array([[float(c["worst_H1_ratio"]), float(c["worst_H2_ratio"])] for c in curves])
    log = SimpleNamespace(runs_at=[int(c["runs_at"]) for c in curves], full=[True] * len(curves), F=lambda: F)
    last = log.runs_at[-1]
    return [{"search": peer, "runs": n} | rs.metrics(log, n) for n in [n for n in counts if n < last] + [last]]


def study_rows(reference_runs: int) -> list[dict]:
    """The committed robust study: the least worst ratios after each generation (``history.csv``, its loop's
    CFD runs plus the reference's ``reference_runs``) and, at the end, the achievement, ratios and hypervolume of
    its front (``pareto.csv``)."""
    history = ps.read_rows(STUDY / "history.csv")
    rows = [
        {"search": "study", "runs": int(h["cfd_runs"]) + reference_runs}
        | {"min_r1": float(h["best_H1"]), "min_r2": float(h["best_H2"])}
        for h in history
    ]
    front = np.array([[float(r["H1"]), float(r["H2"])] for r in ps.read_rows(STUDY / "pareto.csv")])
    ach = (front / rs.TARGET).max(axis=1)
    b = int(np.argmin(ach))
    rows[-1] |= {
        "achievement": ach[b],
        "r1": front[b, 0],
        "r2": front[b, 1],
        "hv": hypervolume(front, np.isfinite(front).all(axis=1), rs.HV_REF),
        "met": bool(ach[b] <= 1.0),
    }
    return rows


def cmd_table(args) -> None:
    wall = json.loads((STUDY / "study_wall.json").read_text())
    study = study_rows(wall["reference_cfd_runs"])
    peer = peer_rows(args.out / "peer_cfd_curves.csv", args.peer, [r["runs"] for r in study])
    rows = [{k: rs.fmt(r.get(k, "")) for k in TABLE_COLUMNS} for r in study + peer]
    rs.write_rows(args.out.parent / "robust_search_cfd.csv", TABLE_COLUMNS, rows, False)
    plot(study, peer, args.out.parent / "robust_search_cfd.png")


def plot(study: list[dict], peer: list[dict], path: Path) -> None:
    """The least worst ratios against CFD runs, the study's and the peer's, the target dotted."""
    from sloshopt.figures.style import figure, save

    fig = figure(8.0, 3.4)
    axes = fig.subplots(1, 2)
    for ax, key, target, label in zip(axes, ("min_r1", "min_r2"), rs.TARGET, ("H1", "H2")):
        for rows, name, style in (
            (study, "robust study (NSGA-II, screened)", "-o"),
            (peer, peer[0]["search"] if peer else "peer", "--s"),
        ):
            ax.plot([r["runs"] for r in rows], [r[key] for r in rows], style, ms=3, lw=1.2, label=name)
        ax.axhline(target, color="k", lw=0.8, ls=":")
        ax.set_xlabel("interFoam runs (curve × point, smoke)")
        ax.set_ylabel(f"least worst {label} ratio to the modified sine")
    axes[0].legend(fontsize=7)
    fig.suptitle("Robust search against BoTorch in CFD, default bottle, 9 points (target dotted)", fontsize=8)
    save(fig, path)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("command", choices=["run", "table"])
    ap.add_argument("--config", type=Path, default=ROOT / "config" / "robust.yaml")
    ap.add_argument("--peer", default="qNEHVI", choices=ps.PEERS)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--budget", type=int, default=450, help="CFD runs, the modified sine's 9 included")
    ap.add_argument("--workers", type=int, default=2, help="interFoam runs at a time")
    ap.add_argument("--work", type=Path, default=Path("results/peer-cfd"), help="the runs' case directories")
    ap.add_argument("--out", type=Path, default=rs.OUT)
    args = ap.parse_args(argv)
    torch.set_num_threads(1)
    args.out.mkdir(parents=True, exist_ok=True)
    if args.command == "run":
        cmd_run(args, ps.PeerOptions(budget=args.budget))
    else:
        cmd_table(args)
    return 0


if __name__ == "__main__":
    sys.exit(main())
