# Confirmation (config `confirm`, evaluator cfd only): the final Pareto set, the
# modified sine and (optimum.rule = min_H2_vs_best_standard) the best standard curve
# again on the finer `confirm.mesh`; the optimum comes from these values.
# The CFD job settings (resources, attempts) are those of evaluate_individual.

from sloshopt.study import confirm as confirmation

CONFIRM = f"{RESULTS}/confirm"

if SETTINGS.confirming:

    rule confirm_select:
        input:
            survivors=gen_path(LAST, "survivors.npz"),
            seeds=rules.seeds.output.npz,
            gen0_population=gen_path(0, "population.npz"),
            gen0_verdicts=gen_path(0, "verdicts.csv"),
        output:
            npz=f"{CONFIRM}/population.npz",
            csv=f"{CONFIRM}/population.csv",
            curves=directory(f"{CONFIRM}/curves"),
        params:
            confirm=SETTINGS.confirm,
            optimum=SETTINGS.optimum,
        log:
            f"{CONFIRM}/select.log",
        localrule: True
        run:
            files = confirmation.SelectFiles(
                input.survivors, input.seeds, input.gen0_population, input.gen0_verdicts,
                npz=output.npz, csv=output.csv, curves=output.curves,
            )
            confirmation.select_step(params.confirm, params.optimum, files, log=log[0])

    # The confirmation runs: at the mesh's own time step ("eval") and, with confirm.step_ratio > 1,
    # again at that step divided by the ratio ("refined"), for the step's error (study.uncertainty).
    CONFIRM_SLOTS = confirmation.slot_ids(SETTINGS.confirm.count, SETTINGS.confirms_best_standard)
    CONFIRM_RUNS = {"eval": SETTINGS.evaluation(SETTINGS.confirm.mesh, drive=False)}  # the modified sine runs whatever the limits
    if SETTINGS.refines_step:
        CONFIRM_RUNS["refined"] = SETTINGS.evaluation(SETTINGS.refined_mesh(), drive=False)

    for run_name, run_evaluation in CONFIRM_RUNS.items():

        rule:
            name:
                "confirm_individual" if run_name == "eval" else f"confirm_{run_name}"
            input:
                population=rules.confirm_select.output.npz,
            output:
                result=f"{CONFIRM}/{run_name}/{{ident}}.json",
            log:
                f"{CONFIRM}/{run_name}/{{ident}}.log",
            params:
                evaluation=run_evaluation,
                resources=RES,
            threads: RES.threads
            resources:
                **CFD_RESOURCES,
                runtime=lambda wildcards, attempt: RES.runtime if attempt <= CFD_ATTEMPTS else min(RES.runtime, 5),
                attempt=lambda wildcards, attempt: attempt,
            retries: CFD_ATTEMPTS
            script:
                "../scripts/evaluate_individual.py"

        rule:
            name:
                "confirm_gather" if run_name == "eval" else f"confirm_gather_{run_name}"
            input:
                [f"{CONFIRM}/{run_name}/{i}.json" for i in CONFIRM_SLOTS],
            output:
                verdicts=f"{CONFIRM}/verdicts.csv" if run_name == "eval" else f"{CONFIRM}/{run_name}_verdicts.csv",
            log:
                f"{CONFIRM}/gather_{run_name}.log",
            params:
                # worst_ratio: each confirmed curve against the reference's own run on this mesh (its slot)
                reference=f"{CONFIRM}/{run_name}/{confirmation.REFERENCE}.json" if SETTINGS.reference_curve else None,
            localrule: True
            run:
                steps.gather_step(input, output.verdicts, log[0], params.reference)

    rule confirm_table:
        input:
            population=rules.confirm_select.output.npz,
            verdicts=rules.confirm_gather.output.verdicts,
            refined=[rules.confirm_gather_refined.output.verdicts] if SETTINGS.refines_step else [],
        output:
            csv=f"{CONFIRM}/confirmed.csv",
        params:
            confirm=SETTINGS.confirm,
        log:
            f"{CONFIRM}/table.log",
        localrule: True
        run:
            confirmation.table_step(
                params.confirm, input.population, input.verdicts, output.csv, log[0], (input.refined or [None])[0]
            )
