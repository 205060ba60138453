"""The optimum rule against the best standard curve (``min_H2_vs_best_standard``): which standard curve is the
best on the loop mesh, which curves the confirmation runs, and which confirmed curve the rule picks, all on
hand-built tables whose answer is read off by hand."""

import csv
import json

import numpy as np
import pytest
from sloshopt.curves.standard import standard_curves
from sloshopt.optimize.optimum import BestStandard, OptimumError, check_optimum_config, choose_optimum, optimum_step
from sloshopt.study.config import StudySettings
from sloshopt.study.confirm import (
    H1_SLACK,
    LoopValues,
    SelectFiles,
    best_standard,
    best_standard_name,
    report_optimum_step,
    select_step,
    slot_ids,
    standard_slot_curve,
    table_step,
    winning_picks,
)
from sloshopt.study.records import VERDICT_HEADER, read_population, save_npz, write_population
from sloshopt.study.settings import ConfirmSettings

RULE = "min_H2_vs_best_standard"


# -- the best standard curve on the loop mesh -------------------------------------------------------------------


def loop(**values):
    """name -> LoopValues from name=(H1, H2); ids g000-i<k> in the order given."""
    return {n.replace("_", "-"): LoopValues(f"g000-i{k:03d}", *v) for k, (n, v) in enumerate(values.items())}


def test_the_best_standard_curve_is_the_least_H2_no_higher_in_H1_than_the_modified_sine():
    values = loop(modified_sine=(20.0, 8.0), gutman_f3=(18.0, 5.0), poly5=(19.0, 5.0), ferguson_iv=(22.0, 3.0))
    # ferguson-iv has the least H2 but more H1 than the modified sine; gutman-f3 and poly5 tie in H2: less H1
    assert best_standard_name(values) == "gutman-f3"
    assert standard_slot_curve(values) == "gutman-f3"  # the slot confirms the best one itself
    assert best_standard_name({k: v for k, v in values.items() if k != "modified-sine"}) is None


def test_when_the_modified_sine_is_best_the_slot_confirms_the_next_best_standard_curve():
    values = loop(modified_sine=(20.0, 3.0), gutman_f3=(18.0, 5.0), cycloidal=(21.0, 1.0), poly5=(19.5, 4.0))
    assert best_standard_name(values) == "modified-sine"
    assert standard_slot_curve(values) == "poly5"  # not the modified sine twice: the best of the others
    alone = loop(modified_sine=(20.0, 3.0), cycloidal=(21.0, 1.0), gutman_f5=(25.0, 0.5))
    assert standard_slot_curve(alone) == "gutman-f5"  # none as low in H1: the other of least H2
    assert standard_slot_curve(loop(modified_sine=(20.0, 3.0))) == "cubic"  # none measured: Table I's first


# -- the rule on hand-built fronts and confirmed tables ---------------------------------------------------------


def test_the_rule_keeps_the_margin_where_it_can_then_the_best_standard_bound():
    F = np.array([[14.0, 3.5], [15.0, 3.0], [15.5, 2.0], [17.0, 1.0]])
    # modified sine H1 20: margin bound 15; best standard H1 16
    assert choose_optimum(F, RULE, reference_H1=20.0, standard_H1=16.0) == 1  # least H2 of H1 <= 15
    assert choose_optimum(F, RULE, reference_H1=18.0, standard_H1=16.0) == 2  # none <= 13.5: least H2 of H1 <= 16
    assert choose_optimum(F, RULE, reference_H1=20.0, standard_H1=14.5) == 0  # both bounds: H1 <= 14.5
    assert choose_optimum(F, RULE, reference_H1=None, standard_H1=16.0) == 2  # no modified sine: no margin
    # the margin is kept where its least H2 is a clear win: 30 % below the best standard curve's H2
    assert choose_optimum(F, RULE, reference_H1=20.0, standard_H1=16.0, standard_H2=5.0) == 1  # 3.0 <= 3.5
    assert choose_optimum(F, RULE, reference_H1=20.0, standard_H1=16.0, standard_H2=4.0) == 2  # 3.0 > 2.8 >= 2.0
    assert choose_optimum(F, RULE, reference_H1=20.0, standard_H1=16.0, standard_H2=2.5) == 1  # none <= 1.75
    assert choose_optimum(F, RULE, reference_H1=20.0, standard_H1=16.0, standard_H2=4.0, H2_margin=0.0) == 1
    with pytest.raises(OptimumError, match="best standard curve's H1 13.*least H1 = 14"):
        choose_optimum(F, RULE, reference_H1=20.0, standard_H1=13.0)
    with pytest.raises(OptimumError, match="needs the best standard curve's H1"):
        choose_optimum(F, RULE, reference_H1=20.0)
    rule = check_optimum_config({"rule": RULE})
    assert rule.needs_reference and rule.needs_best_standard and rule.bound(20.0) == 15.0
    assert rule.h2_bar(4.0) == pytest.approx(2.8) and rule.h2_bar(None) == np.inf
    assert check_optimum_config(rule.as_dict()) == rule and rule.as_dict()["H2_margin"] == 0.3
    for bad in (1.0, -0.1, True, "0.3"):
        with pytest.raises(OptimumError, match="'optimum.H2_margin'.*allowed: a fraction in"):
            check_optimum_config({"rule": RULE, "H2_margin": bad})
    assert rule.screening_rule == check_optimum_config({"rule": "min_H2_with_H1_margin"})


def confirmed_table(tmp_path, curves, *, ms=(20.0, 8.0), standard=(16.0, 4.0), standard_status="ok"):
    """A confirmed.csv of Pareto slots ``curves`` [(H1, H2)], the modified sine and the standard slot (metres),
    and a history.csv."""
    header = ["slot", "id", "status", "loop_H1", "loop_H2", "H1", "H2", "units", "curve_csv", "result_json"]
    rows = [
        [f"c{k:02d}", f"g008-i{k:03d}", "ok", 0, 0, h1, h2, "m", f"confirm/curves/c{k:02d}.csv", ""]
        for k, (h1, h2) in enumerate(curves)
    ]
    rows += [["modified-sine", "g000-i006", "ok", 0, 0, *ms, "m", "", ""]]
    rows += [["standard", "g000-i003", standard_status, 0, 0, *standard, "m", "", ""]]
    path = tmp_path / "confirmed.csv"
    with open(path, "w", newline="") as fh:
        csv.writer(fh).writerows([header, *rows])
    (tmp_path / "history.csv").write_text("generation,units\n0,m\n")
    return path


def pick(tmp_path, confirmed, slot="standard", name="gutman-f3"):
    best = BestStandard(name, "g000-i003", 15.0, 4.5, str(confirmed), slot)
    return optimum_step(
        {"rule": RULE},
        confirmed,
        tmp_path / "history.csv",
        tmp_path / "o.json",
        tmp_path / "o.log",
        confirmed,
        "modified-sine",
        best,
    )


def test_confirmed_pick_meets_the_margin_when_a_curve_reaches_it(tmp_path):
    table = confirmed_table(tmp_path, [(14.0, 3.5), (15.0, 3.0), (15.5, 2.0), (17.0, 1.0)], standard=(16.0, 5.0))
    opt = pick(tmp_path, table)
    assert (opt["slot"], opt["met"], opt["within_best_standard"], opt["H1_bound"]) == ("c01", True, True, 15.0)
    assert opt["best_standard"] == {
        "name": "gutman-f3",
        "id": "g000-i003",
        "row": "standard",
        "H1": 16.0,
        "H2": 5.0,
        "loop_H1": 15.0,
        "loop_H2": 4.5,
    }
    assert opt["bounds"] == {"H1_margin": 15.0, "best_standard": 16.0, "H2_margin": pytest.approx(3.5)}
    assert opt["reference_H1"] == 20.0 and opt["H2_margin"] == 0.3
    assert opt["rule"] == RULE and opt["note"] == ""
    assert "best standard curve's (gutman-f3: 16 m)" in opt["description"] and "25% below" in opt["description"]
    assert json.loads((tmp_path / "o.json").read_text()) == opt


def test_confirmed_pick_drops_the_margin_when_it_costs_the_clear_win_in_H2(tmp_path):
    """gutman-f3 16 / 4: within the margin (H1 <= 15) the least H2 is 3.0, not 30 % below 4 (2.8); within
    gutman-f3's H1, 15.5 / 2.0 is."""
    table = confirmed_table(tmp_path, [(14.0, 3.5), (15.0, 3.0), (15.5, 2.0), (17.0, 1.0)])
    opt = pick(tmp_path, table)
    assert (opt["slot"], opt["met"], opt["within_best_standard"], opt["H1_bound"]) == ("c02", False, True, 16.0)
    assert "H1 <= 16 m (gutman-f3's) is taken" in opt["note"]
    assert "the least H2 that keeps the modified sine's margin (H1 <= 15 m), 3 m, is not 30% below" in opt["note"]
    assert "30% below the best standard curve's (H2 <= 2.8 m)" in opt["description"]


def test_confirmed_pick_within_the_best_standard_when_the_margin_is_out_of_reach(tmp_path):
    table = confirmed_table(tmp_path, [(15.5, 2.0), (16.0, 1.5), (17.0, 1.0)])
    opt = pick(tmp_path, table)
    assert (opt["slot"], opt["met"], opt["within_best_standard"], opt["H1_bound"]) == ("c01", False, True, 16.0)
    assert "H1 <= 16 m (gutman-f3's) is taken" in opt["note"] and "H1 <= 15 m" in opt["note"]
    assert opt["note"] in (tmp_path / "o.log").read_text()


def test_confirmed_pick_falls_back_to_the_least_H1_when_none_is_within_the_best_standard(tmp_path):
    table = confirmed_table(tmp_path, [(17.0, 1.0), (18.0, 0.5)])
    opt = pick(tmp_path, table)
    assert (opt["slot"], opt["met"], opt["within_best_standard"]) == ("c00", False, False)
    assert "no Pareto point has H1 <= 16 m (the best standard curve gutman-f3's): the least H1 (17)" in opt["note"]


def test_best_standard_is_the_modified_sine(tmp_path):
    table = confirmed_table(tmp_path, [(16.0, 2.0), (19.0, 1.0), (21.0, 0.5)])
    opt = pick(tmp_path, table, slot="modified-sine", name="modified-sine")
    # the bound is the modified sine's own H1 (20); none reaches 15
    assert (opt["slot"], opt["met"], opt["bounds"]["best_standard"]) == ("c01", False, 20.0)
    table = confirmed_table(tmp_path, [(14.0, 3.0), (19.0, 1.0)])
    assert pick(tmp_path, table, slot="modified-sine", name="modified-sine")["slot"] == "c00"


def test_without_a_measured_best_standard_the_margin_rule_alone(tmp_path):
    table = confirmed_table(tmp_path, [(14.0, 3.5), (15.5, 2.0)], standard=("nan", "nan"), standard_status="failed")
    opt = pick(tmp_path, table)
    assert (opt["slot"], opt["met"]) == ("c00", True)
    assert opt["best_standard"]["H1"] is None and opt["bounds"]["best_standard"] is None
    assert "no measured best standard curve" in opt["note"]


def test_the_rule_reads_the_zero_step_values_when_every_row_has_them(tmp_path):
    table = confirmed_table(tmp_path, [(14.0, 3.5), (15.0, 3.0)])
    with open(table, newline="") as fh:
        rows = list(csv.reader(fh))
    rows[0] += ["H1_extrapolated", "H2_extrapolated", "H1_u", "H2_u"]
    zero = {"c00": (14.0, 2.0), "c01": (15.0, 3.0), "modified-sine": (20.0, 8.0), "standard": (14.5, 4.0)}
    for r in rows[1:]:
        r += [*zero[r[0]], 0.1, 0.1]
    with open(table, "w", newline="") as fh:
        csv.writer(fh).writerows(rows)
    opt = pick(tmp_path, table)
    # at zero step the best standard's H1 is 14.5, so c01 (15) is out; as run c01 would win
    assert (opt["slot"], opt["values"], opt["bounds"]["best_standard"]) == ("c00", "extrapolated", 14.5)


# -- the curves the confirmation runs ---------------------------------------------------------------------------


def test_confirmation_takes_the_least_H2_end_and_the_curves_beating_the_best_standard_in_both():
    h1 = np.arange(1.0, 11.0)
    F = np.vstack([np.column_stack([h1, 11 - h1]), [[6.5, 5.5], [5.5, 5.2]]])  # front of 10, then 2 dominated
    G, rank = np.zeros((12, 3)), np.array([0] * 10 + [1, 1])
    G[11, 2] = 1.0  # row 11 is infeasible
    standard = (7.5, 6.5)  # beaten in both by rows 4, 5, 6 (H1 5, 6, 7) and the dominated row 10
    picks = winning_picks(F, G, rank, 5, standard=standard)
    assert sorted(picks) == [4, 5, 6, 9, 10]  # the least-H2 end (9), every curve beating it; never row 11
    assert list(picks) == sorted(picks, key=lambda k: F[k, 0])
    # a budget of 3: the end, then within the margin (H1 <= 1.05 x 5) first, then the least H2 on the front
    assert list(winning_picks(F, G, rank, 3, standard=standard, margin_bound=5.0)) == [4, 6, 9]
    # the rule's own loop pick comes right after the end
    assert list(winning_picks(F, G, rank, 3, standard=standard, margin_bound=5.0, must=0)) == [0, 4, 9]
    # a budget larger than the winners: filled up along the front, each curve once
    picks = winning_picks(F, G, rank, 8, standard=standard)
    assert len(set(picks)) == 8 and {4, 5, 6, 9, 10} <= set(picks) and 11 not in picks
    # none beats the standard: the end and the spread
    assert 9 in winning_picks(F, G, rank, 4, standard=(0.5, 0.5))
    assert H1_SLACK == pytest.approx(0.05)


def loop_study(tmp_path, gen0_size: int = 16) -> tuple[SelectFiles, list[str], np.ndarray]:
    """A study's files for the confirmation's selection: generation 0 = the first ``gen0_size`` standard curves,
    the modified sine (No. 7) at 20 / 8 and gutman-f3 (No. 4) at 18 / 5, the others 30 / 30 (mm); ten survivors
    on a front H1 10 .. 19, H2 10 .. 1.  The files, the standard curves' names and samples."""
    curves = standard_curves(64)
    names = [c.name for c in curves]
    samples = np.stack([c.samples for c in curves])
    save_npz(tmp_path / "seeds.npz", names=np.array(names), samples=samples)
    loop_values = {n: (30.0, 30.0) for n in names} | {"modified-sine": (20.0, 8.0), "gutman-f3": (18.0, 5.0)}
    ids, gen0 = [f"g000-i{k:03d}" for k in range(gen0_size)], names[:gen0_size]
    write_population(
        tmp_path / "p0.npz", tmp_path / "p0.csv", ids, samples[:gen0_size], [(n, "") for n in gen0], [0] * gen0_size
    )
    with open(tmp_path / "v0.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(VERDICT_HEADER)
        w.writerows([i, "ok", *loop_values[n], "m", "", "", "", ""] for i, n in zip(ids, gen0))
    h1 = np.arange(10.0, 20.0)
    F = np.column_stack([h1, 20 - h1])  # H2 10 .. 1; beating gutman-f3 (18 / 5) in both: H1 16, 17 (H2 4, 3)
    save_npz(
        tmp_path / "surv.npz",
        ids=np.array([f"g008-i{k:03d}" for k in range(10)]),
        samples=samples[:10],
        F=F,
        G=np.zeros((10, 3)),
        stopped=np.zeros(10, bool),
        rank=np.zeros(10, int),
    )
    files = SelectFiles(
        tmp_path / "surv.npz",
        tmp_path / "seeds.npz",
        tmp_path / "p0.npz",
        tmp_path / "v0.csv",
        npz=tmp_path / "c.npz",
        csv=tmp_path / "c.csv",
        curves=tmp_path / "curves",
    )
    return files, names, samples


def test_select_step_confirms_the_best_standard_curve_beside_the_modified_sine(tmp_path):
    files, names, samples = loop_study(tmp_path)
    rule = check_optimum_config({"rule": RULE})
    select_step(ConfirmSettings(mesh="study", count=4), rule, files, log=tmp_path / "select.log")
    pop = read_population(tmp_path / "c.npz")
    assert list(pop["ids"]) == slot_ids(4, standard=True) == ["c00", "c01", "c02", "c03", "modified-sine", "standard"]
    # the two curves beating gutman-f3 (H1 16, 17), the rule's loop pick (within the margin, H1 <= 0.75 x 20
    # = 15, the least H2 is 5: not 30 % below gutman-f3's 5; within its H1 18, H2 2 is) and the least-H2 end
    # (H1 19), by H1; then the modified sine and gutman-f3 (No. 4)
    sources = ["g008-i006", "g008-i007", "g008-i008", "g008-i009", "g000-i006", "g000-i003"]
    assert [str(p) for p in pop["parents"][:, 0]] == sources
    assert np.array_equal(pop["samples"][5], samples[names.index("gutman-f3")])
    assert pop["loop_F"][4:].tolist() == [[20.0, 8.0], [18.0, 5.0]]
    assert "best standard curve on the loop mesh: gutman-f3 g000-i003" in (tmp_path / "select.log").read_text()
    # the confirmed table: the standard curves' rows are never candidates; the rule reads the standard slot
    confirmed = [(16.0, 5.5), (16.5, 4.5), (17.5, 2.5), (19.5, 0.8), (21.0, 9.0), (17.0, 5.5)]
    with open(tmp_path / "cv.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(VERDICT_HEADER)
        w.writerows([s, "ok", *v, "m", "", "", "", ""] for s, v in zip(pop["ids"], confirmed))
    confirm = ConfirmSettings(mesh="study", count=4, step_ratio=1)
    rows = table_step(confirm, tmp_path / "c.npz", tmp_path / "cv.csv", tmp_path / "confirmed.csv")
    assert [r["curve_csv"] == "" for r in rows] == [False] * 4 + [True, True]
    table = tmp_path / "confirmed.csv"
    best = best_standard(tmp_path / "p0.npz", tmp_path / "v0.csv", confirmed_csv=table)
    assert best == BestStandard("gutman-f3", "g000-i003", 18.0, 5.0, str(table), "standard")
    (tmp_path / "history.csv").write_text("generation,units\n0,m\n")
    opt = report_optimum_step(
        {"rule": RULE},
        table,
        tmp_path / "history.csv",
        tmp_path / "o.json",
        reference=[table],
        standard=[tmp_path / "p0.npz", tmp_path / "v0.csv", table],
    )
    # the margin, 0.75 x 21 = 15.75, is out of reach; H1 <= 17 (gutman-f3 confirmed): c00 16.0 / 5.5 and
    # c01 16.5 / 4.5, so c01
    assert (opt["slot"], opt["met"], opt["within_best_standard"]) == ("c01", False, True)
    loop_only = best_standard(tmp_path / "p0.npz", tmp_path / "v0.csv")
    assert (loop_only.table_csv, loop_only.row) == (str(tmp_path / "v0.csv"), "g000-i003")


def test_without_the_modified_sine_in_generation_0_no_standard_slot(tmp_path):
    files, _, _ = loop_study(tmp_path, gen0_size=6)  # a population of 6: no modified sine to measure against
    select_step(ConfirmSettings(mesh="study", count=4), check_optimum_config({"rule": RULE}), files)
    assert (
        list(read_population(tmp_path / "c.npz")["ids"]) == slot_ids(4) == ["c00", "c01", "c02", "c03", "modified-sine"]
    )
    assert best_standard(tmp_path / "p0.npz", tmp_path / "v0.csv") is None


def test_the_budget_counts_the_best_standard_curve():
    base = {"evaluator": "cfd", "confirm": {"mesh": "study", "count": 6}}
    assert StudySettings.from_config({**base, "optimum": {"rule": RULE}}).confirm_budget == 2 * 8
    assert StudySettings.from_config({**base, "optimum": {"rule": "min_H2_with_H1_margin"}}).confirm_budget == 2 * 7
    # a generation 0 without the modified sine (No. 7) has no best standard curve to confirm
    small = {**base, "population": 6, "confirm": {"mesh": "study", "count": 6}, "optimum": {"rule": RULE}}
    assert StudySettings.from_config(small).confirm_budget == 2 * 7


def test_without_the_modified_sine_or_a_best_standard_the_knee(tmp_path):
    table = confirmed_table(tmp_path, [(1.0, 1.0), (1.2, 0.2), (2.0, 0.1), (3.0, 0.0)])
    opt = optimum_step({"rule": RULE}, table, tmp_path / "history.csv", tmp_path / "o.json")
    assert (opt["slot"], opt["met"], opt["best_standard"]) == ("c01", False, None)  # the knee of this front
    assert "no measured best standard curve" in opt["note"] and "the knee is taken" in opt["note"]
