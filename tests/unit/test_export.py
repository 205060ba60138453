"""Export to the machine: known values of the tables, the round trip back to a curve, the CLI."""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from sloshopt.curves.curve import Curve, CurveError, write_curve_csv
from sloshopt.curves.standard import standard_curve
from sloshopt.evaluators import SurrogateEvaluator
from sloshopt.optimize.genetics import crossover, mutate
from sloshopt.physics.motion import MotionParams
from sloshopt.study.export import cam_table, cycle_samples, format_csv, motion_table, read_export, write_export
from sloshopt.study.machine import MACHINE_FILE, export_machine, write_machine

SLOSHOPT = Path(sys.executable).with_name("sloshopt")
DEFAULTS = Path(__file__).resolve().parents[2] / "config" / "config.yaml"
MOTION = MotionParams()
DEG = 180.0 / math.pi
ROUND_TRIP_TOL = 1e-7
"""Largest |H1 - H1'|, |H2 - H2'| (rad) of a curve and its export at 1000 Hz read back; measured <= 3e-9."""


def run(*args):
    return subprocess.run([str(SLOSHOPT), *args], capture_output=True, text=True, timeout=120)


@pytest.fixture(scope="module")
def modified_sine():
    return standard_curve("modified-sine")


@pytest.fixture(scope="module")
def bred():
    """A curve like the optimizer's: crossover of two standard curves, mutated towards a third."""
    a, b, c = (standard_curve(n).samples for n in ("modified-sine", "gutman-f3", "modified-trapezoid"))
    return Curve(mutate(crossover(a, b, 0.2, 1.3), c, 0.07), "bred")


def test_motion_table_known_values(modified_sine):
    m = motion_table(modified_sine, MOTION, 1000.0, "deg")
    assert list(m) == ["time_s", "theta_ref_deg", "velocity_deg_per_s", "acceleration_deg_per_s2"]
    t, th, v, a = m.values()
    assert len(t) == 1000 * 1.5 + 1 == cycle_samples(1000.0, 1.5)
    assert t[0] == 0 and t[-1] == pytest.approx(1.5, abs=1e-12)
    assert th[0] == 0 and v[0] == 0 and a[0] == 0
    k_end = 450  # t = t_f
    assert t[k_end] == pytest.approx(0.45, abs=1e-12)
    assert th[k_end] == pytest.approx(0.35 * DEG, abs=1e-9)
    assert np.all(th[k_end:] == pytest.approx(0.35 * DEG, abs=1e-9))
    assert np.all(np.abs(v[k_end:]) < 1e-9) and np.all(np.abs(a[k_end:]) < 1e-6)
    # peak velocity at T = 1/2 (a sample): Vm theta_f / t_f; peak acceleration Am theta_f / t_f^2
    assert v.max() == pytest.approx(1.75960 * 0.35 / 0.45 * DEG, rel=2e-5)
    assert v[225] == v.max()
    assert a.max() == pytest.approx(5.52796 * 0.35 / 0.45**2 * DEG, rel=1e-4)
    assert np.all(np.diff(th) >= -1e-12)


def test_cam_table_runs_master_0_to_360(modified_sine):
    c = cam_table(modified_sine, MOTION, 1000.0, "deg")
    assert list(c) == ["master_deg", "theta_ref_deg"]
    master, wheel = c.values()
    assert len(master) == 1501 and master[0] == 0 and master[-1] == pytest.approx(360.0, abs=1e-9)
    assert wheel[0] == 0 and wheel[-1] == pytest.approx(0.35 * DEG, abs=1e-9)
    assert master[450] == pytest.approx(360 * 0.45 / 1.5) and wheel[450] == pytest.approx(0.35 * DEG, abs=1e-9)
    rad = cam_table(modified_sine, MOTION, 1000.0, "rad")
    assert np.allclose(rad["theta_ref_rad"] * DEG, wheel, rtol=1e-14, atol=0)


def test_csv_header_says_what_each_column_is(modified_sine):
    text = format_csv(modified_sine, MOTION, 100.0, "deg")
    comments = [ln for ln in text.splitlines() if ln.startswith("#")]
    assert "theta_f = 0.35 rad, t_f = 0.45 s, t_c = 1.5 s" in comments[0] and "100.0 Hz, 151 samples" in comments[0]
    assert [c.split(":")[0] for c in comments[1:]] == [
        "# time_s",
        "# theta_ref_deg",
        "# velocity_deg_per_s",
        "# acceleration_deg_per_s2",
    ]
    assert "deg/s^2" in comments[-1] and "eq 20" in comments[2]
    plain = format_csv(modified_sine, MOTION, 100.0, "deg", "cam", comments=False).splitlines()
    assert plain[0] == "master_deg,theta_ref_deg" and len(plain) == 152


@pytest.mark.parametrize(
    "fmt, table, units",
    [("csv", "motion", "deg"), ("csv", "motion", "rad"), ("csv", "cam", "deg"), ("json", "motion", "deg")],
)
def test_round_trip_evaluates_the_same(tmp_path, modified_sine, bred, fmt, table, units):
    ev = SurrogateEvaluator(MOTION)
    for curve in (modified_sine, bred, standard_curve("cubic")):
        path = write_export(curve, MOTION, tmp_path / f"{curve.name}.{fmt}", fmt, 1000.0, units, table)
        back = read_export(path)
        assert back.n_points == curve.n_points
        assert np.max(np.abs(back.S - curve.S)) < 1e-9
        r0, r1 = ev.evaluate([curve, back])
        assert r1.ok
        assert abs(r1.H1 - r0.H1) < ROUND_TRIP_TOL and abs(r1.H2 - r0.H2) < ROUND_TRIP_TOL


def test_plain_csv_needs_the_machine_parameters(tmp_path, bred):
    path = write_export(bred, MOTION, tmp_path / "plain.csv", "csv", 1000.0, "deg", comments=False)
    with pytest.raises(CurveError, match="theta_f, t_f, t_c"):
        read_export(path)
    back = read_export(path, motion=MOTION)
    assert np.max(np.abs(back.S - bred.S)) < 1e-9


def test_move_ending_between_samples(bred):
    motion = MotionParams(t_f=0.4537, t_c=1.5)  # t_f not on the 200 Hz grid
    m = motion_table(bred, motion, 200.0, "rad")
    assert len(m["time_s"]) == 301
    assert m["theta_ref_rad"][91] == pytest.approx(0.35)  # t = 0.455 > t_f: dwell


def test_rate_must_fit_the_cycle(modified_sine):
    with pytest.raises(CurveError, match="whole number"):
        motion_table(modified_sine, MOTION, 333.0)
    for rate in (-5.0, 0.0, math.nan, 1e9):  # 1e9 Hz would allocate 11 GiB
        with pytest.raises(CurveError, match=r"must be in \(0, 100000\] Hz"):
            motion_table(modified_sine, MOTION, rate)
    assert len(motion_table(modified_sine, MOTION, 1e5)["time_s"]) == 150_001


def test_cli_export_with_a_study_config(tmp_path):
    config = tmp_path / "machine.yaml"
    config.write_text("theta_f: 0.5\nt_f: 0.5\nt_c: 2.0\n")
    out = tmp_path / "motion.csv"
    proc = run("export", "cycloidal", "--rate", "250", "--units", "rad", "-o", str(out), "--config", str(config))
    assert proc.returncode == 0, proc.stderr
    rows = [ln for ln in out.read_text().splitlines() if not ln.startswith("#")]
    assert rows[0] == "time_s,theta_ref_rad,velocity_rad_per_s,acceleration_rad_per_s2"
    data = np.array([[float(v) for v in ln.split(",")] for ln in rows[1:]])
    assert data.shape == (250 * 2 + 1, 4)
    assert data[125, 0] == pytest.approx(0.5) and data[125, 1] == pytest.approx(0.5, abs=1e-10)
    assert data[0, 2] == 0 and abs(data[125, 2]) < 1e-9
    doc = json.loads(run("export", "cycloidal", "--format", "json", "--rate", "10", "--config", str(DEFAULTS)).stdout)
    assert doc["samples"] == 16 and doc["units"] == "deg" and len(doc["cam"]["master_deg"]) == 16
    assert doc["cam"]["master_deg"][-1] == 360.0


@pytest.mark.parametrize(
    "args, words",
    [
        (["export", "modified-sine", "--rate", "333", "--config", str(DEFAULTS)], "whole number"),
        (["export", "no-such-curve"], "unknown standard curve"),
        (["export", "modified-sine", "--units", "grad"], "invalid choice"),
        (["export", "modified-sine", "--config", "/no/such.yaml"], "cannot read config"),
        (["export", "modified-sine"], "no machine to export it for (not a study's curve); give it with --config"),
        (["export", "modified-sine", "--config", "__BAD__"], "config field 't_f'"),
    ],
)
def test_cli_export_errors_are_one_line(tmp_path, args, words):
    if "__BAD__" in args:
        bad = tmp_path / "bad.yaml"
        bad.write_text("t_f: -1\n")
        args = [str(bad) if a == "__BAD__" else a for a in args]
    proc = run(*args)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("sloshopt: error:") and words in lines[0], proc.stderr


# -- the machine of a study folder ---------------------------------------------------

MACHINE = {"R_w": 0.6, "theta_f": 0.5, "t_f": 0.5, "t_c": 2.0, "tau": 0.01}
MACHINE_YAML = "R_w: 0.6\ntheta_f: 0.5\nt_f: 0.5\nt_c: 2.0\ntau: 0.01\nn_points: 513\n"


@pytest.fixture
def study(tmp_path, bred):
    """A hand-built study folder: its machine.json (not the default machine) and the curve files a study
    leaves in report/, pareto/ and confirm/curves/."""
    root = tmp_path / "results" / "mine"
    curve = Curve(bred.samples[:, ::2], "bred")  # 513 points, the folder's grid
    for name in ("report/optimum_curve.csv", "pareto/g004-i002.csv", "confirm/curves/c01.csv"):
        (root / name).parent.mkdir(parents=True, exist_ok=True)
        write_curve_csv(curve, root / name)
    write_machine(root / MACHINE_FILE, study="mine", motion=MACHINE, n_points=513)
    return root


def _table(proc):
    assert proc.returncode == 0, proc.stderr
    return proc.stdout


def test_export_takes_the_machine_of_the_study_folder(tmp_path, study):
    config = tmp_path / "mine.yaml"
    config.write_text(MACHINE_YAML)
    outside = tmp_path / "elsewhere" / "optimum_curve.csv"
    outside.parent.mkdir()
    outside.write_bytes((study / "report/optimum_curve.csv").read_bytes())
    args = ["--rate", "100", "--units", "rad"]
    from_folder = _table(run("export", str(study / "report/optimum_curve.csv"), *args))
    assert from_folder == _table(run("export", str(outside), *args, "--config", str(config)))
    rows = np.array([[float(v) for v in ln.split(",")] for ln in from_folder.splitlines()[6:]])
    assert rows.shape == (100 * 2.0 + 1, 4)  # t_c = 2 s, not the default 1.5 s
    assert rows[50, 0] == pytest.approx(0.5) and rows[50, 1] == pytest.approx(0.5, abs=1e-10)  # theta_f at t_f
    assert np.all(rows[50:, 1] == pytest.approx(0.5, abs=1e-10))
    # the same config agrees with the folder: the same table
    assert from_folder == _table(run("export", str(study / "report/optimum_curve.csv"), *args, "--config", str(config)))


@pytest.mark.parametrize("name", ["report/optimum_curve.csv", "pareto/g004-i002.csv", "confirm/curves/c01.csv"])
def test_every_curve_file_of_a_study_finds_its_machine(study, name):
    machine = export_machine(str(study / name))
    assert machine.motion == MotionParams(**MACHINE) and machine.n_points == 513
    assert machine.source == str((study / MACHINE_FILE).resolve())


def test_no_folder_machine_and_no_config_is_an_error_never_the_default_machine(tmp_path, bred):
    lone = tmp_path / "a" / "b" / "c" / "d" / "curve.csv"  # no machine.json up to three folders above
    lone.parent.mkdir(parents=True)
    write_curve_csv(bred, lone)
    write_machine(tmp_path / MACHINE_FILE, study="far", motion=MACHINE, n_points=513)  # four above: not its study
    proc = run("export", str(lone), "--rate", "100")
    assert proc.returncode == 2 and proc.stdout == ""
    line = proc.stderr.strip()
    assert "no machine to export it for" in line and MACHINE_FILE in line and "--config" in line, line
    with pytest.raises(CurveError, match="not a study's curve"):
        export_machine("universal:0.125,0.125,0.5,0.5,0.875,0.875")


def test_a_config_whose_machine_differs_from_the_study_names_the_fields(tmp_path, study):
    config = tmp_path / "other.yaml"
    config.write_text("R_w: 0.6\ntheta_f: 0.35\nt_f: 0.5\nt_c: 2.0\ntau: 0.02\n")
    proc = run("export", str(study / "report/optimum_curve.csv"), "--config", str(config))
    assert proc.returncode == 2 and proc.stdout == ""
    line = proc.stderr.strip()
    assert "theta_f = 0.5 rad, tau = 0.01 s" in line and "theta_f = 0.35 rad, tau = 0.02 s" in line, line
    assert "t_f" not in line and "R_w" not in line and "t_c" not in line


def test_a_damaged_machine_file_is_named(study):
    (study / MACHINE_FILE).write_text('{"format": "sloshopt-machine/1", "theta_f": 0.5}\n')
    with pytest.raises(CurveError, match=f"{MACHINE_FILE}: bad machine file"):
        export_machine(str(study / "report/optimum_curve.csv"))
    (study / MACHINE_FILE).write_text("theta_f: 0.5\n")
    with pytest.raises(CurveError, match="unreadable machine file"):
        export_machine(str(study / "report/optimum_curve.csv"))
