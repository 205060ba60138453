# Seeds, the initial population, and breeding of every later generation.


SURROGATE_SEEDING = SETTINGS.surrogate_seeding()

if SURROGATE_SEEDING is not None:

    rule surrogate_seeds:
        input:
            extra=list(SETTINGS.extra_seeds),
        output:
            npz=f"{RESULTS}/surrogate_seeds/seeds.npz",
            csv=f"{RESULTS}/surrogate_seeds/seeds.csv",
            curves=directory(f"{RESULTS}/surrogate_seeds/curves"),
        params:
            seeding=SURROGATE_SEEDING,
            n_points=SETTINGS.n_points,
        log:
            f"{RESULTS}/logs/surrogate_seeds.log",
        localrule: True
        run:
            from sloshopt.study.surrogate_seeds import seeds_step

            seeds_step(params.seeding, input.extra, params.n_points, output.npz, output.csv, output.curves, log[0])


rule seeds:
    input:
        surrogate=[f"{RESULTS}/surrogate_seeds/seeds.npz"] if SURROGATE_SEEDING is not None else [],
    output:
        npz=f"{RESULTS}/seeds.npz",
        csv=f"{RESULTS}/seeds.csv",
    params:
        n_points=SETTINGS.n_points,
        extra=list(SETTINGS.extra_seeds),
    log:
        f"{RESULTS}/logs/seeds.log",
    localrule: True
    run:
        steps.write_seeds(params.extra, params.n_points, output.npz, output.csv, log[0], (input.surrogate or [None])[0])


rule initial_population:
    input:
        seeds=rules.seeds.output.npz,
    output:
        npz=f"{RESULTS}/gen000/population.npz",
        csv=f"{RESULTS}/gen000/population.csv",
    params:
        breeding=BREEDING,
    log:
        f"{RESULTS}/gen000/breed.log",
    localrule: True
    run:
        steps.seed_step(params.breeding, input.seeds, output.npz, output.csv, log[0])


if SETTINGS.mode == "plain":

    rule breed:
        input:
            survivors=lambda w: gen_path(int(w.gen) - 1, "survivors.npz"),
            seeds=rules.seeds.output.npz,
        output:
            npz=f"{RESULTS}/gen{{gen}}/population.npz",
            csv=f"{RESULTS}/gen{{gen}}/population.csv",
        wildcard_constraints:
            gen=r"(?!000)\d{3}",
        params:
            breeding=BREEDING,
        log:
            f"{RESULTS}/gen{{gen}}/breed.log",
        localrule: True
        run:
            steps.breed_step(params.breeding, int(wildcards.gen), input.survivors, input.seeds, output.npz, output.csv, log[0])

else:
    # Screened: breed a pool, then the model fitted to every earlier result picks
    # which of its candidates become the generation's population (and get evaluated).

    rule breed_pool:
        input:
            survivors=lambda w: gen_path(int(w.gen) - 1, "survivors.npz"),
            seeds=rules.seeds.output.npz,
        output:
            npz=f"{RESULTS}/gen{{gen}}/pool.npz",
            csv=f"{RESULTS}/gen{{gen}}/pool.csv",
        wildcard_constraints:
            gen=r"(?!000)\d{3}",
        params:
            breeding=BREEDING,
        log:
            f"{RESULTS}/gen{{gen}}/breed.log",
        localrule: True
        run:
            steps.breed_step(params.breeding, int(wildcards.gen), input.survivors, input.seeds, output.npz, output.csv, log[0])

    rule screen:
        input:
            pool=f"{RESULTS}/gen{{gen}}/pool.npz",
            seeds=rules.seeds.output.npz,
            survivors=lambda w: gen_path(int(w.gen) - 1, "survivors.npz"),
            populations=lambda w: [gen_path(g, "population.npz") for g in range(int(w.gen))],
            verdicts=lambda w: [gen_path(g, "verdicts.csv") for g in range(int(w.gen))],
            reference=REFERENCE_INPUT,
        output:
            population=f"{RESULTS}/gen{{gen}}/population.npz",
            population_csv=f"{RESULTS}/gen{{gen}}/population.csv",
            predictions=f"{RESULTS}/gen{{gen}}/predictions.csv",
        wildcard_constraints:
            gen=r"(?!000)\d{3}",
        params:
            screen=steps.ScreenSettings(
                screening=SETTINGS.screening,
                features=SETTINGS.feature_settings(),
                breeding=BREEDING,
                optimum=SETTINGS.optimum.screening_rule,
                point_features=tuple(SETTINGS.point_feature_settings()),
            ),
        log:
            f"{RESULTS}/gen{{gen}}/screen.log",
        localrule: True
        run:
            steps.screen_step(int(wildcards.gen), params.screen, screen_files(input, output), log=log[0])
