"""Seed curves for a CFD study from a cheap surrogate study run first.

A CFD study's generation 0 holds the 16 standard curves.  None of them is
close to the front, and the loop's budget is too small to walk far from them.
A surrogate study costs seconds: NSGA-II (pymoo, with the paper's operators of
``optimize.operators``) on the dual pendulum retuned to the bottle's first sloshing mode
along the motion (l = g / omega_1^2, omega_1^2 = g k tanh(k depth) with k of
``BottleGeometry.mode_wavenumber``: 1.8412 / R of an axisymmetric bottle, the section's
own mode of a surface bottle; the study's c/m).  ``count`` curves spread along its Pareto front
join the standard curves as seeds, so the CFD loop starts from the surrogate's
answer and corrects it.  The paper's own pendulum length (8.2 mm) is not used
here: its mode (5.5 Hz) is not the bottle's (4.2 Hz for the default bottle).

Under an operating envelope the surrogate study is robust too: its objectives are the worst
case over the envelope's points, each at its index time with the pendulum tuned to that
point's bottle and fill (``envelope.WorstCaseEvaluator``), so the seeds start the CFD loop
near the robust front, not the design point's.
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import numpy as np
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.optimize import minimize

from ..curves.curve import Curve, write_curve_csv
from ..curves.standard import standard_curve
from ..evaluators.surrogate import SurrogateEvaluator
from ..optimize.drive import DriveLimits
from ..optimize.operators import CurveCrossover, CurveMutation, CurveProblem, SeedSampling, to_samples
from ..physics.modal import mode_omega
from ..physics.motion import MotionParams
from ..physics.pendulum import PendulumParams
from .confirm import spread_along_front
from .envelope import OperatingPoint, WorstCaseEvaluator
from .records import load_seeds, save_npz, write_csv, write_log
from .speedup import shifted_motion

__all__ = ["SurrogateSeeding", "tuned_pendulum", "surrogate_front", "seeds_step"]


def tuned_pendulum(wavenumber: float, depth: float, pendulum: PendulumParams) -> PendulumParams:
    """``pendulum`` with its length set to g / omega_1^2 of the liquid's first mode (``wavenumber`` k in 1/m,
    e.g. ``BottleGeometry.mode_wavenumber``; ``depth`` in m): l = 1 / (k tanh(k depth))."""
    omega1 = float(mode_omega(wavenumber, depth, pendulum.g))
    return PendulumParams(
        l=pendulum.g / omega1**2, g=pendulum.g, c_m=pendulum.c_m, reading=pendulum.reading, step=pendulum.step
    )


class SurrogateSeeding(NamedTuple):
    """What the surrogate study reads: how many seeds it gives, its size, operators, machine and pendulum
    (a ``NamedTuple``: a rule's ``params`` that Snakemake compares between runs by its repr)."""

    count: int
    generations: int
    population: int
    seed: int
    sigma_c: float
    sigma_m: float
    motion: MotionParams
    pendulum: PendulumParams  # already tuned to the bottle (``tuned_pendulum``)
    t_r: float
    drive: DriveLimits = DriveLimits()  # the CFD study's: its front is sought within them
    points: tuple = ()  # under an envelope: (OperatingPoint, its tuned PendulumParams) pairs; empty: the design point
    reference: str | None = None  # under ``aggregate: worst_ratio``: the standard curve the objectives are ratios to

    def as_dict(self) -> dict:
        """Plain data (a rule's ``params``); ``from_dict`` gives the settings back."""
        return {
            **{
                k: getattr(self, k) for k in ("count", "generations", "population", "seed", "sigma_c", "sigma_m", "t_r")
            },
            "motion": self.motion.as_dict(),
            "pendulum": self.pendulum.as_dict(),
            "drive": self.drive.as_dict(),
            "points": [[p.as_dict(), pendulum.as_dict()] for p, pendulum in self.points],
            "reference": self.reference,
        }

    @classmethod
    def from_dict(cls, data: dict) -> SurrogateSeeding:
        return cls(
            **{k: data[k] for k in ("count", "generations", "population", "seed", "sigma_c", "sigma_m", "t_r")},
            motion=MotionParams(**data["motion"]),
            pendulum=PendulumParams(**data["pendulum"]),
            drive=DriveLimits.from_dict(data["drive"]),
            points=tuple((OperatingPoint(**p), PendulumParams(**q)) for p, q in data["points"]),
            reference=data.get("reference"),
        )

    def evaluator(self, n_points: int):
        """The surrogate study's evaluator of curves of ``n_points`` samples: at the design point, or the worst
        case over ``points`` (the worst ratio to the ``reference`` curve run on the same pendulums, when given)."""
        if not self.points:
            return SurrogateEvaluator(self.motion, self.pendulum, self.t_r)
        evaluators = []
        for point, pendulum in self.points:
            motion, t_r = shifted_motion(self.motion, self.t_r, point.t_f_scale * self.motion.t_f)
            evaluators.append(SurrogateEvaluator(motion, pendulum, t_r))
        points = [p for p, _ in self.points]
        reference = None
        if self.reference is not None:
            curve = standard_curve(self.reference, n_points)
            reference = {p.label: (r.H1, r.H2) for p, r in zip(points, (e.evaluate([curve])[0] for e in evaluators))}
        return WorstCaseEvaluator(points, evaluators, reference)


def surrogate_front(s: SurrogateSeeding, seeds: np.ndarray):
    """Run the surrogate study from ``seeds`` (K, 4, n).

    Returns (samples (m, 4, n), F (m, 2) in rad, G (m, 4), rank (m,)) of its final population (F the worst
    case over ``s.points`` under an envelope, in ratios to ``s.reference`` when given); the drive limits
    ``s.drive`` are constraints of the surrogate study too, so its feasible front keeps them.
    """
    problem = CurveProblem(s.evaluator(seeds.shape[-1]), seeds.shape[-1], s.drive)
    algorithm = NSGA2(
        pop_size=s.population,
        sampling=SeedSampling(seeds, s.sigma_c, s.sigma_m),
        crossover=CurveCrossover(s.sigma_c),
        mutation=CurveMutation(seeds, s.sigma_m),
        eliminate_duplicates=False,
    )
    res = minimize(problem, algorithm, ("n_gen", s.generations), seed=s.seed, verbose=False)
    pop = res.pop
    return to_samples(pop.get("X")), pop.get("F"), pop.get("G"), pop.get("rank").astype(int)


def seeds_step(s: SurrogateSeeding, extra_seeds, n_points: int, out_npz, out_csv, out_curves, log=None) -> None:
    """surrogate_seeds.npz (names, samples, F): ``count`` curves spread along the front of a surrogate
    study seeded like the CFD study (standard curves and ``extra_seeds`` on ``n_points`` samples);
    out_csv lists them with their pendulum H1, H2 (rad; ratios to ``s.reference`` when given); one curve CSV each
    in ``out_curves``."""
    _, seeds = load_seeds(extra_seeds, n_points)
    samples, F, G, rank = surrogate_front(s, seeds)
    unit = "ratio" if s.reference else "rad"
    rows = spread_along_front(F, G, rank, s.count)
    names = [f"surrogate-{k + 1}" for k in range(len(rows))]
    for out in (out_npz, out_csv):
        Path(out).parent.mkdir(parents=True, exist_ok=True)
    save_npz(out_npz, names=np.array(names), samples=samples[rows], F=F[rows])
    write_csv(
        out_csv,
        ["name", f"pendulum_H1_{unit}", f"pendulum_H2_{unit}"],
        ([n, repr(float(f[0])), repr(float(f[1]))] for n, f in zip(names, F[rows])),
    )
    Path(out_curves).mkdir(parents=True, exist_ok=True)
    for name, x in zip(names, samples[rows]):
        write_curve_csv(Curve(x, name), Path(out_curves) / f"{name}.csv")
    where = (
        f", worst {'ratio to the ' + s.reference if s.reference else 'case'} over {len(s.points)} points (pendulum l = "
        + ", ".join(f"{1e3 * pend.l:.2f}" for _, pend in s.points)
        + " mm)"
        if s.points
        else ""
    )
    hz = np.sqrt(s.pendulum.g / s.pendulum.l) / (2 * np.pi)
    write_log(
        log,
        f"surrogate study: {s.generations} x {s.population}, pendulum l = {1e3 * s.pendulum.l:.2f} mm "
        f"(the bottle's first mode along the motion, {hz:.2f} Hz), "
        f"c/m = {s.pendulum.c_m:g} 1/s{where}; {len(rows)} seeds from its front: "
        + ", ".join(f"{n} (H1 {f[0]:.4f}, H2 {f[1]:.4f} {unit})" for n, f in zip(names, F[rows])),
    )
