# sloshopt: NSGA-II over whole cam curves, one generation per set of jobs.
#
#   snakemake --cores 2                      the study of config/config.yaml
#   snakemake --cores 2 --config evaluator=surrogate generations=5 population=12 seed=3
#
# The DAG is static: the population size is fixed, so the ids of every
# generation's individuals are known before it is bred, and
# breed(g) <- survive(g-1) <- evaluate(g-1, ...) unrolls over all generations.

import sys
from pathlib import Path

from snakemake.exceptions import WorkflowError
from snakemake.utils import min_version

min_version("9.0")

sys.path.insert(0, str(Path(workflow.basedir) / "workflow"))
from sloshopt.figures.offscreen import check_render_setting
from sloshopt.study.config import ConfigError, StudySettings, validate_config

configfile: Path(workflow.basedir) / "config" / "config.yaml"

try:
    config.update(validate_config(config))
    SETTINGS = StudySettings.from_config(config)
    if workflow.is_main_process:  # not again in every job (a cluster node may lack off-screen OpenGL)
        SETTINGS.check_inputs()
        check_render_setting(SETTINGS.renders)
        print(SETTINGS.summary_line(), file=sys.stderr)
except ConfigError as exc:
    raise WorkflowError(str(exc)) from None

if SETTINGS.evaluator == "cfd":  # fail at once, not as 1800 failed verdicts
    from sloshopt.foam import FoamNotFound, find_openfoam

    try:
        find_openfoam()
    except FoamNotFound as exc:
        raise WorkflowError(f"evaluator: cfd needs OpenFOAM: {exc}") from None


include: "workflow/rules/common.smk"
include: "workflow/rules/breed.smk"
include: "workflow/rules/evaluate.smk"
include: "workflow/rules/reference.smk"
include: "workflow/rules/survive.smk"
include: "workflow/rules/confirm.smk"
include: "workflow/rules/report.smk"


rule all:
    default_target: True
    input:
        rules.pareto.output,
        REPORT_FILES,
        REFERENCE_INPUT,
        # every generation's record, so a deleted one is rebuilt (Snakemake skips missing intermediates otherwise)
        [gen_path(g, name) for g in range(SETTINGS.generations) for name in ("verdicts.csv", "survivors.npz", "summary.json")],
