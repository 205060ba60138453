# The report: figures and tables under results/<study>/report/, collected by
#   snakemake --report report.html   (or report.zip)
# Captions: workflow/report/*.rst.  The optimum rule: sloshopt/optimize/optimum.py.

import shutil
import sys
from pathlib import Path

from snakemake.exceptions import WorkflowError

from sloshopt.figures import report as report_steps
from sloshopt.optimize import optimum as optimum_rule

try:
    OPTIMUM_RULE = optimum_rule.check_optimum_config(SETTINGS.optimum)
except optimum_rule.OptimumError as exc:
    raise WorkflowError(str(exc)) from None

REPORT = f"{RESULTS}/report"
# What the standards table and the Pareto figure say of the study (their params): its name, evaluator,
# size, the end acceleration a feasible curve may keep and the confirmation's mesh.
FACTS = report_steps.StudyFacts(
    study=SETTINGS.study,
    evaluator=SETTINGS.evaluator,
    population=SETTINGS.population,
    max_end_A=SETTINGS.max_end_A,
    confirm_mesh=SETTINGS.confirm.mesh,
)


_MS_SEED = records.seed_index("modified-sine")
# The table and row of the modified sine's H1, which the margin rule measures against.
if SETTINGS.confirming:
    OPTIMUM_REFERENCE = (rules.confirm_table.output.csv, "modified-sine")
elif _MS_SEED < SETTINGS.population:
    OPTIMUM_REFERENCE = (gen_path(0, "verdicts.csv"), records.individual_ids(0, SETTINGS.population)[_MS_SEED])
else:
    OPTIMUM_REFERENCE = None
if OPTIMUM_RULE.needs_reference and OPTIMUM_REFERENCE is None and workflow.is_main_process:
    print(f"sloshopt: optimum.rule = {OPTIMUM_RULE.rule} measures H1 against the modified sine, which this "
          f"study never evaluates (it needs population >= {_MS_SEED + 1}, the modified sine being standard curve "
          f"No. {_MS_SEED + 1}, or a confirmation, confirm.mesh): the optimum will be the knee", file=sys.stderr)
# The modified sine's CFD run, beside the optimum's in the response figure: the
# confirmation's when there is one, else generation 0's (when the population holds it).
if SETTINGS.evaluator != "cfd":
    REFERENCE_RESULT = []
elif SETTINGS.confirming:
    REFERENCE_RESULT = [f"{RESULTS}/confirm/eval/modified-sine.json"]
elif _MS_SEED < SETTINGS.population:
    REFERENCE_RESULT = [gen_path(0, f"eval/{records.individual_ids(0, SETTINGS.population)[_MS_SEED]}.json")]
else:
    REFERENCE_RESULT = []


report: "../report/workflow.rst"


rule report_optimum:
    input:
        pareto=rules.confirm_table.output.csv if SETTINGS.confirming else rules.pareto.output.pareto,
        history=rules.pareto.output.history,
        reference=[OPTIMUM_REFERENCE[0]] if OPTIMUM_RULE.needs_reference and OPTIMUM_REFERENCE else [],
        # where min_H2_vs_best_standard finds the best standard curve (generation 0) and its confirmed values
        standard=[gen_path(0, "population.npz"), gen_path(0, "verdicts.csv")]
        + ([rules.confirm_table.output.csv] if SETTINGS.confirms_best_standard else [])
        if OPTIMUM_RULE.needs_best_standard
        else [],
    output:
        json=f"{REPORT}/optimum.json",
    params:
        optimum=SETTINGS.optimum,
        reference_id=OPTIMUM_REFERENCE[1] if OPTIMUM_RULE.needs_reference and OPTIMUM_REFERENCE else "",
    log:
        f"{REPORT}/logs/optimum.log",
    localrule: True
    run:
        confirmation.report_optimum_step(
            params.optimum,
            input.pareto,
            input.history,
            output.json,
            log=log[0],
            reference=input.reference,
            reference_id=params.reference_id,
            standard=input.standard,
        )


rule report_standards:
    input:
        seeds=rules.seeds.output.npz,
        population=gen_path(0, "population.csv"),
        verdicts=gen_path(0, "verdicts.csv"),
        optimum=rules.report_optimum.output.json,
        survivors=gen_path(LAST, "survivors.npz"),
        confirmed=[f"{RESULTS}/confirm/confirmed.csv"] if SETTINGS.confirming else [],
    output:
        csv=report(f"{REPORT}/standards.csv", caption="../report/standards.rst", category="Tables"),
    params:
        facts=FACTS,
        evaluation=EVALUATION,
        confirmed=lambda w, input: input.confirmed[0] if input.confirmed else None,
    log:
        f"{REPORT}/logs/standards.log",
    localrule: True
    run:
        report_steps.standards_step(
            facts=params.facts,
            evaluation=params.evaluation,
            optimum=report_steps.OptimumFiles(input.optimum, input.survivors, input.seeds),
            population_csv=input.population,
            verdicts_csv=input.verdicts,
            confirmed_csv=params.confirmed,
            out_csv=output.csv,
            log=log[0],
        )


rule report_pareto:
    input:
        populations=[gen_path(g, "population.npz") for g in range(SETTINGS.generations)],
        verdicts=[gen_path(g, "verdicts.csv") for g in range(SETTINGS.generations)],
        pareto=rules.pareto.output.pareto,
        standards=rules.report_standards.output.csv,
        optimum=rules.report_optimum.output.json,
    output:
        png=report(f"{REPORT}/pareto_front.png", caption="../report/pareto_front.rst", category="Figures"),
    params:
        facts=FACTS,
    log:
        f"{REPORT}/logs/pareto_front.log",
    localrule: True
    run:
        report_steps.pareto_step(
            facts=params.facts,
            population_npzs=input.populations,
            verdicts_csvs=input.verdicts,
            pareto_csv=input.pareto,
            standards_csv=input.standards,
            optimum_json=input.optimum,
            out_png=output.png,
            log=log[0],
        )


rule report_curves:
    input:
        optimum=rules.report_optimum.output.json,
        seeds=rules.seeds.output.npz,
        survivors=gen_path(LAST, "survivors.npz"),
    output:
        png=report(f"{REPORT}/optimum_vs_modified_sine.png", caption="../report/curves.rst", category="Figures"),
        csv=report(f"{REPORT}/optimum_curve.csv", caption="../report/optimum_curve.rst", category="Tables"),
    log:
        f"{REPORT}/logs/curves.log",
    localrule: True
    run:
        report_steps.curves_step(
            optimum=report_steps.OptimumFiles(input.optimum, input.survivors, input.seeds),
            out_png=output.png,
            out_csv=output.csv,
            log=log[0],
        )


rule report_series:
    input:
        optimum=rules.report_optimum.output.json,
        seeds=rules.seeds.output.npz,
        survivors=gen_path(LAST, "survivors.npz"),
        reference=REFERENCE_RESULT,
    output:
        png=report(f"{REPORT}/response_vs_modified_sine.png", caption="../report/response.rst", category="Figures"),
    params:
        evaluation=EVALUATION,
        reference=lambda w, input: input.reference[0] if input.reference else None,
        results=lambda w, input: str(Path(input.optimum).parents[1]),  # results/<study>/report/optimum.json
    log:
        f"{REPORT}/logs/response.log",
    localrule: True
    run:
        report_steps.series_step(
            evaluation=params.evaluation,
            optimum=report_steps.OptimumFiles(input.optimum, input.survivors, input.seeds),
            reference_json=params.reference,
            results_dir=params.results,
            out_png=output.png,
            log=log[0],
        )


rule report_convergence:
    input:
        history=rules.pareto.output.history,
    output:
        png=report(f"{REPORT}/convergence.png", caption="../report/convergence.rst", category="Figures"),
    params:
        study=SETTINGS.study,
    log:
        f"{REPORT}/logs/convergence.log",
    localrule: True
    run:
        report_steps.convergence_step(study=params.study, history_csv=input.history, out_png=output.png, log=log[0])


if SETTINGS.mode == "screened" and SETTINGS.generations > 1:

    rule report_model:
        input:
            history=rules.pareto.output.history,
            predictions=[gen_path(g, "predictions.csv") for g in range(1, SETTINGS.generations)],
            verdicts=[gen_path(g, "verdicts.csv") for g in range(1, SETTINGS.generations)],
        output:
            csv=report(f"{REPORT}/model_accuracy.csv", caption="../report/model_accuracy.rst", category="Tables"),
            png=report(f"{REPORT}/model_accuracy.png", caption="../report/model_accuracy.rst", category="Figures"),
        params:
            study=SETTINGS.study,
        log:
            f"{REPORT}/logs/model_accuracy.log",
        localrule: True
        run:
            report_steps.model_accuracy_step(
                study=params.study,
                history_csv=input.history,
                predictions_csvs=input.predictions,
                verdicts_csvs=input.verdicts,
                out_csv=output.csv,
                out_png=output.png,
                log=log[0],
            )


if SETTINGS.confirming:

    rule report_confirmation:
        input:
            confirmed=rules.confirm_table.output.csv,
            optimum=rules.report_optimum.output.json,
        output:
            png=report(f"{REPORT}/confirmation.png", caption="../report/confirmation.rst", category="Figures"),
            csv=report(f"{REPORT}/confirmed.csv", caption="../report/confirmation.rst", category="Tables"),
        params:
            loop_mesh=str(SETTINGS.cfd.mesh or "study"),
            confirm_mesh=SETTINGS.confirm.mesh,
        log:
            f"{REPORT}/logs/confirmation.log",
        localrule: True
        run:
            report_steps.confirmation_step(
                loop_mesh=params.loop_mesh,
                confirm_mesh=params.confirm_mesh,
                confirmed_csv=input.confirmed,
                optimum_json=input.optimum,
                out_png=output.png,
                log=log[0],
            )
            shutil.copyfile(input.confirmed, output.csv)


if SETTINGS.evaluator == "cfd" and SETTINGS.render:

    rule report_liquid:
        input:
            optimum=rules.report_optimum.output.json,
            survivors=gen_path(LAST, "survivors.npz"),
            seeds=rules.seeds.output.npz,
        output:
            pair=report(f"{REPORT}/liquid_optimum_vs_modified_sine.png", caption="../report/liquid.rst", category="Figures"),
            same=report(f"{REPORT}/liquid_same_instants.png", caption="../report/liquid.rst", category="Figures"),
            frames=report(f"{REPORT}/liquid_frames_optimum.png", caption="../report/liquid.rst", category="Figures"),
            runs=directory(f"{REPORT}/liquid"),
        params:
            evaluation=SETTINGS.evaluation(SETTINGS.confirm.mesh if SETTINGS.confirming else None),
        log:
            f"{REPORT}/logs/liquid.log",
        localrule: True
        run:
            report_steps.liquid_step(
                evaluation=params.evaluation,
                optimum=report_steps.OptimumFiles(input.optimum, input.survivors, input.seeds),
                out_pair=output.pair,
                out_same=output.same,
                out_frames=output.frames,
                out_dir=output.runs,
                log=log[0],
            )


if SETTINGS.reports_speedup:

    # The optimum's speed-up (config `speedup`): a bracketing search of the shortest index time at
    # which it sloshes no more than the modified sine at t_f, and the modified sine at the same times.
    rule report_speedup:
        input:
            optimum=rules.report_optimum.output.json,
            survivors=gen_path(LAST, "survivors.npz"),
            seeds=rules.seeds.output.npz,
        output:
            json=report(f"{REPORT}/speedup.json", caption="../report/speedup.rst", category="Tables"),
            png=report(f"{REPORT}/speedup.png", caption="../report/speedup.rst", category="Figures"),
            runs=directory(f"{REPORT}/speedup"),
        params:
            evaluation=SETTINGS.speedup_evaluation(),
            tolerance=SETTINGS.speedup.tolerance,
        threads: 2
        log:
            f"{REPORT}/logs/speedup.log",
        localrule: True
        run:
            report_steps.speedup_step(
                evaluation=params.evaluation,
                tolerance=params.tolerance,
                optimum=report_steps.OptimumFiles(input.optimum, input.survivors, input.seeds),
                out_json=output.json,
                out_png=output.png,
                out_dir=output.runs,
                log=log[0],
                threads=threads,
            )


# The machine the study optimises for, beside its results: `sloshopt export` of one of its curves reads it.
rule machine:
    output:
        json=f"{RESULTS}/machine.json",
    params:
        study=SETTINGS.study,
        motion=SETTINGS.motion.as_dict(),
        n_points=SETTINGS.n_points,
    log:
        f"{RESULTS}/logs/machine.log",
    localrule: True
    run:
        from sloshopt.study.machine import write_machine

        write_machine(output.json, study=params.study, motion=params.motion, n_points=params.n_points, log=log[0])


REPORT_FILES = [
    *rules.machine.output,
    *rules.report_pareto.output,
    *rules.report_curves.output,
    *rules.report_series.output,
    *rules.report_convergence.output,
    *rules.report_standards.output,
    *(rules.report_model.output if SETTINGS.mode == "screened" and SETTINGS.generations > 1 else []),
    *(rules.report_confirmation.output if SETTINGS.confirming else []),
    *(rules.report_liquid.output if SETTINGS.evaluator == "cfd" and SETTINGS.render else []),
    *(rules.report_speedup.output if SETTINGS.reports_speedup else []),
]
