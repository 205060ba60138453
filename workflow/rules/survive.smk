# NSGA-II survival per generation, and the final Pareto set.


rule survive:
    input:
        population=f"{RESULTS}/gen{{gen}}/population.npz",
        verdicts=f"{RESULTS}/gen{{gen}}/verdicts.csv",
        previous=lambda w: [gen_path(int(w.gen) - 1, "survivors.npz")] if int(w.gen) > 0 else [],
        predictions=lambda w: [gen_path(w.gen, "predictions.csv")] if SETTINGS.mode == "screened" and int(w.gen) > 0 else [],
    output:
        survivors=f"{RESULTS}/gen{{gen}}/survivors.npz",
        survivors_csv=f"{RESULTS}/gen{{gen}}/survivors.csv",
        summary=f"{RESULTS}/gen{{gen}}/summary.json",
    log:
        f"{RESULTS}/gen{{gen}}/survive.log",
    params:
        breeding=BREEDING,
        evaluation=EVALUATION,
        budget=SETTINGS.loop_budget,
    localrule: True
    run:
        steps.survive_step(
            int(wildcards.gen), params.breeding, params.evaluation, params.budget, survive_files(input, output), log[0]
        )


rule pareto:
    input:
        survivors=gen_path(LAST, "survivors.npz"),
        summaries=[gen_path(g, "summary.json") for g in range(SETTINGS.generations)],
    output:
        pareto=f"{RESULTS}/pareto.csv",
        curves=directory(f"{RESULTS}/pareto"),
        history=f"{RESULTS}/history.csv",
    params:
        evaluator=SETTINGS.evaluator,
    log:
        f"{RESULTS}/logs/pareto.log",
    localrule: True
    run:
        steps.finalize_step(
            params.evaluator, input.survivors, input.summaries, output.pareto, output.curves, output.history, log[0]
        )
