# A robust study: one curve for index times 0.9-1.1 x t_f, judged by its worst case
# (docs/study.md, "An operating envelope").  Run it over the default study:
#   snakemake --cores 2 --configfile config/robust.yaml
# Everything not set here is the default study's (config/config.yaml).  Each curve runs
# at the 3 index times, the fastest first; with early stopping a curve whose points run
# so far are dominated skips the rest.  CFD budget, known before it starts:
#   20 seeds + 6 generations x 14 = 104 curves in the loop, at most 312 smoke runs
#   + 2 Pareto curves + the modified sine at the 3 points = 9 study-mesh runs
#     (confirm.step_ratio 1: at the mesh's own step, no zero-step extrapolation)
#   + the report's speed-up at the design point (about 14 smoke runs)
# Not the default: at 3 points the default study's budget would be 3 x its CFD time.
study: cfd-robust
envelope:
  t_f_scale: [0.9, 1.0, 1.1]
generations: 7
screening:
  evaluations: 14
confirm:
  count: 2
  step_ratio: 1
render: false
