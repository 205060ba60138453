"""A result file's record (``RunInfo``) reads back to the same bytes, an older file's unknown keys included."""

from __future__ import annotations

import json
import math

from sloshopt.evaluators.base import PointResult, Result, RunInfo, Status, read_result, write_result

CFD_INVALID = {
    "status": "invalid",
    "H1": None,
    "H2": None,
    "units": "m",
    "message": "bad: S(1) = -1",
    "evaluator": "cfd",
    "mesh": "smoke",
    "drive": "acceleration",
    "cells": None,
    "wall_time_s": 0.0,
    "case_dir": None,
    "h1_lower_bound": False,
}


def _rewritten(data: dict, tmp_path) -> str:
    path = tmp_path / "old.json"
    path.write_text(json.dumps(data, indent=2) + "\n")
    return write_result(read_result(path), tmp_path / "new.json").read_text(), path.read_text()


def test_a_cfd_record_keeps_its_nulls_and_order(tmp_path):
    new, old = _rewritten(CFD_INVALID, tmp_path)
    assert new == old


def test_a_run_that_ended_early_keeps_its_null_time_and_drift(tmp_path):
    ran = {**CFD_INVALID, "status": "diverged", "cells": 7044, "case_dir": "/c", "dx_m": 0.0025}
    ran |= {"steps": {"log.interFoam": 1.0}, "cpu_s": {"log.interFoam": 1.0}, "last_time_s": None}
    ran |= {"volume_drift": None, "trimmed_bytes": 10}
    new, old = _rewritten(ran, tmp_path)
    assert new == old
    assert math.isnan(read_result(tmp_path / "old.json").info.volume_drift)


def test_an_older_file_keeps_its_unknown_keys_last(tmp_path):
    new, old = _rewritten({**CFD_INVALID, "retired_key": [1, 2]}, tmp_path)
    assert new == old
    assert read_result(tmp_path / "old.json").info.extra == {"retired_key": [1, 2]}


def test_an_envelope_writes_its_points_without_the_runs_own_fields(tmp_path):
    info = RunInfo(
        evaluator="surrogate",
        reading="physical",
        points=[PointResult(0.9, None, "ok", 0.1, 0.05), PointResult(1.1, None, "not run", None, None, "x", 2.0)],
        worst_point={"H1": "tf0.9", "H2": "tf0.9"},
    )
    data = Result(Status.STOPPED, 0.1, 0.05, "rad", info=info).summary()
    assert list(data)[5:] == ["evaluator", "reading", "points", "worst_point"]
    assert data["points"][1] == {
        "t_f_scale": 1.1,
        "rest_level": None,
        "bottle": "x",
        "status": "not run",
        "H1": None,
        "H2": None,
        "saved_s": 2.0,
    }
    new, old = _rewritten(data, tmp_path)
    assert new == old
