"""The store of CFD results on a real interFoam run (smoke mesh, the modified sine, default bottle).

One run fills a store in a temporary folder.  The same evaluation again, by the library and by
``sloshopt evaluate``, is a hit: no solver runs and the result is the run's bit for bit (status, H1,
H2, message, the h_max(t) arrays and the series file a job writes).  Against a known result that
dominates the run partway, the hit is stopped where ``first_dominated`` finds the run's own monitors
first dominated, as the run itself would have been.  A changed fill, mesh or code version is a miss:
checked on the keys of written cases, without running them.  One smoke run, about a minute.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import require_interfoam, run_sloshopt
from sloshopt.curves.standard import standard_curve
from sloshopt.evaluators import cfd as cfd_module
from sloshopt.evaluators.base import write_result
from sloshopt.evaluators.cfd import CFDEvaluator, CFDSettings
from sloshopt.evaluators.early_stop import first_dominated
from sloshopt.evaluators.store import STORED_NOTE
from sloshopt.foam import monitor_series
from sloshopt.foam.geometry import DEFAULT_BOTTLE, BottleGeometry

pytestmark = pytest.mark.cfd

T_R = 0.6
COST_FIELDS = {"case_dir", "wall_time_s", "steps", "cpu_s", "stored"}
"""What a hit's result file says differently from its run's: where its case is, that no solver ran, and
the entry it came from."""


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    return tmp_path_factory.mktemp("store")


@pytest.fixture(scope="module")
def evaluator(store, tmp_path_factory):
    require_interfoam()
    settings = CFDSettings(mesh="smoke", t_r=T_R, work_dir=tmp_path_factory.mktemp("cases"), store=store)
    return CFDEvaluator(settings)


@pytest.fixture(scope="module")
def fresh(evaluator):
    """The run that fills the store."""
    result = evaluator.evaluate_one(standard_curve("modified-sine"))
    assert result.ok, result.message
    assert result.info.stored is None and result.info.steps["log.interFoam"] > 0
    return result


def _key(evaluator, tmp_path, name="case"):
    evaluator.write_case(standard_curve("modified-sine"), tmp_path / name)
    return evaluator.store_key(tmp_path / name)


def test_a_hit_is_the_run_bit_for_bit(evaluator, fresh, tmp_path):
    hit = evaluator.evaluate_one(standard_curve("modified-sine"), case_dir=tmp_path / "again")
    key = _key(evaluator, tmp_path)
    assert hit.info.stored == key and evaluator.store.entry(key).is_dir()
    assert hit.info.steps is None and hit.info.wall_time_s == 0.0  # no solver ran
    assert not (tmp_path / "again" / "log.interFoam.gz").exists()
    assert (tmp_path / "again" / STORED_NOTE).read_text().split()[0] == key
    assert (hit.status, hit.H1, hit.H2, hit.message) == (fresh.status, fresh.H1, fresh.H2, fresh.message)
    np.testing.assert_array_equal(hit.t, fresh.t)
    np.testing.assert_array_equal(hit.series, fresh.series)
    written = {}
    for name, r in (("fresh", fresh), ("hit", hit)):
        path = write_result(r, tmp_path / f"{name}.json")
        data = json.loads(path.read_text())
        written[name] = ({k: v for k, v in data.items() if k not in COST_FIELDS | {"series"}}, data["series"])
    assert written["hit"][0] == written["fresh"][0]
    assert (tmp_path / written["hit"][1]).read_bytes() == (tmp_path / written["fresh"][1]).read_bytes()


def test_a_hit_stops_where_the_run_would_have(evaluator, fresh, tmp_path):
    known = [[0.9 * fresh.H1, 0.9 * fresh.H2]]
    mon = monitor_series(fresh.info.case_dir)
    expected = first_dominated(mon.t, mon.h, T_R, np.array(known))
    assert expected is not None and expected.t_s < 1.5
    hit = evaluator.evaluate_one(standard_curve("modified-sine"), case_dir=tmp_path / "stopped", stop_against=known)
    assert hit.status == "stopped" and hit.info.stored
    assert (hit.H1, hit.H2, hit.info.stopped_at_s) == (expected.H1, expected.H2, expected.t_s)
    assert hit.info.stopped_by == known[0] and hit.t[-1] <= expected.t_s + 1e-9
    not_dominating = [[1.05 * fresh.H1, 0.5 * fresh.H2]]
    full = evaluator.evaluate_one(
        standard_curve("modified-sine"), case_dir=tmp_path / "full", stop_against=not_dominating
    )
    assert (full.status, full.H1, full.H2) == (fresh.status, fresh.H1, fresh.H2)


def test_sloshopt_evaluate_takes_the_stored_result(evaluator, fresh, store, tmp_path):
    proc = run_sloshopt(
        "evaluate",
        "modified-sine",
        "--evaluator",
        "cfd",
        "--mesh",
        "smoke",
        "--store",
        str(store),
        "--out",
        str(tmp_path),
    )
    assert proc.returncode == 0, proc.stderr
    assert f"stored  result {_key(evaluator, tmp_path)[:8]} taken from the store {store}: no run" in proc.stdout
    out = json.loads((tmp_path / "modified-sine.json").read_text())
    assert (out["status"], out["H1"], out["H2"]) == (fresh.status, fresh.H1, fresh.H2)


def test_a_changed_fill_mesh_liquid_or_code_misses(evaluator, fresh, tmp_path, monkeypatch):
    from sloshopt.physics.liquid import liquid_from_config

    key = _key(evaluator, tmp_path)
    assert evaluator.store.entry(key).is_dir()
    fill = BottleGeometry.from_dict({**DEFAULT_BOTTLE.as_dict(), "rest_level": 0.0225})
    milk = liquid_from_config("milk")
    changed = {
        "fill": CFDEvaluator(CFDSettings(**{**vars(evaluator.settings), "geometry": fill})),
        "mesh": CFDEvaluator(CFDSettings(**{**vars(evaluator.settings), "mesh": "study"})),
        "liquid": CFDEvaluator(CFDSettings(**{**vars(evaluator.settings), "liquid": milk})),
    }
    keys = {name: _key(ev, tmp_path, name) for name, ev in changed.items()}
    monkeypatch.setattr(cfd_module, "code_version", lambda: "another version of the code")
    keys["code"] = _key(evaluator, tmp_path, "code")
    assert len({key, *keys.values()}) == 5
    assert not any(evaluator.store.entry(k).exists() for k in keys.values())
