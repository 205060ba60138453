# Paths and helpers shared by the study rules.

from sloshopt.optimize.optimum import check_optimum_config
from sloshopt.study import records, steps
from sloshopt.study.config import Breeding
from sloshopt.study.evaluation import Evaluation
from sloshopt.study.settings import ConfirmSettings

RESULTS = f"results/{SETTINGS.study}"
LAST = SETTINGS.generations - 1


wildcard_constraints:
    gen=r"\d{3}",


def gen_path(gen, name):
    """Path of a file of generation ``gen`` (int or 3-digit string)."""
    return f"{RESULTS}/gen{int(gen):03d}/{name}"


# Settings pass into a rule's params as plain data (``as_dict``): Snakemake compares only builtin
# values between runs, so a changed setting reruns the step; the run block (or the script) rebuilds
# the typed record with ``from_dict``.
BREEDING = SETTINGS.breeding().as_dict()  # what seeding, breeding, screening and survival read
EVALUATION = SETTINGS.evaluation().as_dict()  # what the evaluation steps read: complete


# The files of a rule whose step reads them as a record, mapped by name.


def survive_files(input, output):
    """The survive rule's files, by name, as the step reads them."""
    return steps.SurviveFiles(
        population=input.population,
        verdicts=input.verdicts,
        previous=(input.previous or [None])[0],
        predictions=(input.predictions or [None])[0],
        survivors=output.survivors,
        survivors_csv=output.survivors_csv,
        summary=output.summary,
    )


def screen_files(input, output):
    """The screen rule's files, by name, as the step reads them."""
    return steps.ScreenFiles(
        pool=input.pool,
        survivors=input.survivors,
        populations=list(input.populations),
        verdicts=list(input.verdicts),
        population=output.population,
        population_csv=output.population_csv,
        predictions=output.predictions,
    )
