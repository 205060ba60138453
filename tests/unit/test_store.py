"""The store of CFD results (``evaluators.store``): entries written whole and atomically, by any number
of writers of one key; keys that change with every file of the case, the code and the settings decided
outside the files; a stored result served by the evaluator instead of a run."""

import json
import multiprocessing
import shutil
from pathlib import Path

import numpy as np
import pytest
from sloshopt.curves.universal import UNIVERSAL_PRESETS, universal_curve
from sloshopt.evaluators import store as store_module
from sloshopt.evaluators.base import Result, RunInfo, Status
from sloshopt.evaluators.cfd import CFDEvaluator, CFDSettings
from sloshopt.evaluators.store import (
    DEFAULT_STORE,
    STORED_NOTE,
    ResultStore,
    case_key,
    code_version,
    storable,
    store_dir,
)
from sloshopt.foam.case import CASE_JSON
from sloshopt.foam.levels import LevelSeries
from sloshopt.study.config import ConfigError, StudySettings

KEY = "ab" + "0" * 62


def _result(scale: float = 1.0) -> Result:
    t = np.linspace(0.0, 1.5, 1501)
    series = scale * np.sin(7.0 * t) ** 2 / 3.0  # values with every digit used: a text round trip would round them
    info = RunInfo(evaluator="cfd", mesh="smoke", cells=7044, wall_time_s=12.5, case_dir="/elsewhere/case")
    return Result(Status.OK, float(series.max()), float(series[600:].max()), "m", t, series, "", info)


def _monitors() -> LevelSeries:
    """h_max at uneven time steps, as the monitors give it: 2 mm sin²(pi t / 2 s), rising to 2 mm at t = 1 s."""
    t = np.cumsum(np.full(700, 1.5 / 700)) ** 1.1
    return LevelSeries(t, 2e-3 * np.sin(np.pi * t / 2) ** 2, {})


def _put(root):
    return ResultStore(Path(root)).put(KEY, _result(), _monitors())


def _get(root):
    stored = ResultStore(Path(root)).get(KEY)
    return None if stored is None else (stored.result.H1, stored.result.series.copy())


def test_an_entry_gives_back_the_result_exactly_with_its_monitors(tmp_path):
    store = ResultStore(tmp_path / "store")
    assert store.get(KEY) is None
    assert store.put(KEY, _result(), _monitors())
    stored = store.get(KEY)
    fresh = _result()
    assert stored.key == KEY and stored.result.status == "ok"
    assert stored.result.H1 == fresh.H1 and stored.result.H2 == fresh.H2
    np.testing.assert_array_equal(stored.result.t, fresh.t)
    np.testing.assert_array_equal(stored.result.series, fresh.series)  # bit for bit, not the CSV's 10 digits
    np.testing.assert_array_equal(stored.monitors.t, _monitors().t)
    np.testing.assert_array_equal(stored.monitors.h, _monitors().h)
    assert store.entry(KEY) == stored.entry == tmp_path / "store" / "ab" / KEY
    assert store.put("cd" + KEY[2:], _result()) and store.get("cd" + KEY[2:]).monitors is None
    assert json.loads((store.entry(KEY) / "result.json").read_text())["series"] == "result.series.csv"


def test_a_write_that_fails_leaves_no_entry_and_no_partial_directory(tmp_path, monkeypatch):
    store = ResultStore(tmp_path / "store")

    def disk_full(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(store_module.np, "savez", disk_full)
    assert not store.put(KEY, _result(), _monitors())
    assert store.get(KEY) is None
    assert list((tmp_path / "store" / "ab").iterdir()) == []


def test_concurrent_writers_of_one_key_all_succeed_and_readers_see_whole_entries(tmp_path):
    root = str(tmp_path / "store")
    ctx = multiprocessing.get_context("fork")
    with ctx.Pool(4) as pool:
        reads = [pool.apply_async(_get, (root,)) for _ in range(4)]
        assert pool.map(_put, [root] * 8) == [True] * 8
        seen = [r.get(timeout=60) for r in reads]
    expected = _result().series
    for read in [*seen, _get(root)]:
        assert read is None or (read[0] == expected.max() and np.array_equal(read[1], expected))
    entries = list((tmp_path / "store" / "ab").iterdir())
    assert [p.name for p in entries] == [KEY]  # no writer's temporary directory is left


def test_only_deterministic_verdicts_are_kept():
    kept = {s for s in Status if storable(Result(s, np.nan, np.nan, "m"))}
    assert kept == {Status.OK, Status.REACHED_TOP, Status.DIVERGED}


def test_store_dir_from_settings_then_environment_then_checkout(tmp_path, monkeypatch):
    monkeypatch.delenv("SLOSHOPT_STORE")
    assert store_dir() == DEFAULT_STORE == Path(__file__).resolve().parents[2] / ".sloshopt-store"
    assert store_dir(path=tmp_path) == tmp_path
    assert store_dir(enabled=False, path=tmp_path) is None
    monkeypatch.setenv("SLOSHOPT_STORE", str(tmp_path / "env"))
    assert store_dir() == tmp_path / "env" and store_dir(path="given") == Path("given")
    monkeypatch.setenv("SLOSHOPT_STORE", "off")
    assert store_dir() is None and store_dir(path="given") == Path("given")


def test_the_store_section_reaches_the_cfd_runs(tmp_path):
    base = {"evaluator": "cfd"}
    assert StudySettings.from_config(base).cfd_settings().store is None  # the suite's SLOSHOPT_STORE=off
    given = StudySettings.from_config({**base, "store": {"path": str(tmp_path)}})
    assert given.cfd_settings().store == tmp_path
    assert given.evaluation().cfd.as_dict()["store"] == str(tmp_path)
    assert StudySettings.from_config({**base, "store": {"path": "x", "enabled": False}}).cfd_settings().store is None
    with pytest.raises(ConfigError, match="paht.*known fields: enabled, path"):
        StudySettings.from_config({**base, "store": {"paht": "x"}})


# -- keys of written cases -------------------------------------------------------------------------


@pytest.fixture
def written(tmp_path):
    """A written smoke case of the modified sine and its evaluator (store in tmp_path)."""
    evaluator = CFDEvaluator(CFDSettings(mesh="smoke", store=tmp_path / "store", work_dir=tmp_path))
    curve = universal_curve(UNIVERSAL_PRESETS["modified-sine"])
    case = tmp_path / "a"
    evaluator.write_case(curve, case)
    return evaluator, curve, case


def test_the_key_is_the_same_for_the_same_case_anywhere(written, tmp_path):
    evaluator, curve, case = written
    evaluator.write_case(curve, tmp_path / "elsewhere" / "b")
    assert evaluator.store_key(case) == evaluator.store_key(tmp_path / "elsewhere" / "b")


def test_the_key_changes_with_every_file_of_the_case(written, tmp_path):
    evaluator, _, case = written
    key = evaluator.store_key(case)
    files = sorted(p for p in case.rglob("*") if p.is_file() and p.name != CASE_JSON)
    assert {"constant/acceleration-terms.dat", "constant/transportProperties", "system/topoSetDict"} <= {
        p.relative_to(case).as_posix() for p in files
    }
    for path in files:
        data = path.read_bytes()
        path.write_bytes(data + b" ")
        assert evaluator.store_key(case) != key, path
        path.write_bytes(data)
    assert evaluator.store_key(case) == key
    (case / "constant" / "extra").write_text("")
    assert evaluator.store_key(case) != key


def test_the_key_leaves_out_the_bottle_files_name_but_not_the_layout(written):
    evaluator, _, case = written
    key = evaluator.store_key(case)
    spec_path = case / CASE_JSON
    data = json.loads(spec_path.read_text())
    spec_path.write_text(json.dumps({**data, "geometry": {**data["geometry"], "profile": "/moved/bottle.csv"}}))
    assert evaluator.store_key(case) == key
    spec_path.write_text(json.dumps({**data, "liquid_volume": data["liquid_volume"] * 1.01}))
    assert evaluator.store_key(case) != key


def test_the_key_changes_with_the_code_and_the_settings_outside_the_files(written):
    evaluator, _, case = written
    outside = {"t_r": 0.6}
    key = case_key(case, outside=outside, code="a")
    assert case_key(case, outside=outside, code="b") != key
    assert case_key(case, outside={"t_r": 0.61}, code="a") != key
    other = CFDEvaluator(CFDSettings(mesh="smoke", store=evaluator.settings.store, t_r=0.61))
    assert other.store_key(case) != evaluator.store_key(case)


def test_the_code_version_is_the_sources(tmp_path):
    src = tmp_path / "sloshopt" / "foam"
    src.mkdir(parents=True)
    (src / "run.py").write_text("MIN_DELTA_T = 2e-6\n")
    before = code_version.__wrapped__((src,))
    assert code_version.__wrapped__((src,)) == before
    (src / "run.py").write_text("MIN_DELTA_T = 3e-6\n")
    assert code_version.__wrapped__((src,)) != before
    assert len(code_version()) == 64


def test_a_stored_result_is_served_without_a_run(written, tmp_path):
    """The evaluator takes the stored result of a written case's key (no OpenFOAM run): the stored
    values exactly, the new case's folder and a note naming the entry."""
    evaluator, curve, case = written
    key = evaluator.store_key(case)
    assert evaluator.store.put(key, _result(), _monitors())
    shutil.rmtree(case)
    r = evaluator.evaluate_one(curve, case_dir=case)
    fresh = _result()
    assert r.status == "ok" and r.H1 == fresh.H1 and r.H2 == fresh.H2
    np.testing.assert_array_equal(r.series, fresh.series)
    assert r.info.stored == key and r.info.case_dir == str(case)
    assert r.info.wall_time_s == 0.0 and r.info.steps is None and r.info.cpu_s is None
    assert r.info.cells == fresh.info.cells
    assert (case / STORED_NOTE).read_text().split() == [key, str(evaluator.store.entry(key))]
    assert not (case / "postProcessing").exists()
    kept = CFDEvaluator(CFDSettings(mesh="smoke", store=tmp_path / "store", keep_time_dirs=True))
    assert kept.store is None  # a run that keeps its fields is always run


def test_a_stored_result_is_stopped_at_its_monitors_first_dominated_step(written):
    """Against a known result, the stop is found on the stored monitors.  h rises monotonically to 2 mm at
    t = 1 s and is 1.31 mm at t_r = 0.6 s, so the known (1, 0.5) mm dominates the running bounds (max h so
    far, max h since t_r) from the first step at or after t_r on, and both bounds are h there."""
    evaluator, curve, case = written
    mon = _monitors()
    assert evaluator.store.put(evaluator.store_key(case), _result(), mon)
    shutil.rmtree(case)
    r = evaluator.evaluate_one(curve, case_dir=case, stop_against=[[1e-3, 0.5e-3]])
    first = int(np.argmax(mon.t >= 0.6))
    assert r.status == "stopped" and r.info.stopped_at_s == mon.t[first] == r.info.last_time_s
    assert r.H1 == r.H2 == mon.h[first]
    assert r.info.stopped_by == [1e-3, 0.5e-3] and r.info.stored and r.t[-1] <= mon.t[first] + 1e-12
    never = evaluator.evaluate_one(curve, case_dir=case.with_name("never"), stop_against=[[1.0, 1.0]])
    assert never.status == "ok" and never.H1 == _result().H1
