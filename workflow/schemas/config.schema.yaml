$schema: "https://json-schema.org/draft/2020-12/schema"
title: sloshopt study configuration
description: >
  One study: NSGA-II over whole cam curves minimizing H1 (highest level or tilt
  over the cycle) and H2 (highest during residual vibration, t >= t_r).
type: object
additionalProperties: false
properties:
  study:
    type: string
    pattern: "^[A-Za-z0-9][A-Za-z0-9._-]*$"
    default: paper
    description: name of the study; outputs go to results/<study>/
  evaluator:
    enum: [surrogate, cfd]
    default: surrogate
    description: surrogate (dual pendulum, rad) or cfd (interFoam, m)
  generations:
    type: integer
    minimum: 1
    maximum: 1000
    default: 50
    description: evaluated generations, the initial population included (paper Table IV)
  population:
    type: integer
    minimum: 4
    maximum: 1000
    default: 36
    description: individuals per generation (paper Table IV)
  seed:
    type: integer
    minimum: 0
    maximum: 4294967295
    default: 1
    description: seed of every random draw of the study
  sigma_c:
    type: number
    exclusiveMinimum: 0
    maximum: 10
    default: 1.0
    description: standard deviation of the crossover weights Rc1, Rc2 ~ N(0.5, sigma_c) (eq 12)
  sigma_m:
    type: number
    minimum: 0
    exclusiveMaximum: 1
    default: 0.1
    description: standard deviation of the mutation weight Rm ~ N(0, sigma_m) (eq 13)
  redraws:
    type: integer
    minimum: 0
    maximum: 10000
    default: 100
    description: times a child violating min V >= 0 is bred again before it is kept as infeasible
  max_end_acceleration:
    type: number
    minimum: 0
    default: 1.0e-6
    description: >
      largest |A(0)|, |A(1)| of a feasible curve (eq 4, dwell-rise-dwell); the
      cubic seed breaks it; set it large to let such curves compete
  n_points:
    type: integer
    minimum: 65
    maximum: 100001
    default: 1025
    description: samples of each curve on T in [0, 1]
  extra_seeds:
    type: array
    items: {type: string}
    default: []
    description: curve CSV files (T,S[,V,A,J]) added to the 16 standard curves as initial individuals
  surrogate_seeds:
    type: object
    additionalProperties: false
    default: {}
    description: >
      CFD studies (ignored by the surrogate evaluator): seeds from a surrogate
      study run first (seconds): NSGA-II on the dual pendulum
      retuned to the bottle's first sloshing mode; `count` curves spread along its
      front join the standard curves and `extra_seeds` in generation 0, so
      `population` must hold 16 + extra seeds + count; under an envelope its objectives
      are the worst case over the same points (docs/study.md, "Screened studies")
    properties:
      count: {type: integer, minimum: 0, maximum: 100, default: 0, description: "seed curves taken from the surrogate's front; 0: no surrogate study"}
      generations: {type: integer, minimum: 1, maximum: 1000, default: 50, description: "generations of the surrogate study"}
      population: {type: integer, minimum: 4, maximum: 10000, default: 36, description: "population of the surrogate study"}
  t_r:
    type: number
    minimum: 0
    default: 0.6
    description: start of the residual-vibration window of H2, s (must be <= t_c)
  R_w:
    type: number
    exclusiveMinimum: 0
    maximum: 100
    default: 0.45
    description: radius of the bottles' circular path, m (Table II)
  theta_f:
    type: number
    exclusiveMinimum: 0
    maximum: 6.2832
    default: 0.35
    description: wheel angle of one move, rad (Table II)
  t_f:
    type: number
    exclusiveMinimum: 0
    maximum: 100
    default: 0.45
    description: duration of the move, s (Table II)
  t_c:
    type: number
    exclusiveMinimum: 0
    maximum: 100
    default: 1.5
    description: cycle time, move plus dwell, s (Table II; must be >= t_f)
  tau:
    type: number
    minimum: 0
    maximum: 10
    default: 0.02
    description: time constant of the drive's first-order lag, s (eq 19); 0 for none
  pendulum_l:
    type: number
    exclusiveMinimum: 0
    maximum: 10
    default: 0.0082
    description: pendulum length l, m (Table II)
  gravity:
    type: number
    exclusiveMinimum: 0
    maximum: 100
    default: 9.81
    description: gravitational acceleration g, m/s^2 (Table II)
  c_m:
    type: number
    minimum: 0
    maximum: 1000
    default: 0.05
    description: viscous resistance per mass c/m, 1/s (Table II)
  reading:
    enum: [physical, paper]
    default: physical
    description: surrogate reading of eq 15 (docs/method.md, "The dual-pendulum surrogate")
  step:
    type: number
    exclusiveMinimum: 0
    maximum: 0.01
    default: 0.003
    description: RK4 step of the surrogate, s
  mode:
    enum: [auto, screened, plain]
    default: auto
    description: >
      plain: NSGA-II with an evaluation of every child (the paper); screened:
      each generation breeds a pool of candidates and evaluates only the most
      promising by a model fitted to the study's own results (docs/study.md, "Screened studies");
      auto: screened for the CFD evaluator (its runs are dear), plain for the surrogate
  screening:
    type: object
    additionalProperties: false
    default: {}
    description: the pre-screening of mode screened
    properties:
      evaluations: {type: integer, minimum: 1, maximum: 1000, default: 16, description: "evaluations per generation after the first (CFD runs)"}
      pool: {type: integer, minimum: 2, maximum: 100000, default: 128, description: "children bred per generation, of which `evaluations` are evaluated (>= evaluations)"}
      explore: {type: number, minimum: 0, maximum: 1, default: 0.125, description: "share of each generation's evaluations picked at random from the pool"}
      kappa: {type: number, minimum: 0, maximum: 10, default: 1.0, description: "optimism of the exploitation picks: prediction minus kappa standard deviations (log units)"}
      min_results: {type: integer, minimum: 3, maximum: 10000, default: 8, description: "usable results below which the fallback rule picks instead of the model"}
      zeta: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.02, description: "damping ratio of the modes and tuned pendulum in the model's features"}
      focus: {type: number, minimum: 0, maximum: 1, default: 0.5, description: "with optimum.rule = min_H2_with_H1_margin or min_H2_vs_best_standard: share of the exploitation picks that go to the least predicted H2 within the H1 margin (the rest: hypervolume along the whole front)"}
      fit_frequency: {type: boolean, default: true, description: "fit the first mode of the fitted-pendulum features to the study's results (sloshopt.frequency_fit); false: the cylinder's own"}
      propose_generations: {type: integer, minimum: 0, maximum: 1000, default: 0, description: "generations of NSGA-II on the model's optimistic prediction (mean - kappa std) run in silico from the pool each generation; its last population joins the pool (docs/study.md, 'The model proposes'); 0: the model only picks from the bred pool"}
      propose_population: {type: integer, minimum: 4, maximum: 10000, default: 32, description: "population of the in-silico search of propose_generations"}
  confirm:
    type: object
    additionalProperties: false
    default: {}
    description: re-evaluation of the final Pareto set on a finer CFD mesh (evaluator cfd; ignored by the surrogate); the optimum is chosen from the confirmed values
    properties:
      mesh: {enum: [none, smoke, study, fine], default: none, description: "mesh preset of the confirmation runs; none: no confirmation"}
      count: {type: integer, minimum: 1, maximum: 100, default: 6, description: "Pareto curves confirmed (where the optimum rule can choose, else spread along the front; filled up by rank), plus the modified sine and, under optimum.rule = min_H2_vs_best_standard, the best standard curve"}
      step_ratio: {type: number, minimum: 1, maximum: 8, default: 2, description: "each confirmed curve runs again with the mesh's time-step cap divided by this; H1, H2 are extrapolated to zero step and given with Roache's GCI (docs/cfd.md, 'The step error of a confirmed value'); 1: no second run"}
      step_order: {type: number, exclusiveMinimum: 0, maximum: 4, default: 1, description: "order of the time scheme assumed for the extrapolation (implicit Euler: 1)"}
  early_stop:
    type: boolean
    default: true
    description: >
      CFD studies: stop a loop run (generation 1 on) as soon as a result of an earlier generation
      dominates its running lower bounds (H1 >= max h over [0, t], H2 >= max h over [t_r, t]);
      its verdict is stopped, H1 and H2 are those bounds (docs/study.md, "Early stopping")
  render:
    type: boolean
    default: true
    description: >
      CFD studies: rerun the optimum and the modified sine with their fields kept and
      show the liquid in the report (2 more CFD runs, about 7 MB kept); needs
      off-screen OpenGL (checked when the workflow loads)
  cfd:
    type: object
    default: {}
    description: settings of the CFD evaluator (docs/cfd.md)
  store:
    type: object
    additionalProperties: false
    default: {}
    description: >
      the store of CFD results: a run whose case, settings and code are stored is not run again, its
      result is taken from the store (docs/cfd.md, "The store of results")
    properties:
      enabled: {type: boolean, default: true, description: "take results from the store and keep new ones in it"}
      path: {type: string, minLength: 1, description: "the store's directory (relative: to the folder the study runs in); default $SLOSHOPT_STORE, else .sloshopt-store in the checkout"}
  resources:
    type: object
    additionalProperties: false
    default: {}
    description: resources of each CFD evaluation job
    properties:
      threads: {type: integer, minimum: 1, maximum: 1024, default: 1, description: MPI ranks / cores per CFD job}
      mem_mb: {type: integer, minimum: 100, default: 2000, description: memory per CFD job, MB}
      runtime: {type: integer, minimum: 1, default: 60, description: wall-time limit per CFD job, minutes}
      retries: {type: integer, minimum: 0, maximum: 10, default: 1, description: times a failed CFD job is retried}
  speedup:
    type: object
    additionalProperties: false
    default: {}
    description: >
      the report's speed-up: the shortest index time at which the optimum sloshes no more (H1 and
      H2) than the modified sine at t_f, by a bracketing search (docs/study.md, "How much faster the
      machine may run"), and a figure of both curves' H1, H2 against t_f
    properties:
      mesh: {enum: [none, loop, smoke, study, fine], default: loop, description: "CFD mesh of the search's runs (loop: the loop's cfd.mesh; the surrogate ignores it); none: no speed-up in the report"}
      tolerance: {type: number, minimum: 0.001, maximum: 0.2, default: 0.01, description: "the search stops when its bracket is at most this fraction of t_f wide"}
  envelope:
    type: object
    additionalProperties: false
    default: {}
    description: >
      the operating envelope: the study's objectives are the worst case (the largest H1 and the
      largest H2) over every combination of the listed index-time factors, bottles and rest levels,
      each curve evaluated at every point; the drive limits hold at the fastest point
      (docs/study.md, "An operating envelope"). Empty: the design point alone
    properties:
      t_f_scale:
        type: array
        minItems: 1
        maxItems: 9
        items: {type: number, minimum: 0.5, maximum: 2}
        description: "index times as factors of t_f (the dwell t_c - t_f and t_r - t_f kept), e.g. [0.9, 1.0, 1.1]"
      bottles:
        type: object
        minProperties: 1
        maxProperties: 9
        propertyNames: {pattern: "^[A-Za-z][A-Za-z0-9_]{0,31}$"}
        additionalProperties: {type: object}
        description: "formats that share the curve (CFD studies), by name, each given as cfd.geometry is, e.g. {round: {profile: cases/profiles/narrow.csv, rest_level: 0.024}, default: {}}; with rest_level, each bottle at each of those levels"
      rest_level:
        type: array
        minItems: 1
        maxItems: 9
        items: {type: number, exclusiveMinimum: 0, maximum: 2}
        description: "rest levels of the liquid, m above the bottle's cut (CFD studies; each below the bottle's height), e.g. [0.020, 0.025, 0.030]"
      aggregate:
        type: string
        enum: [worst, worst_ratio]
        default: worst
        description: "how the points make one objective: worst, the largest over the points; worst_ratio, the largest over the points of H1 and H2 divided by the reference curve's at the same point (the reference runs once at each point on the loop mesh before the loop)"
      reference:
        type: string
        description: "worst_ratio: the standard curve the ratios are to, by name (default modified-sine; with a confirmation only modified-sine, the confirmation's reference)"
  drive:
    type: object
    additionalProperties: false
    default: {}
    description: >
      limits of the drive, in the curve's dimensionless units (T = t / t_f, S = theta / theta_f)
      or in the wheel's (max_wheel_*, one form a limit); a curve over a limit is bred again and
      never evaluated (verdict invalid); a limit not given is not checked. The modified sine: peak |A| 5.528, |J| 69.47, |A·V| 5.458 (docs/study.md, "Drive limits")
    properties:
      max_abs_A: {type: number, exclusiveMinimum: 0, description: "largest peak |A| = |d²S/dT²| (torque); on the wheel theta_f / t_f² times it, rad/s²"}
      max_abs_J: {type: number, exclusiveMinimum: 0, description: "largest peak |J| = |d³S/dT³| (jerk); on the wheel theta_f / t_f³ times it, rad/s³"}
      max_AV: {type: number, exclusiveMinimum: 0, description: "largest peak |A·V| (power per unit of inertia); on the wheel theta_f² / t_f³ times it, rad²/s³"}
      max_wheel_acceleration: {type: number, exclusiveMinimum: 0, description: "instead of max_abs_A: the wheel's largest |acceleration|, rad/s², at theta_f and t_f (docs/study.md, \"Drive limits\")"}
      max_wheel_jerk: {type: number, exclusiveMinimum: 0, description: "instead of max_abs_J: the wheel's largest |jerk|, rad/s³, at theta_f and t_f"}
      max_wheel_power: {type: number, exclusiveMinimum: 0, description: "instead of max_AV: the wheel's largest |acceleration x speed| (power per unit of inertia), rad²/s³, at theta_f and t_f"}
  optimum:
    type: object
    additionalProperties: false
    default: {}
    description: how the report picks one optimum from the Pareto set
    properties:
      rule: {enum: [knee, min_H2_with_H1_margin, min_H2_vs_best_standard, min_H2_with_H1_bound, min_H1, min_H2], default: knee, description: "min_H2_vs_best_standard (config/config.yaml): the least H2 among the curves with H1 at most the best standard curve's (least H2 on the loop mesh among the standard curves with H1 no higher than the modified sine's; confirmed beside it), keeping the H1 margin against the modified sine where it leaves H2 optimum.H2_margin below the best standard curve's (docs/study.md, 'The optimum rule')"}
      H1_margin: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.25, description: "min_H2_with_H1_margin, min_H2_vs_best_standard: the fraction by which H1 must be below the modified sine's (0.25: the paper's margin)"}
      H2_margin: {type: number, minimum: 0, exclusiveMaximum: 1, default: 0.3, description: "min_H2_vs_best_standard: the H1 margin is kept only when the least H2 within it is this fraction below the best standard curve's H2 (or no curve within the best standard curve's H1 is); 0 keeps the margin wherever a curve has it"}
      H1_bound: {type: number, exclusiveMinimum: 0, description: "bound on H1 for min_H2_with_H1_bound (units of the evaluator)"}
