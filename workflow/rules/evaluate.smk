# Evaluation: the surrogate takes a whole generation per job (its evaluations
# take microseconds); the CFD runs one job per individual, with resources.

if SETTINGS.evaluator == "surrogate":

    rule evaluate_generation:
        input:
            population=f"{RESULTS}/gen{{gen}}/population.npz",
            reference=REFERENCE_INPUT,
        output:
            verdicts=f"{RESULTS}/gen{{gen}}/verdicts.csv",
        log:
            f"{RESULTS}/gen{{gen}}/evaluate.log",
        params:
            evaluation=EVALUATION,
        run:
            steps.evaluate_step(
                params.evaluation, input.population, output.verdicts, log[0], (input.reference or [None])[0]
            )

else:
    RES = SETTINGS.resources
    # Attempts: 1 .. retries+1 run the CFD; one more (retries+2) only records a
    # `failed` verdict when every CFD attempt was lost (cancelled, node lost, killed),
    # so one evaluation never stops the study.  See workflow/scripts/evaluate_individual.py.
    CFD_ATTEMPTS = RES.retries + 1
    # What a Slurm job asks for (snakemake-executor-plugin-slurm): `threads` MPI ranks as
    # `tasks` of one cpu each (sbatch --ntasks=N --cpus-per-task=1); with more than one rank
    # `mpi` marks an MPI job, so the job runs the evaluator directly in the allocation (no
    # srun -n1 wrapper) and the evaluator starts decomposePar + mpirun -np N itself, on the
    # job's one node (`nodes=1`: the ranks of one small case belong together).
    CFD_RESOURCES = dict(mem_mb=RES.mem_mb, tasks=RES.threads, cpus_per_task=1, nodes=1)
    if RES.threads > 1:
        CFD_RESOURCES["mpi"] = "mpirun"

    rule evaluate_individual:
        input:
            population=f"{RESULTS}/gen{{gen}}/population.npz",
            # early stopping: the results of the earlier generations (never this one's, so the
            # stops do not depend on the order the jobs run in)
            known=lambda w: [gen_path(g, "verdicts.csv") for g in range(int(w.gen))] if SETTINGS.stops_early else [],
            reference=REFERENCE_INPUT,
        output:
            result=f"{RESULTS}/gen{{gen}}/eval/{{ident}}.json",
        log:
            f"{RESULTS}/gen{{gen}}/eval/{{ident}}.log",
        params:
            evaluation=EVALUATION,
            resources=RES,
        threads: RES.threads
        resources:
            **CFD_RESOURCES,
            # the record-only last attempt runs no CFD: a short wall time is enough
            runtime=lambda wildcards, attempt: RES.runtime if attempt <= CFD_ATTEMPTS else min(RES.runtime, 5),
            # Snakemake 9 gives scripts no `snakemake.attempt`; a resource can see it
            attempt=lambda wildcards, attempt: attempt,
        retries: CFD_ATTEMPTS
        script:
            "../scripts/evaluate_individual.py"

    rule gather_verdicts:
        input:
            lambda w: [gen_path(w.gen, f"eval/{i}.json") for i in records.individual_ids(int(w.gen), SETTINGS.generation_size(int(w.gen)))],
        output:
            verdicts=f"{RESULTS}/gen{{gen}}/verdicts.csv",
        log:
            f"{RESULTS}/gen{{gen}}/gather.log",
        localrule: True
        run:
            steps.gather_step(input, output.verdicts, log[0])
