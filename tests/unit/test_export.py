"""Export to the machine: known values of the tables, the round trip back to a curve, the CLI."""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from sloshopt.curves.curve import Curve, CurveError
from sloshopt.curves.standard import standard_curve
from sloshopt.evaluators import SurrogateEvaluator
from sloshopt.optimize.genetics import crossover, mutate
from sloshopt.physics.motion import MotionParams
from sloshopt.study.export import cam_table, cycle_samples, format_csv, motion_table, read_export, write_export

SLOSHOPT = Path(sys.executable).with_name("sloshopt")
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
    doc = json.loads(run("export", "cycloidal", "--format", "json", "--rate", "10").stdout)
    assert doc["samples"] == 16 and doc["units"] == "deg" and len(doc["cam"]["master_deg"]) == 16
    assert doc["cam"]["master_deg"][-1] == 360.0


@pytest.mark.parametrize(
    "args, words",
    [
        (["export", "modified-sine", "--rate", "333"], "whole number"),
        (["export", "no-such-curve"], "unknown standard curve"),
        (["export", "modified-sine", "--units", "grad"], "invalid choice"),
        (["export", "modified-sine", "--config", "/no/such.yaml"], "cannot read config"),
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
