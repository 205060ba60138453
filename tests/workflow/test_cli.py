"""The sloshopt command line: output and every bad-input case."""

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest
from conftest import SLOSHOPT, run_sloshopt
from sloshopt.curves.curve import write_curve_csv
from sloshopt.curves.universal import UNIVERSAL_PRESETS, universal_curve


def test_curves_lists_all_sixteen_with_maxima():
    proc = run_sloshopt("curves", "--json")
    assert proc.returncode == 0, proc.stderr
    rows = json.loads(proc.stdout)
    assert [r["number"] for r in rows] == list(range(1, 17))
    ms = next(r for r in rows if r["name"] == "modified-sine")
    # Table I: Vm 1.7596, Am 5.528 (+) and the same deceleration (-), Jm 69.47
    assert ms["Vm"] == pytest.approx(1.7596, abs=1e-4) and ms["A_max"] == pytest.approx(5.528, abs=1e-3)
    assert ms["A_min"] == pytest.approx(-5.528, abs=1e-3) and ms["J_abs_max"] == pytest.approx(69.47, abs=1e-2)
    assert all({"source", "confidence", "J_abs_max", "AV_abs_max", "over_drive_limits"} <= set(r) for r in rows)
    table = run_sloshopt("curves")
    assert table.returncode == 0 and "modified-trapezoid" in table.stdout


def test_evaluate_standard_universal_and_csv_agree(tmp_path):
    b = UNIVERSAL_PRESETS["modified-sine"]
    by_name = json.loads(run_sloshopt("evaluate", "modified-sine", "--json").stdout)
    by_vector = json.loads(run_sloshopt("evaluate", "universal:" + ",".join(map(str, b)), "--json").stdout)
    path = write_curve_csv(universal_curve(b), tmp_path / "ms.csv")
    by_csv = json.loads(run_sloshopt("evaluate", str(path), "--json").stdout)
    assert by_name["status"] == "ok" and by_name["units"] == "rad"
    assert by_vector["H1"] == pytest.approx(by_name["H1"], abs=1e-12)
    assert by_csv["H1"] == pytest.approx(by_name["H1"], abs=1e-9)
    assert by_csv["H2"] == pytest.approx(by_name["H2"], abs=1e-9)
    paper = json.loads(run_sloshopt("evaluate", "modified-sine", "--reading", "paper", "--json").stdout)
    assert paper["H1"] < by_name["H1"]  # R_w t_f^2 < R_w


def test_csv_with_only_T_and_S_gets_accurate_derivatives(tmp_path):
    T = np.linspace(0, 1, 801)
    w = 2 * np.pi
    path = tmp_path / "cyc.csv"
    np.savetxt(path, np.column_stack([T, T - np.sin(w * T) / w]), delimiter=",", header="T,S", comments="")
    from sloshopt.curves.curve import read_curve_csv

    c = read_curve_csv(path)
    Tg = c.T
    np.testing.assert_allclose(c.V, 1 - np.cos(w * Tg), atol=1e-9)
    np.testing.assert_allclose(c.A, w * np.sin(w * Tg), atol=1e-6)
    np.testing.assert_allclose(c.J, w * w * np.cos(w * Tg), atol=2e-3)


def _cycloid_rows(T, shift=0.0):
    w = 2 * np.pi
    return "\n".join(f"{t},{t - np.sin(w * t) / w + shift}" for t in T)


T50 = np.linspace(0, 1, 50)
BAD_FILES = {
    "nan.csv": "T,S\n" + _cycloid_rows(T50) + "\n1.5,nan",
    "shift.csv": "T,S\n" + _cycloid_rows(T50, shift=0.1),
    "header.csv": "time,pos\n0,0\n1,1\n",
    "letters.csv": "T,S\n0,a\n",
    "bin.csv": bytes(range(256)) * 8,
    "latin1.csv": ("# Kurve für die Füllmaschine\nT,S\n" + _cycloid_rows(T50)).encode("latin-1"),
    "nul.csv": b"T,S\n0,0\x00\n1,1\n",
    "ragged.csv": "T,S\n" + _cycloid_rows(T50[:10]) + "\n0.95,0.9,7\n1,1",
    "short.csv": "T,S\n" + _cycloid_rows(np.linspace(0, 1, 5)),
    "backwards.csv": "T,S\n" + _cycloid_rows(T50[::-1]),
    "gap.csv": "T,S,A\n" + "\n".join(f"{t},{t},0" for t in T50),
    "empty.csv": "",
    "comments.csv": "# only a comment\n\n",
    "bin.yaml": bytes(range(128, 256)) * 4,
    "broken.yaml": "generations: [1, 2\n",
    "theta.yaml": "theta_f: -1\n",
    "machine.yaml": "theta_f: 0.35\n",  # a valid config: the machine an export of a standard curve needs
    "afile": "not a directory\n",
}
MS = "modified-sine"
TWENTY_ONE = ["cycloidal"] * 21

# (command line with {d} for the inputs' folder, words the one line must hold)
BAD_INPUTS = [
    # evaluate: the SPEC
    (["evaluate", "no-such-curve"], ["no-such-curve", "modified-sine"]),
    (["evaluate", "universal:0.1,0.2,0.3"], ["6 numbers"]),
    (["evaluate", "universal:0.1,x,0.3,0.4,0.5,0.6"], ["malformed universal vector"]),
    (["evaluate", "universal:0.5,0.2,0.3,0.4,0.5,0.6"], ["ordered", "T1"]),
    (["evaluate", "{d}/missing.csv"], ["missing.csv", "no such curve file"]),
    (["evaluate", "{d}/nan.csv"], ["nan.csv", "non-finite", "line 52"]),
    (["evaluate", "{d}/shift.csv"], ["S(0)", "must be 0"]),
    (["evaluate", "{d}/header.csv"], ["header.csv", "header must be T,S"]),
    (["evaluate", "{d}/letters.csv"], ["letters.csv", "non-numeric"]),
    (["evaluate", "{d}/bin.csv"], ["bin.csv", "not a text curve CSV", "UTF-8"]),
    (["evaluate", "{d}/latin1.csv"], ["latin1.csv", "UTF-8"]),
    (["evaluate", "{d}/nul.csv"], ["nul.csv", "NUL"]),
    (["evaluate", "{d}/ragged.csv"], ["ragged.csv", "row 11 has 3 values"]),
    (["evaluate", "{d}/short.csv"], ["short.csv", "at least 6 rows"]),
    (["evaluate", "{d}/backwards.csv"], ["backwards.csv", "increase strictly"]),
    (["evaluate", "{d}/gap.csv"], ["gap.csv", "without gaps"]),
    (["evaluate", "{d}/empty.csv"], ["empty.csv", "empty file"]),
    (["evaluate", "{d}/comments.csv"], ["comments.csv", "empty file"]),
    (["evaluate", "{d}"], ["no such curve"]),
    (["evaluate"], ["SPEC"]),
    # evaluate: the options
    (["evaluate", MS, "--points", "3"], ["--points", "[33, 1048577]"]),
    (["evaluate", MS, "--points", "32"], ["--points", "[33, 1048577]"]),
    (["evaluate", MS, "--points", "2000000"], ["--points", "[33, 1048577]"]),
    (["evaluate", MS, "--points", "many"], ["--points", "'many'", "integer"]),
    (["evaluate", MS, "--points", "100.5"], ["--points", "integer"]),
    (["evaluate", "{d}/ms.csv", "--points", "3"], ["--points", "[33, 1048577]"]),
    (["evaluate", MS, "--t-r", "-1"], ["--t-r", ">= 0"]),
    (["evaluate", MS, "--t-r", "2"], ["--t-r", "[0, t_c = 1.5]"]),
    (["evaluate", MS, "--t-r", "nan"], ["--t-r", "'nan'"]),
    (["evaluate", MS, "--t-r", "inf"], ["--t-r", "'inf'"]),
    (["evaluate", MS, "--t-r", "soon"], ["--t-r", "'soon'"]),
    (["evaluate", MS, "--evaluator", "fem"], ["--evaluator", "fem"]),
    (["evaluate", MS, "--reading", "odd"], ["--reading", "odd"]),
    (["evaluate", MS, "--mesh", "huge"], ["--mesh", "huge"]),
    (["evaluate", MS, "--bogus"], ["unrecognized", "--bogus"]),
    (["evaluate", MS, "--evaluator", "cfd", "--rest-level", "nan"], ["rest_level", "finite"]),
    (["evaluate", MS, "--evaluator", "cfd", "--rest-level", "5"], ["rest_level", "(0, height = 0.075) m"]),
    (["evaluate", MS, "--config", "{d}/missing.yaml"], ["missing.yaml"]),
    (["evaluate", MS, "--config", "{d}/bin.yaml"], ["bin.yaml", "UTF-8"]),
    # curves
    (["curves", "--points", "0"], ["--points", "[33, 1048577]"]),
    (["curves", "--points", "lots"], ["--points", "'lots'"]),
    (["curves", "--jsn"], ["unrecognized", "--jsn"]),
    # paper-section4
    (["paper-section4", "--runs", "0"], ["--runs", "[1, 100000]"]),
    (["paper-section4", "--runs", "1000000000"], ["--runs", "[1, 100000]"]),
    (["paper-section4", "--seed", "-1"], ["--seed", "[0, 4294967295]"]),
    (["paper-section4", "--seed", "one"], ["--seed", "'one'"]),
    (["paper-section4", "--reading", "odd"], ["--reading", "odd"]),
    # export
    (["export", MS, "--rate", "1e9"], ["--rate", "[2, 100000] Hz"]),
    (["export", MS, "--rate", "0"], ["--rate", "[2, 100000] Hz"]),
    (["export", MS, "--rate", "-5"], ["--rate", "[2, 100000] Hz"]),
    (["export", MS, "--rate", "nan"], ["--rate", "'nan'"]),
    (["export", MS, "--rate", "fast"], ["--rate", "'fast'"]),
    (["export", MS, "--rate", "7.77", "--config", "{d}/machine.yaml"], ["rate 7.77 Hz", "whole number"]),
    (["export", MS, "--format", "xml"], ["--format", "xml"]),
    (["export", MS, "--table", "wheel"], ["--table", "wheel"]),
    (["export", MS, "--units", "grad"], ["--units", "grad"]),
    (["export", MS, "--config", "{d}/missing.yaml"], ["missing.yaml", "cannot read config"]),
    (["export", MS, "--config", "{d}/bin.yaml"], ["bin.yaml", "UTF-8"]),
    (["export", MS, "--config", "{d}/broken.yaml"], ["broken.yaml", "not valid YAML"]),
    (["export", MS, "--config", "{d}/theta.yaml"], ["theta_f"]),
    (["export", "{d}/bin.csv"], ["bin.csv", "UTF-8"]),
    (["export", "no-such-curve"], ["no-such-curve"]),
    (["export", MS, "-o", "{d}/afile/table.csv", "--config", "{d}/machine.yaml"], ["cannot write", "afile"]),
    (["export", MS], ["no machine to export it for", "--config"]),
    # plot
    (["plot", MS, "-o", "{d}/fig.pdf"], ["-o", ".png"]),
    (["plot", MS], ["-o/--output"]),
    (["plot", *TWENTY_ONE, "-o", "{d}/fig.png"], ["21 curves", "1 to 20"]),
    (["plot", MS, "--points", "5", "-o", "{d}/fig.png"], ["--points", "[33, 1048577]"]),
    (["plot", "{d}/bin.csv", "-o", "{d}/fig.png"], ["bin.csv", "UTF-8"]),
    (["plot", "{d}/latin1.csv", "-o", "{d}/fig.png"], ["latin1.csv", "UTF-8"]),
    (["plot", MS, "-o", "{d}/afile/fig.png"], ["cannot write", "afile"]),
    # the command
    (["bogus"], ["bogus", "invalid choice"]),
    (["--bogus", "curves"], ["unrecognized", "--bogus"]),
]


def _files(root: Path) -> dict:
    return {p: p.stat().st_mtime_ns for p in root.rglob("*")}


@pytest.mark.parametrize("argv, words", BAD_INPUTS, ids=[" ".join(a)[:60] for a, _ in BAD_INPUTS])
def test_bad_input_exits_2_with_one_line_and_writes_nothing(tmp_path, monkeypatch, capsys, argv, words):
    inputs = tmp_path / "inputs"
    inputs.mkdir()
    for name, content in BAD_FILES.items():
        path = inputs / name
        path.write_bytes(content) if isinstance(content, bytes) else path.write_text(content)
    write_curve_csv(universal_curve(UNIVERSAL_PRESETS["modified-sine"]), inputs / "ms.csv")
    monkeypatch.chdir(tmp_path)
    before = _files(tmp_path)
    from sloshopt.cli import main

    code = main([a.replace("{d}", str(inputs)) for a in argv])
    out, err = capsys.readouterr()
    assert code == 2
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("sloshopt: error: "), err
    for word in words:
        assert word in lines[0]
    assert _files(tmp_path) == before


def test_no_arguments_prints_the_usage_and_exits_2():
    proc = run_sloshopt()
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.startswith("usage: sloshopt") and "evaluate" in proc.stderr and "--version" in proc.stderr


def test_version_comes_from_the_package_metadata():
    from importlib.metadata import version

    proc = run_sloshopt("--version")
    assert proc.returncode == 0 and proc.stdout.strip() == f"sloshopt {version('sloshopt')}"


def _option_helps():
    """(command, option, help text as printed) of every option that takes a value and has a
    default (those without one, such as --out, say in words what happens without them)."""
    import argparse

    from sloshopt.cli import build_parser

    parser = build_parser()
    commands = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction)).choices
    for name, sub in commands.items():
        formatter = sub._get_formatter()
        for action in sub._actions:
            if action.option_strings and action.nargs != 0 and action.default is not None:
                yield name, action.option_strings[-1], formatter._get_help_string(action) % vars(action)


def test_every_option_help_gives_its_default():
    helps = list(_option_helps())
    assert len(helps) >= 14
    for command, option, text in helps:
        assert "default" in text, f"{command} {option}: {text}"
    printed = dict(((c, o), t) for c, o, t in helps)
    assert printed["export", "--rate"].endswith("(default: 1000.0)")
    assert printed["evaluate", "--points"].endswith("(default: 1025)")
    assert printed["paper-section4", "--seed"].endswith("(default: 1)")


def test_points_are_honoured_for_csv_curves(tmp_path):
    """A curve CSV is resampled onto --points: on 33 points (a subset of the CSV's 1025) its H1 is
    the standard curve's on 33 points, which differs from the 1025-point H1 by 4.5e-4 rad."""
    from sloshopt.curves.standard import standard_curve

    name = "modified-constant-velocity"
    path = write_curve_csv(standard_curve(name), tmp_path / "mcv.csv")

    def h1(spec, *more):
        return json.loads(run_sloshopt("evaluate", spec, "--json", *more).stdout)["H1"]

    coarse = h1(str(path), "--points", "33")
    assert coarse == pytest.approx(h1(name, "--points", "33"), abs=1e-9)
    assert abs(coarse - h1(name)) > 1e-4
    assert abs(coarse - h1(name)) < 1e-3  # the bound MIN_POINTS promises


def test_cubic_evaluates_marked_infeasible_as_in_a_study():
    """The cubic's A(0) = 6, A(1) = -6 break eq 4: evaluated, but marked as a study would count it."""
    proc = run_sloshopt("evaluate", "cubic", "--json")
    assert proc.returncode == 0
    assert "not dwell-rise-dwell" in proc.stderr
    out = json.loads(proc.stdout)
    assert out["status"] == "ok" and out["feasible"] is False
    assert out["broken_constraints"] == ["eq 4: A(0) = 6, A(1) = -6, allowed |A| <= 1e-06"]
    text = run_sloshopt("evaluate", "cubic").stdout
    assert "limits  INFEASIBLE in a study: breaks eq 4: A(0) = 6, A(1) = -6" in text
    assert "limits  feasible (eqs 4, 24)" in run_sloshopt("evaluate", "modified-sine").stdout
    assert json.loads(run_sloshopt("evaluate", "modified-sine", "--json").stdout)["feasible"] is True


def test_plot_keeps_the_legend_of_twenty_curves_off_the_panels(tmp_path):
    from sloshopt.curves.standard import STANDARD_CURVES, standard_curve
    from sloshopt.figures.plots import MAX_CURVES, plot_curves

    curves = [standard_curve(n) for n in STANDARD_CURVES] + [universal_curve(b) for b in UNIVERSAL_PRESETS.values()]
    assert len(curves) == MAX_CURVES == 20
    legend, *panels = plot_curves(curves, tmp_path / "twenty.png")["boxes"]
    for x0, y0, x1, y1 in panels:
        assert x1 <= legend[0] or legend[2] <= x0 or y1 <= legend[1] or legend[3] <= y0  # disjoint
        assert y1 - y0 > 1.8  # inches: each panel keeps its height
    few_legend, *few_panels = plot_curves(curves[:2], tmp_path / "two.png")["boxes"]
    assert all(y1 <= few_legend[1] for _, _, _, y1 in few_panels)  # a short legend sits above


def test_paper_section4_reports_both_algorithms():
    proc = run_sloshopt("paper-section4", "--runs", "20", "--seed", "4", "--json")
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    for algo in ("proposed", "existing"):
        lo, mean, hi = out["ours"][algo]
        assert 0 < lo <= mean <= hi
    assert out["paper"]["proposed"] == [0.062, 0.0921, 0.1356]


def test_evaluate_out_writes_result_series_and_plot(tmp_path):
    proc = run_sloshopt("evaluate", "cycloidal", "--out", str(tmp_path), "--json")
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
    proc = subprocess.run(
        [str(SLOSHOPT), "evaluate", "modified-sine", "--evaluator", "cfd"],
        capture_output=True,
        text=True,
        env=env,
        cwd=tmp_path,
        timeout=120,
    )
    assert proc.returncode == 2 and "install-openfoam.sh" in proc.stderr
    assert list(tmp_path.iterdir()) == []


def test_speedup_prints_the_index_time_and_the_throughput_it_allows():
    proc = run_sloshopt("speedup", "cycloidal", "--json")
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert {"t_f_s", "index_time_reduction", "throughput_gain", "evaluations"} <= set(out)
    assert out["index_time_reduction"] == pytest.approx(1 - out["t_f_s"] / 0.45)
    assert out["throughput_gain"] == pytest.approx(1.5 / (out["t_f_s"] + 1.05) - 1)
    assert out["evaluations"] == len(out["probes"]) + 1
    assert proc.stderr.count("sloshopt: cycloidal at t_f = ") == len(out["probes"])  # progress, one line a run
    same = json.loads(run_sloshopt("speedup", "modified-sine", "--json").stdout)
    assert same["t_f_s"] == pytest.approx(0.45) and same["throughput_gain"] == pytest.approx(0.0)
    bad = run_sloshopt("speedup", "cycloidal", "--tol", "0")
    assert bad.returncode == 2 and "--tol" in bad.stderr


def test_curves_and_evaluate_mark_a_broken_drive_limit(tmp_path):
    config = tmp_path / "drive.yaml"
    config.write_text("drive: {max_abs_A: 6.0, max_abs_J: 100}\n")
    rows = {r["name"]: r for r in json.loads(run_sloshopt("curves", "--json", "--config", str(config)).stdout)}
    assert rows["modified-sine"]["over_drive_limits"] == []  # peak |A| 5.528, |J| 69.47
    assert rows["modified-constant-velocity"]["over_drive_limits"] == [
        "peak |A| 8.013 > drive.max_abs_A 6",
        "peak |J| 201.4 > drive.max_abs_J 100",
    ]
    table = run_sloshopt("curves", "--config", str(config)).stdout
    assert "OVER peak |A| 8.013 > drive.max_abs_A 6" in table and "drive limits of" in table
    out = json.loads(run_sloshopt("evaluate", "modified-constant-velocity", "--config", str(config), "--json").stdout)
    assert not out["feasible"] and "peak |J| 201.4 > drive.max_abs_J 100" in out["broken_constraints"]
    # on the wheel: theta_f / t_f² = 0.35 / 0.45² rad/s² per unit of A
    assert out["drive_wheel"]["A_max_rad_s2"] == pytest.approx(out["drive"]["A_max"] * 0.35 / 0.45**2)


def test_curves_and_evaluate_show_the_wheels_units_and_mark_a_wheel_limit_alike(tmp_path):
    """The limits of the test above in the wheel's units at the default theta_f 0.35 rad, t_f 0.45 s:
    6 x 0.35 / 0.45² rad/s² and 100 x 0.35 / 0.45³ rad/s³."""
    plain, wheel = tmp_path / "plain.yaml", tmp_path / "wheel.yaml"
    plain.write_text("drive: {max_abs_A: 6.0, max_abs_J: 100}\n")
    wheel.write_text(
        f"drive: {{max_wheel_acceleration: {6 * 0.35 / 0.45**2!r}, max_wheel_jerk: {100 * 0.35 / 0.45**3!r}}}\n"
    )
    rows = [json.loads(run_sloshopt("curves", "--json", "--config", str(c)).stdout) for c in (plain, wheel)]
    assert [r["over_drive_limits"] for r in rows[1]] == [r["over_drive_limits"] for r in rows[0]]
    cycloidal = next(r for r in rows[1] if r["name"] == "cycloidal")  # peak |A| 2 pi, |J| 4 pi²
    assert cycloidal["drive_wheel"]["A_max_rad_s2"] == pytest.approx(2 * np.pi * 0.35 / 0.45**2, rel=1e-6)
    assert cycloidal["drive_wheel"]["J_abs_max_rad_s3"] == pytest.approx(4 * np.pi**2 * 0.35 / 0.45**3, rel=1e-4)
    table = run_sloshopt("curves", "--config", str(wheel)).stdout
    assert "+A rad/s²" in table.splitlines()[0] and "|J| rad/s³" in table.splitlines()[0]
    row = next(line for line in table.splitlines() if "cycloidal" in line and "unsymmetrical" not in line)
    assert "6.2832" in row and "10.86" in row and "151.6" in row  # dimensionless and on the wheel
    assert "OVER peak |A| 8.013 > drive.max_abs_A 6" in table and "drive limits of" in table
    assert "drive limits on the wheel: max_wheel_acceleration 10.3704 rad/s², max_wheel_jerk 384.088 rad/s³" in table
    assert "rad/s²" not in run_sloshopt("curves").stdout  # without a config: the dimensionless table alone
    text = run_sloshopt("evaluate", "modified-constant-velocity", "--config", str(wheel)).stdout
    assert "breaks peak |A| 8.013 > drive.max_abs_A 6; peak |J| 201.4 > drive.max_abs_J 100" in text
    assert "drive limits on the wheel: max_wheel_acceleration 10.3704 rad/s²" in text


@pytest.mark.parametrize("argv", [["-v", "evaluate", "no-such"], ["evaluate", "no-such", "--verbose"]])
def test_verbose_bad_input_shows_the_traceback_then_the_line(capsys, argv):
    from sloshopt.cli import main

    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("Traceback (most recent call last):")
    assert "in resolve_spec" in err
    assert err.strip().splitlines()[-1].startswith("sloshopt: error: unknown standard curve 'no-such'")


def _broken_standard_curve(monkeypatch):
    """``sloshopt curves`` made to fail as a bug would (a TypeError deep in the library)."""
    import sloshopt.curves.standard

    def broken(name, n_points):
        raise TypeError("standard_curve() got an unexpected keyword")

    monkeypatch.setattr(sloshopt.curves.standard, "standard_curve", broken)


def test_an_unexpected_error_is_one_line_that_points_to_verbose(monkeypatch, capsys):
    from sloshopt.cli import main

    _broken_standard_curve(monkeypatch)
    assert main(["curves"]) == 1
    out, err = capsys.readouterr()
    assert out == ""
    assert err.splitlines() == [
        "sloshopt: unexpected error: TypeError: standard_curve() got an unexpected keyword "
        "(rerun with -v for the traceback)"
    ]


@pytest.mark.parametrize("argv", [["-v", "curves"], ["curves", "-v"]])
def test_verbose_shows_the_traceback_of_an_unexpected_error(monkeypatch, capsys, argv):
    from sloshopt.cli import main

    _broken_standard_curve(monkeypatch)
    assert main(argv) == 1
    lines = capsys.readouterr().err.strip().splitlines()
    assert lines[0] == "Traceback (most recent call last):"
    assert any("in cmd_curves" in line for line in lines)
    assert lines[-2] == "TypeError: standard_curve() got an unexpected keyword"
    assert lines[-1] == "sloshopt: unexpected error: TypeError: standard_curve() got an unexpected keyword"


@pytest.mark.parametrize(
    "argv, shown",
    [
        (["curves"], []),
        (["-v", "curves"], ["INFO"]),
        (["curves", "-v"], ["INFO"]),
        (["-vv", "curves"], ["INFO", "DEBUG"]),
        (["-v", "curves", "--verbose"], ["INFO", "DEBUG"]),
    ],
)
def test_verbose_shows_the_library_log_on_stderr(monkeypatch, capsys, argv, shown):
    import logging

    import sloshopt.cli

    log = logging.getLogger("sloshopt.curves.standard")

    def logging_curves(args):
        log.debug("a detail")
        log.info("a step")
        return 0

    monkeypatch.setattr(sloshopt.cli, "cmd_curves", logging_curves)
    assert sloshopt.cli.main(argv) == 0
    lines = capsys.readouterr().err.splitlines()
    expected = {"INFO": "INFO sloshopt.curves.standard: a step", "DEBUG": "DEBUG sloshopt.curves.standard: a detail"}
    assert sorted(lines) == sorted(expected[level] for level in shown)
    assert not logging.getLogger("sloshopt").handlers  # the handler lives only as long as the command
