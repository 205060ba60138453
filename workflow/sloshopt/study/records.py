"""A study's files: where they lie, how they are written (atomically) and read back.

Files between steps (all under ``results/<study>/``):

``seeds.npz`` / ``seeds.csv``
    the initial individuals mutation mixes in (16 standard curves + extras).
``genNNN/population.npz`` / ``population.csv``
    the individuals of generation NNN: ids, samples ``(m, 4, n)``, parents.
``genNNN/verdicts.csv``
    one row per individual: id, status, H1, H2, units, message.
``genNNN/predictions.csv``
    screened studies: the model's predictions for the individuals it picked.
``genNNN/survivors.npz`` / ``survivors.csv``
    the NSGA-II survivors after generation NNN, with F, G, rank, crowding.
``genNNN/summary.json``
    the progress line: evaluations so far, best H1 and H2, hypervolume.
"""

from __future__ import annotations

import csv
import json
import logging
import zipfile
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from ..curves.curve import Curve, read_curve_csv
from ..curves.standard import STANDARD_CURVES, standard_curves
from ..evaluators.base import PointResult, Result, RunInfo

logger = logging.getLogger(__name__)

__all__ = [
    "StudyFileError",
    "write_log",
    "individual_ids",
    "result_json",
    "save_npz",
    "write_csv",
    "float_repr",
    "CURVE_COLUMNS",
    "curve_rows",
    "seed_index",
    "load_seeds",
    "read_seeds",
    "write_population",
    "read_population",
    "PREDICTION_HEADER",
    "read_predictions",
    "VERDICT_HEADER",
    "verdict_header",
    "verdict_row",
    "read_verdicts",
    "seed_result",
]


def write_log(log_path, line: str, echo: bool = False) -> None:
    """Write a step's one-line report to its log (and to stdout when ``echo``).

    The echo is the step's report to the user (a study's progress line), not a diagnostic: it is
    printed as it is, whatever logging is configured."""
    if log_path is not None:
        Path(log_path).write_text(line + "\n")
    logger.info("%s%s", f"{log_path}: " if log_path is not None else "", line)
    if echo:
        print(line, flush=True)


def individual_ids(generation: int, count: int, kind: str = "i") -> list[str]:
    """Ids of generation ``generation``'s ``count`` individuals (kind ``i``) or pool candidates (``p``),
    known before it is bred."""
    return [f"g{generation:03d}-{kind}{k:03d}" for k in range(count)]


class StudyFileError(RuntimeError):
    """A study file cannot be read or written; the message names it and how to recover."""


@contextmanager
def _writing(path: Path):
    """Write through ``path``'s temporary sibling (yielded), renamed over ``path`` only when complete; on any
    error (a full disk) the temporary file is removed and one line names the file."""
    tmp = path.with_name(path.name + (".tmp.npz" if path.suffix == ".npz" else ".tmp"))
    try:
        yield tmp
        tmp.replace(path)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise StudyFileError(f"{path}: cannot write ({exc.strerror or exc}); nothing was left behind") from None
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


@contextmanager
def _reading(path):
    """Turn any failure to read study file ``path`` into one line that names it and the rebuild command."""
    try:
        yield
    except (OSError, ValueError, KeyError, EOFError, csv.Error, zipfile.BadZipFile) as exc:
        raise StudyFileError(
            f"{path}: cannot be read ({type(exc).__name__}: {exc}); rebuild it and what follows "
            f"from it with: snakemake --cores 2 --forcerun {path}"
        ) from None


def result_json(ident: str) -> str:
    """Where an individual's one-job evaluation result lies, relative to ``results/<study>/``."""
    return f"gen{ident[1:4]}/eval/{ident}.json"


def save_npz(path, **arrays) -> None:
    with _writing(Path(path)) as tmp:
        np.savez(tmp, **arrays)


def write_csv(path, header, rows) -> None:
    with _writing(Path(path)) as tmp, tmp.open("w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(header)
        writer.writerows(rows)


def float_repr(x) -> str:
    """A float written so that reading it back gives the same bits."""
    return repr(float(x))


CURVE_COLUMNS = ["min_V", "Vm", "A_max", "A_min", "J_abs_max", "AV_abs_max"]
"""A curve's row in seeds.csv and population.csv: min V (eq 24), peak V, peak A and its most negative
value (signed), peak |J| and peak |A·V|, all dimensionless."""


def curve_rows(ids, samples):
    for ident, s in zip(ids, samples):
        c = Curve(s)
        m = c.maxima()
        yield [
            ident,
            f"{c.check().min_V:.6g}",
            f"{m['Vm']:.6g}",
            f"{m['Am']:.6g}",
            f"{-m['Am-']:.6g}",
            f"{m['Jm']:.6g}",
            f"{m['AVm']:.6g}",
        ]


def seed_index(name: str) -> int:
    """Position of standard curve ``name`` among the seeds (Table I order), so in generation 0."""
    return list(STANDARD_CURVES).index(name)


def load_seeds(extra_seeds, n_points: int) -> tuple[list[str], np.ndarray]:
    """Names and samples ``(K, 4, n)`` of the standard curves plus the extra seed CSVs."""
    curves = standard_curves(n_points) + [read_curve_csv(p, n_points) for p in extra_seeds]
    for c in curves:
        check = c.check()
        if not check.ok:
            raise ValueError(f"seed curve rejected: {'; '.join(check.errors)}")
    return [c.name for c in curves], np.stack([c.samples for c in curves])


def read_seeds(path) -> tuple[np.ndarray, np.ndarray]:
    with _reading(path), np.load(path) as z:
        return z["names"], z["samples"]


def write_population(out_npz, out_csv, ids, samples, parents, draws, **extra) -> None:
    """population.npz (ids, samples, parents, draws and any ``extra`` arrays) and its CSV summary."""
    save_npz(out_npz, ids=np.array(ids), samples=samples, parents=np.array(parents), draws=np.asarray(draws), **extra)
    rows = ([*r[:1], p1, p2, d, *r[1:]] for r, (p1, p2), d in zip(curve_rows(ids, samples), parents, draws))
    write_csv(out_csv, ["id", "parent1", "parent2", "draws", *CURVE_COLUMNS], rows)


def read_population(path) -> dict:
    """The arrays of a population.npz, pool.npz or survivors.npz."""
    with _reading(path), np.load(path) as z:
        return {k: z[k] for k in z.files}


PREDICTION_HEADER = [
    "id",
    "candidate",
    "reason",
    "model",
    "n_train",
    "pred_H1",
    "pred_H2",
    "std_log_H1",
    "std_log_H2",
    "f1_Hz",
]


def read_predictions(path) -> dict[str, dict]:
    """The rows of a predictions.csv by individual id, numbers as floats."""
    with _reading(path), open(path, newline="") as fh:
        return {r["id"]: {**r, **{k: float(r[k]) for k in PREDICTION_HEADER[5:]}} for r in csv.DictReader(fh)}


VERDICT_HEADER = ["id", "status", "H1", "H2", "units", "message", "solver_s", "solved_to_s", "points"]
"""``solver_s``: wall seconds of the CFD solver, ``solved_to_s``: the simulated time it reached
(t_c for a finished run; earlier for a stopped one); both empty for the surrogate.  ``points``:
under an operating envelope, each point's status, H1 and H2 as JSON (``envelope.worst_case``).  Against a
reference (``aggregate: worst_ratio``) one more column, ``aggregates``: both aggregates as JSON (the
absolute worst case beside the worst ratio, ``RunInfo.aggregates``).  When a result was taken from the store of
results, the last column ``stored``: the key of its entry (``RunInfo.stored``)."""


def verdict_header(results: list[Result]) -> list[str]:
    """The columns of a verdicts.csv of ``results``: ``VERDICT_HEADER``, ``aggregates`` when any result
    has both aggregates, ``stored`` when any was taken from the store."""
    return (
        VERDICT_HEADER
        + (["aggregates"] if any(r.info.aggregates for r in results) else [])
        + (["stored"] if any(r.info.stored for r in results) else [])
    )


def verdict_row(ident, r: Result, header: list[str] = VERDICT_HEADER):
    """The verdicts.csv row of ``r`` with the columns of ``header`` (``verdict_header``: the optional
    ``aggregates`` and ``stored`` empty when ``r`` has none)."""
    solver = (r.info.steps or {}).get("log.interFoam")
    solved_to = r.info.last_time_s
    points = r.info.points
    aggregates = [json.dumps(r.info.aggregates, separators=(",", ":")) if r.info.aggregates else ""]
    return [
        ident,
        r.status,
        float_repr(r.H1),
        float_repr(r.H2),
        r.units,
        r.message,
        "" if solver is None else float_repr(solver),
        "" if solved_to is None else float_repr(solved_to),
        "" if not points else json.dumps([p.as_dict() for p in points], separators=(",", ":")),
        *(aggregates if "aggregates" in header else []),
        *([r.info.stored or ""] if "stored" in header else []),
    ]


def read_verdicts(path) -> list[Result]:
    """The rows of a verdicts.csv as Results (ids in ``info.id``; ``info.solver_s``, ``info.solved_to_s``
    as floats and ``info.points``, ``info.aggregates``, ``info.stored`` when given)."""

    def info(r) -> RunInfo:
        return RunInfo(
            id=r["id"],
            solver_s=float(r["solver_s"]) if r.get("solver_s") else None,
            solved_to_s=float(r["solved_to_s"]) if r.get("solved_to_s") else None,
            points=[PointResult.from_dict(p) for p in json.loads(r["points"])] if r.get("points") else None,
            aggregates=json.loads(r["aggregates"]) if r.get("aggregates") else None,
            stored=r.get("stored") or None,
        )

    with _reading(path), open(path, newline="") as fh:
        return [
            Result(
                r["status"],
                float(r["H1"]),
                float(r["H2"]),
                r["units"],
                message=r["message"],
                info=info(r),
            )
            for r in csv.DictReader(fh)
        ]


def seed_result(gen0_population_npz, gen0_verdicts_csv, name: str) -> tuple[str | None, Result | None]:
    """Generation 0's id of the seed curve ``name`` and its result (None for either if not there)."""
    pop = read_population(gen0_population_npz)
    ids = [str(i) for i, (p1, _) in zip(pop["ids"], pop["parents"]) if str(p1) == name]
    if not ids:
        return None, None
    return ids[0], next((r for r in read_verdicts(gen0_verdicts_csv) if r.info.id == ids[0]), None)
