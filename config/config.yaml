# The default study: CFD in the loop on a budget.  A surrogate study (seconds: the
# dual pendulum retuned to the bottle's first sloshing mode) runs first and 4 curves
# spread along its front join the 16 standard curves in generation 0.  Each later
# generation breeds a pool of 128 children with the paper's operators; a model fitted
# to the study's own CFD results picks 16 of them for interFoam (the `smoke` mesh);
# the final Pareto set, the modified sine and the best standard curve are confirmed on the
# `study` mesh and the optimum is chosen from the confirmed values.  CFD budget, known
# before it starts:
#   20 seeds + 8 generations x 16 = 148 runs in the loop (smoke, ~15 s of CPU each; with
#   early stopping, a run that can no longer reach the front stops: 56 of them did)
#   + 6 Pareto curves + the modified sine + the best standard curve = 8 confirmation curves
#   (study mesh), each at the mesh's step and at half of it (16 runs, for the zero-step
#   values and their band),
# then the report's speed-up (speedup: the shortest index time at which the optimum
# sloshes no more than the modified sine; about 14 smoke runs) and 2 more study-mesh runs
# of the optimum and the modified sine for its pictures of the liquid (render: true).
# interFoam takes about 68 CPU minutes in all (measured with 7 confirmation curves; the
# eighth adds 2 study-mesh runs): 40-50 min on 2 cores alone.
# The paper's plain study (50 x 36 = 1800 runs of the study mesh, about a day):
#   snakemake --cores 2 --config mode=plain generations=50 population=36 'cfd={mesh: study}' 'confirm={mesh: none}' 'surrogate_seeds={count: 0}'
# The one-minute first try on the surrogate:
#   snakemake --cores 2 --config evaluator=surrogate generations=5 population=12 study=first
# Every field, its unit and allowed range: workflow/schemas/config.schema.yaml.
study: cfd-screened
evaluator: cfd
mode: auto  # screened for the CFD evaluator, plain (the paper's study) for the surrogate
generations: 9
population: 20
surrogate_seeds:
  count: 4
  generations: 50
  population: 36
screening:
  evaluations: 16
  pool: 128
  explore: 0.125
  kappa: 1.0
  min_results: 8
confirm:
  mesh: study
  count: 6
# what the wheel's drive can follow (docs/study.md, "Drive limits"): a drive sized for the
# modified sine with a 25 % torque reserve, and jerk at most 10 x the modified sine's
# (peak |A| 1.25 x 5.528, peak |J| 10 x 69.47, in the curve's dimensionless units);
# a curve over a limit is bred again and never run in interFoam
drive:
  max_abs_A: 6.91
  max_abs_J: 694.7
# the optimum: the least (confirmed) H2 among the curves whose H1 is at most the best
# standard curve's (the one of least H2 on smoke among the standard curves with H1 no
# higher than the modified sine's, confirmed beside it), and among those H1 at least 25 %
# below the modified sine's (the paper's H1 margin), measured the same way, when the least
# H2 that keeps that margin is 30 % below the best standard curve's (or none within its H1 is)
optimum:
  rule: min_H2_vs_best_standard
  H1_margin: 0.25
  H2_margin: 0.3
seed: 1
sigma_c: 1.0
sigma_m: 0.1
t_r: 0.6
# Table II and the drive lag of eq 19
R_w: 0.45
theta_f: 0.35
t_f: 0.45
t_c: 1.5
tau: 0.02
# the surrogate (used with evaluator=surrogate)
pendulum_l: 0.0082
gravity: 9.81
c_m: 0.05
reading: physical
# the CFD evaluator: mesh preset and bottle (docs/cfd.md, docs/bottles.md)
cfd:
  mesh: smoke
resources:
  threads: 1
  mem_mb: 2000
  runtime: 60
  retries: 1
