"""The sloshopt command line: output and every bad-input case."""

import json
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from sloshopt.curves import write_curve_csv
from sloshopt.universal import UNIVERSAL_PRESETS, universal_curve

SLOSHOPT = Path(sys.executable).with_name("sloshopt")
PROGRESS = re.compile(r"interFoam: t = ([0-9.]+) / ([0-9.]+) s \(([0-9]+) %\), ([0-9]+) s elapsed")


def run(*args):
    return subprocess.run([str(SLOSHOPT), *args], capture_output=True, text=True, timeout=300)


def test_curves_lists_all_sixteen_with_maxima():
    proc = run("curves", "--json")
    assert proc.returncode == 0, proc.stderr
    rows = json.loads(proc.stdout)
    assert [r["number"] for r in rows] == list(range(1, 17))
    ms = next(r for r in rows if r["name"] == "modified-sine")
    assert ms["Vm"] == pytest.approx(1.7596, abs=1e-4) and ms["Am"] == pytest.approx(5.528, abs=1e-3)
    assert all({"source", "confidence", "Jm"} <= set(r) for r in rows)
    table = run("curves")
    assert table.returncode == 0 and "modified-trapezoid" in table.stdout


def test_evaluate_standard_universal_and_csv_agree(tmp_path):
    b = UNIVERSAL_PRESETS["modified-sine"]
    by_name = json.loads(run("evaluate", "modified-sine", "--json").stdout)
    by_vector = json.loads(run("evaluate", "universal:" + ",".join(map(str, b)), "--json").stdout)
    path = write_curve_csv(universal_curve(b), tmp_path / "ms.csv")
    by_csv = json.loads(run("evaluate", str(path), "--json").stdout)
    assert by_name["status"] == "ok" and by_name["units"] == "rad"
    assert by_vector["H1"] == pytest.approx(by_name["H1"], abs=1e-12)
    assert by_csv["H1"] == pytest.approx(by_name["H1"], abs=1e-9)
    assert by_csv["H2"] == pytest.approx(by_name["H2"], abs=1e-9)
    paper = json.loads(run("evaluate", "modified-sine", "--reading", "paper", "--json").stdout)
    assert paper["H1"] < by_name["H1"]  # R_w t_f^2 < R_w


def test_csv_with_only_T_and_S_gets_accurate_derivatives(tmp_path):
    T = np.linspace(0, 1, 801)
    w = 2 * np.pi
    path = tmp_path / "cyc.csv"
    np.savetxt(path, np.column_stack([T, T - np.sin(w * T) / w]), delimiter=",", header="T,S", comments="")
    from sloshopt.curves import read_curve_csv

    c = read_curve_csv(path)
    Tg = c.T
    np.testing.assert_allclose(c.V, 1 - np.cos(w * Tg), atol=1e-9)
    np.testing.assert_allclose(c.A, w * np.sin(w * Tg), atol=1e-6)
    np.testing.assert_allclose(c.J, w * w * np.cos(w * Tg), atol=2e-3)


def _bad_csv(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return str(p)


def _cycloid_rows(T, shift=0.0):
    w = 2 * np.pi
    return "\n".join(f"{t},{t - np.sin(w * t) / w + shift}" for t in T)


@pytest.mark.parametrize(
    "make_spec, words",
    [
        (lambda d: "no-such-curve", ["no-such-curve", "modified-sine"]),
        (lambda d: "universal:0.1,0.2,0.3", ["6 numbers"]),
        (lambda d: "universal:0.1,x,0.3,0.4,0.5,0.6", ["malformed universal vector"]),
        (lambda d: "universal:0.5,0.2,0.3,0.4,0.5,0.6", ["ordered", "T1"]),
        (lambda d: str(d / "missing.csv"), ["no such curve file"]),
        (lambda d: _bad_csv(d, "nan.csv", "T,S\n" + _cycloid_rows(np.linspace(0, 1, 50)) + "\n" + "1.5,nan"),
         ["non-finite", "line 52"]),
        (lambda d: _bad_csv(d, "shift.csv", "T,S\n" + _cycloid_rows(np.linspace(0, 1, 50), shift=0.1)), ["S(0)", "must be 0"]),
        (lambda d: _bad_csv(d, "header.csv", "time,pos\n0,0\n1,1\n"), ["header must be T,S"]),
        (lambda d: _bad_csv(d, "bin.csv", "T,S\n0,a\n"), ["non-numeric"]),
    ],
)
def test_bad_input_exits_2_with_one_line(tmp_path, make_spec, words):
    proc = run("evaluate", make_spec(tmp_path))
    assert proc.returncode == 2
    assert proc.stdout == ""
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    for word in words:
        assert word in lines[0]


def test_unknown_option_is_one_line_exit_2():
    proc = run("evaluate", "modified-sine", "--evaluator", "fem")
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1
    assert "fem" in proc.stderr


def test_cubic_evaluates_with_a_warning():
    proc = run("evaluate", "cubic", "--json")
    assert proc.returncode == 0
    assert "not dwell-rise-dwell" in proc.stderr
    assert json.loads(proc.stdout)["status"] == "ok"


def test_paper_section4_reports_both_algorithms():
    proc = run("paper-section4", "--runs", "20", "--seed", "4", "--json")
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    for algo in ("proposed", "existing"):
        lo, mean, hi = out["ours"][algo]
        assert 0 < lo <= mean <= hi
    assert out["paper"]["proposed"] == [0.062, 0.0921, 0.1356]


def test_evaluate_out_writes_result_series_and_plot(tmp_path):
    proc = run("evaluate", "cycloidal", "--out", str(tmp_path), "--json")
    assert proc.returncode == 0, proc.stderr
    from sloshopt.evaluators import read_result

    result = read_result(tmp_path / "cycloidal.json")
    assert result.H1 == pytest.approx(json.loads(proc.stdout)["H1"], rel=1e-12)
    assert result.series.size == result.t.size > 100 and result.series.max() <= result.H1 + 1e-12
    assert (tmp_path / "cycloidal.png").stat().st_size > 10_000


def test_surrogate_writes_nothing_without_out(tmp_path):
    subprocess.run([str(SLOSHOPT), "evaluate", "cycloidal"], cwd=tmp_path, check=True, capture_output=True)
    assert list(tmp_path.iterdir()) == []


def test_cfd_without_openfoam_exits_2_saying_how_to_install(tmp_path):
    env = {"PATH": str(SLOSHOPT.parent), "HOME": str(tmp_path)}
    proc = subprocess.run([str(SLOSHOPT), "evaluate", "modified-sine", "--evaluator", "cfd"], capture_output=True,
                          text=True, env=env, cwd=tmp_path, timeout=120)
    assert proc.returncode == 2 and "install-openfoam.sh" in proc.stderr
    assert list(tmp_path.iterdir()) == []


@pytest.mark.cfd
def test_cfd_evaluation_reports_the_solver_time_on_stderr(tmp_path):
    from sloshopt.foam import have_interfoam
    from sloshopt.foam.run import PROGRESS_INTERVAL_S

    if not have_interfoam():
        pytest.skip("interFoam is not installed")
    start = time.monotonic()
    proc = run("evaluate", "modified-sine", "--evaluator", "cfd", "--mesh", "smoke", "--out", str(tmp_path))
    wall = time.monotonic() - start
    assert proc.returncode == 0, proc.stderr
    lines = [m.groups() for m in map(PROGRESS.fullmatch, proc.stderr.splitlines()) if m]
    assert lines, proc.stderr
    t = [float(g[0]) for g in lines]
    elapsed = [float(g[3]) for g in lines]
    assert all(g[1] == "1.50" and abs(int(g[2]) - 100 * float(g[0]) / 1.5) <= 1 for g in lines)
    assert t == sorted(t) and 0 < t[0] and t[-1] <= 1.5
    assert all(b - a >= PROGRESS_INTERVAL_S - 1 for a, b in zip(elapsed, elapsed[1:]))
    assert len(lines) <= wall / PROGRESS_INTERVAL_S + 1
