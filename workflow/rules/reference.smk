# envelope.aggregate = worst_ratio: the reference curve (envelope.reference) runs once at every operating
# point before the loop, on the loop mesh and whatever the drive limits; reference.csv collects its values,
# which every generation's evaluations divide by (common.smk: REFERENCE_INPUT).  One job per point: CFD
# points run side by side (cores, Slurm nodes) with the loop's resources and attempts, a lost point reruns
# alone, and each point's result and case stay as a loop evaluation's do.

import re

from sloshopt.study import reference as reference_steps

if SETTINGS.reference_curve:
    REFERENCE_NAME = SETTINGS.reference_curve
    REFERENCE_EVALUATION = SETTINGS.evaluation(drive=False)
    REFERENCE_POINTS = {p.label: p for p in SETTINGS.envelope}
    REFERENCE_RESULT = f"{RESULTS}/reference/{{ident}}/{{point}}.json"
    REFERENCE_WILDCARDS = dict(ident=re.escape(REFERENCE_NAME), point="|".join(map(re.escape, REFERENCE_POINTS)))

    rule reference_curve:
        input:
            seeds=rules.seeds.output.npz,
        output:
            npz=f"{RESULTS}/reference/curve.npz",
            csv=f"{RESULTS}/reference/curve.csv",
        params:
            name=REFERENCE_NAME,
        localrule: True
        run:
            reference_steps.curve_step(params.name, input.seeds, output.npz, output.csv)

    if SETTINGS.evaluator == "surrogate":

        rule reference_point:
            input:
                population=rules.reference_curve.output.npz,
            output:
                result=REFERENCE_RESULT,
            wildcard_constraints:
                **REFERENCE_WILDCARDS,
            params:
                evaluation=lambda w: REFERENCE_EVALUATION.at_point(REFERENCE_POINTS[w.point]),
            run:
                reference_steps.point_step(params.evaluation, input.population, output.result)

    else:

        rule reference_point:
            input:
                population=rules.reference_curve.output.npz,
            output:
                result=REFERENCE_RESULT,
            wildcard_constraints:
                **REFERENCE_WILDCARDS,
            log:
                f"{RESULTS}/reference/{{ident}}/{{point}}.log",
            params:
                evaluation=lambda w: REFERENCE_EVALUATION.at_point(REFERENCE_POINTS[w.point]),
                resources=RES,
            threads: RES.threads
            resources:
                **CFD_RESOURCES,
                runtime=lambda wildcards, attempt: RES.runtime if attempt <= CFD_ATTEMPTS else min(RES.runtime, 5),
                attempt=lambda wildcards, attempt: attempt,
            retries: CFD_ATTEMPTS
            script:
                "../scripts/evaluate_individual.py"

    rule reference_table:
        input:
            [f"{RESULTS}/reference/{REFERENCE_NAME}/{label}.json" for label in REFERENCE_POINTS],
        output:
            csv=REFERENCE_CSV,
        params:
            name=REFERENCE_NAME,
            points=list(REFERENCE_POINTS.values()),
        log:
            f"{RESULTS}/reference/table.log",
        localrule: True
        run:
            reference_steps.table_step(params.name, params.points, input, output.csv, log[0])
