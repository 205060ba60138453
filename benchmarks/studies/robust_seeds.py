"""Do seeds from a robust surrogate study start a robust CFD study better than seeds from the design point?

    .venv/bin/python benchmarks/studies/robust_seeds.py [--configfile config/robust.yaml] [--workdir DIR]
        [--out benchmarks/results]

For the study of ``config/config.yaml`` updated by ``--configfile`` (an envelope), the surrogate
seed study runs twice: as the study runs it (worst case over the envelope's points, each
pendulum tuned to its point's bottle and fill) and at the design point alone (``points``
empty).  Each seed, and the modified sine, then runs in interFoam at every point on the loop
mesh, as a loop job runs it (``steps.evaluate_envelope``, two at a time); its worst case is
compared with the modified sine's.  Cases under ``--workdir`` (default a temporary
folder); results cached there as JSON, so a rerun only runs what is missing.

Writes ``robust_seeds.csv``: one row per curve (``kind`` robust, design or reference), its
objectives in its surrogate study (rad: the worst case over the points for ``robust``, the
design point's for ``design``), its CFD worst case (mm), against the modified sine's, and
each point's H1, H2 (mm).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/common.py
from common import RESULTS, ROOT, study_settings, write_rows  # noqa: E402


def seed_curves(settings, work: Path) -> list[tuple[str, str, object, tuple]]:
    """(kind, name, Curve, pendulum worst case (H1, H2) rad) of both seed studies' seeds."""
    import numpy as np
    from sloshopt.curves.curve import Curve
    from sloshopt.study.surrogate_seeds import seeds_step

    robust = settings.surrogate_seeding()
    out = []
    for kind, seeding in (("robust", robust), ("design", robust._replace(points=()))):
        d = work / f"seeds-{kind}"
        seeds_step(
            seeding, list(settings.extra_seeds), settings.n_points, d / "s.npz", d / "s.csv", d / "curves", d / "s.log"
        )
        got = np.load(d / "s.npz")
        out += [
            (kind, str(n), Curve(x, f"{kind}-{n}"), tuple(map(float, f)))
            for n, x, f in zip(got["names"], got["samples"], got["F"])
        ]
    return out


def cfd_worst_case(settings, curve, case_dir: Path):
    """The curve's worst case over the envelope on the loop mesh (``evaluate_envelope``, no early stopping),
    cached as ``case_dir``.json."""
    from sloshopt.evaluators.base import read_result, write_result
    from sloshopt.study.steps import evaluate_envelope

    path = case_dir.with_suffix(".json")
    if not path.exists():
        write_result(evaluate_envelope(settings.evaluation(), curve, case_dir, None), path)
    return read_result(path)


def main(argv=None) -> int:
    from sloshopt.curves.standard import standard_curve

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--configfile", type=Path, default=ROOT / "config" / "robust.yaml")
    ap.add_argument("--workdir", type=Path, default=None, help="cases and cached results (default: a temporary folder)")
    ap.add_argument("--out", type=Path, default=RESULTS)
    args = ap.parse_args(argv)
    settings = study_settings(args.configfile)
    if not settings.envelope:
        raise SystemExit(f"{args.configfile}: no envelope, nothing robust to seed")
    work = args.workdir or Path(tempfile.mkdtemp(prefix="robust-seeds-"))
    curves = seed_curves(settings, work) + [("reference", "modified-sine", standard_curve("modified-sine"), ("", ""))]
    with ThreadPoolExecutor(2) as pool:
        results = list(pool.map(lambda c: cfd_worst_case(settings, c[2], work / "runs" / f"{c[0]}-{c[1]}"), curves))
    labels = [p.label for p in settings.envelope]
    ms = results[-1]
    columns = [
        "kind",
        "seed",
        "pendulum_H1_rad",
        "pendulum_H2_rad",
        "status",
        "H1_mm",
        "H2_mm",
        "H1_vs_ms",
        "H2_vs_ms",
        "dominates_ms",
    ] + [f"{label}_{k}_mm" for label in labels for k in ("H1", "H2")]
    rows = []
    for (kind, name, _, pend), r in zip(curves, results):
        per_point = [f"{1e3 * v:.2f}" if v is not None else "" for q in r.info.points for v in (q.H1, q.H2)]
        rows.append(
            [
                kind,
                name,
                *(f"{v:.4f}" if v != "" else "" for v in pend),
                str(r.status),
                f"{1e3 * r.H1:.2f}",
                f"{1e3 * r.H2:.2f}",
                f"{r.H1 / ms.H1 - 1:+.3f}",
                f"{r.H2 / ms.H2 - 1:+.3f}",
                r.H1 < ms.H1 and r.H2 < ms.H2,
            ]
            + per_point
        )
        print(kind, name, r.status, f"{1e3 * r.H1:.2f} / {1e3 * r.H2:.2f} mm", flush=True)
    write_rows(args.out / "robust_seeds.csv", columns, rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
