"""The optimizer: whole-curve genetics, NSGA-II through pymoo, model-assisted screening, the optimum rule.

``genetics`` (crossover and mutation kernels on curve samples), ``operators`` (thin pymoo
classes around them), ``nsga`` (survival and parent selection), ``features``, ``model``,
``frequency_fit`` and ``screening`` (which children get a CFD run), ``drive`` (limits on a
curve's peak acceleration, jerk and power), ``optimum`` (the one curve a machine gets),
``paper`` (the paper's Section IV experiment on the surrogate).
"""

from .genetics import breed, crossover, initial_population, mutate, shape_violations
from .nsga import hypervolume, non_dominated, survive
from .operators import CurveCrossover, CurveMutation, CurveProblem, SeedSampling
from .optimum import check_optimum_config, choose_optimum

__all__ = [
    "CurveCrossover",
    "CurveMutation",
    "CurveProblem",
    "SeedSampling",
    "breed",
    "check_optimum_config",
    "choose_optimum",
    "crossover",
    "hypervolume",
    "initial_population",
    "mutate",
    "non_dominated",
    "shape_violations",
    "survive",
]
