# Paths and helpers shared by the study rules.

from sloshopt.study import records, steps

RESULTS = f"results/{SETTINGS.study}"
LAST = SETTINGS.generations - 1


wildcard_constraints:
    gen=r"\d{3}",


def gen_path(gen, name):
    """Path of a file of generation ``gen`` (int or 3-digit string)."""
    return f"{RESULTS}/gen{int(gen):03d}/{name}"


BREEDING = SETTINGS.breeding()  # what seeding, breeding, screening and survival read
EVALUATION = SETTINGS.evaluation()  # what the evaluation steps read: typed, built once, complete
