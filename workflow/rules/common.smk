# Paths and helpers shared by the study rules.

from sloshopt.study import records, steps

RESULTS = f"results/{SETTINGS.study}"
LAST = SETTINGS.generations - 1


wildcard_constraints:
    gen=r"\d{3}",


def gen_path(gen, name):
    """Path of a file of generation ``gen`` (int or 3-digit string)."""
    return f"{RESULTS}/gen{int(gen):03d}/{name}"


# The settings records passed as params are NamedTuples. Snakemake compares builtin params (a tuple
# among them) between runs by their repr, so a changed setting reruns the steps that read it.
BREEDING = SETTINGS.breeding()  # what seeding, breeding, screening and survival read
EVALUATION = SETTINGS.evaluation()  # what the evaluation steps read: typed, built once, complete
# envelope.aggregate = worst_ratio: the reference's values at every point (rules/reference.smk), an input of
# every evaluation of the loop, which divides by them; empty otherwise.
REFERENCE_CSV = f"{RESULTS}/reference.csv"
REFERENCE_INPUT = [REFERENCE_CSV] if SETTINGS.reference_curve else []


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
        seeds=input.seeds,
        survivors=input.survivors,
        populations=list(input.populations),
        verdicts=list(input.verdicts),
        population=output.population,
        population_csv=output.population_csv,
        predictions=output.predictions,
        reference=(input.reference or [None])[0],
    )
