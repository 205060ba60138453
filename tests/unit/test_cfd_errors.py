"""How the CFD evaluator reports what goes wrong, without running OpenFOAM (``run_case`` is replaced).

An unexpected error (a bug) is a ``failed`` verdict that keeps its traceback, in the case's
``log.sloshopt`` and the module's logger; an expected one (a timeout) keeps its own message.
"""

from __future__ import annotations

import logging
from pathlib import Path

from sloshopt.curves.standard import standard_curve
from sloshopt.evaluators import cfd
from sloshopt.evaluators.cfd import CASE_LOG, CFDEvaluator, CFDSettings
from sloshopt.foam.run import RunOutcome


def _evaluate(tmp_path: Path):
    return CFDEvaluator(CFDSettings(mesh="smoke", work_dir=tmp_path)).evaluate_one(standard_curve("modified-sine"))


def test_an_unexpected_error_is_a_failed_verdict_whose_traceback_is_in_the_case_log(tmp_path, monkeypatch, caplog):
    def broken_run(*args, **kwargs):
        raise TypeError("unsupported operand type(s) for +: 'float' and 'str'")

    monkeypatch.setattr(cfd, "run_case", broken_run)
    with caplog.at_level(logging.ERROR, logger=cfd.__name__):
        result = _evaluate(tmp_path)
    log = Path(result.info.case_dir) / CASE_LOG
    assert result.status == "failed"
    assert result.message == f"TypeError: unsupported operand type(s) for +: 'float' and 'str' (traceback in {log})"
    text = log.read_text()
    assert text.startswith("Traceback (most recent call last):")
    assert "in broken_run" in text
    assert text.rstrip().endswith("TypeError: unsupported operand type(s) for +: 'float' and 'str'")
    logged = [r for r in caplog.records if r.name == cfd.__name__]
    assert len(logged) == 1 and logged[0].levelno == logging.ERROR
    assert logged[0].exc_info[0] is TypeError and str(result.info.case_dir) in logged[0].getMessage()


def test_an_expected_failure_keeps_its_message_and_writes_no_case_log(tmp_path, monkeypatch):
    def timed_out(*args, **kwargs):
        return RunOutcome("timeout", "wall-time limit hit at t = 0.3 s", wall_time_s=900.0, last_time=0.3)

    monkeypatch.setattr(cfd, "run_case", timed_out)
    result = _evaluate(tmp_path)
    assert result.status == "timeout"
    assert result.message == "wall-time limit hit at t = 0.3 s"
    assert not (Path(result.info.case_dir) / CASE_LOG).exists()
