"""The paper's Section IV experiment: the curve GA against a real-coded universal-cam GA.

Both algorithms minimise max |phi| over [0, t_c] of the dual pendulum (eq 16)
with the parameters of Table III, from the same random universal-cam initial
population in each run:

proposed
    individuals are whole curves; crossover eqs 11-12, mutation eq 13 mixing
    in a random member of the run's initial population.
existing
    individuals are breakpoint vectors T1..T6; crossover eq 17 and mutation
    eq 18 with diagonal random matrices.  A child vector is repaired by
    clipping to [0, 1] and sorting (eq 5); one left without a positive or a
    negative part (T3 = 0 or T4 = 1) is infeasible.

Each generation keeps the elites and fills the rest with children of parents
chosen by tournaments.  Runs are vectorised in chunks of ``CHUNK`` runs; the
chunk's seed is (seed, chunk index), so results do not depend on the
machine.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..curves.curve import grid
from ..curves.universal import universal_samples_batch
from ..physics.motion import MotionParams
from ..physics.pendulum import PendulumParams, simulate
from .genetics import crossover, mutate

__all__ = ["Section4Settings", "PAPER_RESULTS", "run_section4", "summarize"]

CHUNK = 50

PAPER_RESULTS = {"proposed": (0.0620, 0.0921, 0.1356), "existing": (0.0983, 0.1125, 0.1683)}
"""min / mean / max of the 1000 best values printed in Section IV (rad)."""


@dataclass(frozen=True)
class Section4Settings:
    """Table III, plus the grid of the curves and the surrogate reading."""

    generations: int = 20  # evaluated generations, the initial one included
    population: int = 20
    elites: int = 10
    tournament: int = 2
    sigma_c: float = 1.0
    sigma_m: float = 0.1
    n_points: int = 513  # H within 2e-7 rad of a 4001-point grid
    monotone: bool = False  # also require min V >= 0 of proposed children (eq 24; not in Section IV)

    def __post_init__(self):
        if not 0 < self.elites < self.population:
            raise ValueError(f"elites must be in 1..population-1, got {self.elites}")
        if self.tournament < 1 or self.generations < 1:
            raise ValueError("tournament and generations must be >= 1")


def _objective(samples: np.ndarray, motion: MotionParams, pendulum: PendulumParams) -> np.ndarray:
    """max |phi| over [0, t_c] for curves (..., 4, n); NaN runs count as +inf."""
    shape = samples.shape[:-2]
    H1 = simulate(samples.reshape(-1, *samples.shape[-2:]), motion, pendulum, 0.0).H[:, 0]
    return np.where(np.isfinite(H1), H1, np.inf).reshape(shape)


def _universal(vectors: np.ndarray, n_points: int) -> tuple[np.ndarray, np.ndarray]:
    """Samples (..., 4, n) of breakpoint vectors (..., 6) and a validity mask (...)."""
    shape = vectors.shape[:-1]
    flat = vectors.reshape(-1, 6)
    valid = (flat[:, 2] > 0) & (flat[:, 3] < 1)
    safe = np.where(valid[:, None], flat, [0.25, 0.25, 0.5, 0.5, 0.75, 0.75])
    samples, _ = universal_samples_batch(safe, grid(n_points))
    return samples.reshape(*shape, 4, n_points), valid.reshape(shape)


def _tournament(rng, fitness: np.ndarray, n_children: int, size: int) -> np.ndarray:
    """Parent indices (R, n_children, 2): each the fittest of ``size`` random entrants."""
    R, P = fitness.shape
    entrants = rng.integers(0, P, (R, n_children, 2, size))
    scores = fitness[np.arange(R)[:, None, None, None], entrants]
    return np.take_along_axis(entrants, scores.argmin(axis=-1)[..., None], axis=-1)[..., 0]


def _pick(arr: np.ndarray, idx: np.ndarray) -> np.ndarray:
    """arr[r, idx[r, ...]] for per-run index arrays idx (R, ...)."""
    R = arr.shape[0]
    return arr[np.arange(R).reshape((R,) + (1,) * (idx.ndim - 1)), idx]


def _chunk(rng, runs: int, s: Section4Settings, motion, pendulum) -> tuple[np.ndarray, np.ndarray]:
    P, E, n_child = s.population, s.elites, s.population - s.elites
    T0 = np.sort(rng.uniform(0.0, 1.0, (runs, P, 6)), axis=-1)
    S0, _ = _universal(T0, s.n_points)
    f0 = _objective(S0, motion, pendulum)
    T, fT = T0, f0.copy()
    C, fC = S0, f0.copy()
    for _ in range(s.generations - 1):
        # existing: breakpoint vectors (eqs 17-18), repaired by clip and sort
        par = _tournament(rng, fT, n_child, s.tournament)
        Rc = rng.normal(0.5, s.sigma_c, (runs, n_child, 6))
        Rm = rng.normal(0.0, s.sigma_m, (runs, n_child, 6))
        Ti = _pick(T0, rng.integers(0, P, (runs, n_child)))
        child = Rc * _pick(T, par[..., 0]) + (1 - Rc) * _pick(T, par[..., 1])
        child = np.sort(np.clip(Rm * Ti + (1 - Rm) * child, 0.0, 1.0), axis=-1)
        samples, valid = _universal(child, s.n_points)
        f_child = np.where(valid, _objective(samples, motion, pendulum), np.inf)
        keep = np.argsort(fT, axis=1)[:, :E]
        T = np.concatenate([_pick(T, keep), child], axis=1)
        fT = np.concatenate([_pick(fT, keep), f_child], axis=1)

        # proposed: whole curves (eqs 11-13)
        par = _tournament(rng, fC, n_child, s.tournament)
        rc1, rc2 = rng.normal(0.5, s.sigma_c, (2, runs, n_child))
        rm = rng.normal(0.0, s.sigma_m, (runs, n_child))
        Si = _pick(S0, rng.integers(0, P, (runs, n_child)))
        child = mutate(crossover(_pick(C, par[..., 0]), _pick(C, par[..., 1]), rc1, rc2), Si, rm)
        f_child = _objective(child, motion, pendulum)
        if s.monotone:
            f_child = np.where(child[..., 1, :].min(axis=-1) >= 0, f_child, np.inf)
        keep = np.argsort(fC, axis=1)[:, :E]
        C = np.concatenate([_pick(C, keep), child], axis=1)
        fC = np.concatenate([_pick(fC, keep), f_child], axis=1)
    return fC.min(axis=1), fT.min(axis=1)


def run_section4(
    runs: int,
    seed: int,
    settings: Section4Settings = Section4Settings(),
    motion: MotionParams = MotionParams(),
    pendulum: PendulumParams = PendulumParams(reading="paper"),
    progress=None,
) -> dict[str, np.ndarray]:
    """Best objective value (rad) of each run, for both algorithms: {'proposed': (runs,), 'existing': (runs,)}."""
    best = {"proposed": [], "existing": []}
    for k, start in enumerate(range(0, runs, CHUNK)):
        n = min(CHUNK, runs - start)
        proposed, existing = _chunk(np.random.default_rng([seed, k]), n, settings, motion, pendulum)
        best["proposed"].append(proposed)
        best["existing"].append(existing)
        if progress:
            progress(start + n, runs)
    return {key: np.concatenate(v) for key, v in best.items()}


def summarize(best: dict[str, np.ndarray]) -> dict[str, tuple[float, float, float]]:
    """min / mean / max of the best values of each algorithm."""
    return {k: (float(v.min()), float(v.mean()), float(v.max())) for k, v in best.items()}
