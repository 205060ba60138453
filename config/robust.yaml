# A robust study: one curve for the whole line, index times 0.9-1.1 x t_f and fills of
# 20, 25 and 30 mm, judged against what the line runs today: its objectives are the
# largest, over the 9 points, of H1 / H1 and H2 / H2 of the modified sine at the same
# point (envelope.aggregate: worst_ratio; docs/study.md, "An operating envelope").
#   snakemake --cores 2 --configfile config/robust.yaml
# Everything not set here is the default study's (config/config.yaml): the drive limits
# hold at the fastest point (t_f x 0.9: peak |A| <= 5.60, |J| <= 506 on the curve).
# CFD budget, known before it starts (smoke mesh):
#   the modified sine once at each point before the loop (9 runs, reference.csv)
#   + generation 0: 5 of the 16 standard curves (the others break the drive limits at
#     t_f x 0.9 and get no run) and 8 surrogate seeds, then 6 generations x 6 = 36 curves,
#     each at the 9 points, the fastest first; early stopping skips a curve's other
#     points once its partial worst ratio is dominated: at most 441 loop runs.
# The surrogate seeds come from a worst-ratio study of the dual pendulum tuned to each
# point; each generation the model proposes too (screening.propose_generations: an
# in-silico NSGA-II on its optimistic prediction) and picks 6 of the pool and proposals.
# The optimum: the least worst H2 ratio among the front's curves never above the modified
# sine's H1 at any point (worst H1 ratio <= 1), on the loop mesh; the screening's focus picks
# follow it. Confirm it on the study mesh with benchmarks/studies/envelope.py.
study: cfd-robust
population: 24
generations: 7
envelope:
  t_f_scale: [0.9, 1.0, 1.1]
  rest_level: [0.02, 0.025, 0.03]
  aggregate: worst_ratio
surrogate_seeds:
  count: 8
  generations: 50
  population: 40
screening:
  evaluations: 6
  propose_generations: 15
  propose_population: 32
optimum:
  rule: min_H2_with_H1_bound
  H1_bound: 1.0
confirm:
  mesh: none
speedup:
  mesh: none
render: false
