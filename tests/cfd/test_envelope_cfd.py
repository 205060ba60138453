"""The operating envelope on real interFoam runs (smoke mesh, the modified sine, default bottle).

Two index times (t_f x 0.9 and x 1.1) in one loop job (``evaluate_one_step``): each point
runs in its own case, and the curve's H1, H2 are the maxima of the points' results, which
equal the same curve run at each point by hand (``CFDEvaluator`` with the motion shifted:
the solver is deterministic).  Against a known result that dominates the fast point's
values, the slow point is never run and the curve is ``stopped``.  With ``bottles``, each point
runs in its own bottle: the default bottle's point equals the run by hand above, the tall
neck's equals that bottle run by hand.  Seven smoke runs, about two and a half minutes.
"""

from __future__ import annotations

import csv

import pytest
from conftest import require_interfoam
from sloshopt.curves.standard import standard_curve
from sloshopt.evaluators.base import read_result
from sloshopt.evaluators.cfd import CFDEvaluator, CFDSettings
from sloshopt.foam.geometry import read_profile
from sloshopt.physics.motion import MotionParams
from sloshopt.study.config import SCHEMA_PATH, StudySettings
from sloshopt.study.records import save_npz
from sloshopt.study.steps import evaluate_one_step

pytestmark = pytest.mark.cfd

SCALES = (0.9, 1.1)
TALL = {"profile": str(SCHEMA_PATH.parents[2] / "cases" / "profiles" / "tall_neck.csv"), "rest_level": 0.03}


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    require_interfoam()
    work = tmp_path_factory.mktemp("envelope")
    settings = StudySettings.from_config(
        {"evaluator": "cfd", "cfd": {"mesh": "smoke"}, "envelope": {"t_f_scale": list(SCALES)}}
    )
    pop = work / "population.npz"
    ms = standard_curve("modified-sine")
    save_npz(pop, ids=["g001-i000"], samples=ms.samples[None], parents=[["modified-sine", ""]], draws=[0])
    return settings, pop, work


def _by_hand(settings, scale, work, index, **bottle):
    """The modified sine at ``scale`` x t_f, run directly: t_f scaled, t_c - t_f and t_r - t_f kept."""
    m = settings.motion
    t_f = scale * m.t_f
    motion = MotionParams(R_w=m.R_w, theta_f=m.theta_f, t_f=t_f, t_c=m.t_c - m.t_f + t_f, tau=m.tau)
    ev = CFDEvaluator(
        CFDSettings(mesh="smoke", motion=motion, t_r=settings.t_r - m.t_f + t_f, work_dir=work / "by_hand", **bottle)
    )
    r = ev.evaluate_one(standard_curve("modified-sine"), index=index)
    assert r.ok, r.message
    return r


@pytest.fixture(scope="module")
def by_hand(study):
    """The modified sine at each index time, run directly, in the default bottle."""
    settings, _, work = study
    return [_by_hand(settings, s, work, k) for k, s in enumerate(SCALES)]


def test_the_curve_is_judged_by_its_worst_point(study, by_hand):
    settings, pop, work = study
    out = work / "eval" / "g001-i000.json"
    out.parent.mkdir()
    evaluate_one_step(settings.evaluation(), pop, "g001-i000", out)
    r = read_result(out)
    assert r.status == "ok", r.message
    assert r.H1 == max(p.H1 for p in by_hand) and r.H2 == max(p.H2 for p in by_hand)
    assert [(p.t_f_scale, p.H1, p.H2) for p in r.info.points] == [(s, p.H1, p.H2) for s, p in zip(SCALES, by_hand)]
    assert by_hand[0].H1 > by_hand[1].H1  # the faster move sloshes more (else the points would not differ)
    for s in SCALES:  # one case per point
        assert (out.with_suffix(".case") / f"tf{s:g}").is_dir()


def test_points_left_when_the_curve_is_dominated_are_not_run(study, by_hand, tmp_path):
    settings, pop, work = study
    fast = by_hand[0]
    known = tmp_path / "verdicts.csv"  # an earlier generation with a result that dominates the fast point
    with known.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["id", "status", "H1", "H2", "units", "message", "solver_s", "solved_to_s", "points"])
        w.writerow(["g000-i000", "ok", 0.95 * fast.H1, 0.95 * fast.H2, "m", "", "", "", ""])
    out = tmp_path / "g001-i000.json"
    evaluate_one_step(settings.evaluation(), pop, "g001-i000", out, [known])
    r = read_result(out)
    assert r.status == "stopped", r.message
    statuses = {p.t_f_scale: p.status for p in r.info.points}
    assert statuses[1.1] == "not run" and statuses[0.9] in ("ok", "stopped")
    assert r.H1 <= fast.H1 and r.H2 <= fast.H2  # lower bounds of the worst case
    assert not (out.with_suffix(".case") / "tf1.1").exists()


def test_each_bottle_point_runs_in_its_bottle(study, by_hand, tmp_path):
    settings, pop, work = study
    bottles = StudySettings.from_config(
        {
            "evaluator": "cfd",
            "cfd": {"mesh": "smoke"},
            "envelope": {"t_f_scale": [1.1], "bottles": {"default": {}, "tall": TALL}},
        }
    )
    bottles.check_inputs()
    tall = _by_hand(settings, 1.1, tmp_path, 0, geometry=read_profile(TALL["profile"], TALL["rest_level"]))
    out = tmp_path / "g001-i000.json"
    evaluate_one_step(bottles.evaluation(), pop, "g001-i000", out)
    r = read_result(out)
    assert r.status == "ok", r.message
    assert [(p.bottle, p.H1, p.H2) for p in r.info.points] == [
        ("default", by_hand[1].H1, by_hand[1].H2),
        ("tall", tall.H1, tall.H2),
    ]
    assert (r.H1, r.H2) == (max(by_hand[1].H1, tall.H1), max(by_hand[1].H2, tall.H2))
    assert tall.H1 != by_hand[1].H1  # the bottles differ in what they do
    for label in ("tf1.1-default", "tf1.1-tall"):
        assert (out.with_suffix(".case") / label).is_dir()
