"""CFD evaluator: real interFoam runs on the castellated bottle (no mocks).

Needs OpenFOAM (``scripts/install-openfoam.sh``); without interFoam the runs
are skipped with a loud reason.  About 1.5-2 min on 2 cores, one run at a time.

Stated tolerances (the numbers behind each check):

* at rest: |h_max| < REST_BOUND = 0.1 mm (4 % of the smoke cell) over 0.5 s, and
  the liquid volume drifts by less than VOLUME_TOL = 1e-4 (relative);
* constant lateral acceleration a = 1 m/s^2, raised-cosine ramp over 1.0 s,
  settled surface over [1.1, 1.4] s, cylinder r = 25 mm: without surface
  tension (study mesh) the plane fitted to the column levels has slope -a/g
  within 3 % and h_max, the rise at the wall, is r a/g within 2 %; with water's
  surface tension (smoke mesh; the wall meniscus lowers both) within 5 % and 12 %;
* modified sine, smoke mesh: status ok or reached_top, 5 mm < H1 < 40 mm,
  0 < H2 <= H1, in under 90 s wall;
* the monitor and the field (pyvista) extraction agree within
  levels.AGREEMENT_TOL = 1e-5 m at every written time;
* 10 mm of freeboard: the verdict is reached_top, H1 a lower bound;
* a 10 s wall limit gives the verdict timeout, not an exception; a time step
  stuck below the floor is stopped early as diverged.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from conftest import require_interfoam
from sloshopt.curves.universal import universal_curve
from sloshopt.evaluators.base import read_result, write_result
from sloshopt.evaluators.cfd import CFDEvaluator, CFDSettings
from sloshopt.foam import (
    AGREEMENT_TOL,
    DEFAULT_BOTTLE,
    PRESETS,
    BottleGeometry,
    GeometryError,
    MeshPreset,
    RunControl,
    at_rest,
    castellate,
    cylinder,
    field_series,
    lateral,
    monitor_series,
    write_case,
)
from sloshopt.foam.levels import column_levels, wall_face_levels
from sloshopt.foam.run import run_case, solver_verdict
from sloshopt.physics.liquid import WATER
from sloshopt.physics.spectra import cylinder_mode_frequency, dominant_frequency

pytestmark = pytest.mark.cfd

G = 9.81
REST_BOUND = 1e-4
VOLUME_TOL = 1e-4
MODIFIED_SINE = (1 / 8, 1 / 8, 1 / 2, 1 / 2, 7 / 8, 7 / 8)


@pytest.fixture(scope="module")
def foam():
    require_interfoam()


def _run(tmp_path, geometry, table, end_time, write_interval=None):
    case = tmp_path / "case"
    spec = write_case(
        case, geometry, PRESETS["smoke"], table, RunControl(end_time=end_time, write_interval=write_interval)
    )
    outcome = run_case(case, wall_limit_s=300)
    assert outcome.status == "ok", outcome.message
    return case, spec


def test_rest_stays_flat_and_conserves_volume(foam, tmp_path):
    case, spec = _run(tmp_path, cylinder(), at_rest(0.5), 0.5)
    mon = monitor_series(case, spec)
    assert mon.t[-1] == pytest.approx(0.5)
    assert np.max(np.abs(mon.h)) < REST_BOUND, f"surface moved at rest: |h_max| = {np.max(np.abs(mon.h)):.3g} m"
    vol = mon.extra["liquid_volume"]
    drift = np.max(np.abs(vol / spec.liquid_volume - 1.0))
    assert drift < VOLUME_TOL, f"liquid volume drifted by {drift:.3g}"
    # setFields filled exactly the cells below the rest level (it lies on a cell face).
    assert vol[0] == pytest.approx(spec.liquid_volume, rel=1e-6)


@pytest.mark.parametrize(
    "sigma, mesh, slope_tol, rise_tol", [(0.0, "study", 0.03, 0.02), (0.0728, "smoke", 0.05, 0.12)]
)
def test_constant_lateral_acceleration_tilts_surface_by_a_over_g(foam, tmp_path, sigma, mesh, slope_tol, rise_tol):
    # Without surface tension the settled surface is the plane of slope a/g, and h_max, the
    # level extrapolated to the wall, is r a/g: +0.2 % on study (measured).  On smoke the wall
    # column stands 0.12 mm (5 % of its cell) above the plane on the high side, which the
    # extrapolation makes +7.6 %: the check without surface tension runs on study.  With water's
    # surface tension and the 90 degree contact angle of zeroGradient alpha, a meniscus of
    # about one capillary length (2.7 mm) flattens the surface next to the wall: the rise at
    # the wall falls short of r a/g by several % and the fitted slope by ~3 % (measured),
    # which is physics, not a mesh error.
    a = 1.0
    geometry = cylinder()
    case = tmp_path / "case"
    spec = write_case(
        case,
        geometry,
        PRESETS[mesh],
        lateral(a, 1.4, ramp=1.0),
        RunControl(end_time=1.4, write_interval=0.1),
        liquid=replace(WATER, surface_tension=sigma),
    )
    outcome = run_case(case, wall_limit_s=300)
    assert outcome.status == "ok", outcome.message
    mon = monitor_series(case, spec)
    settled = (mon.t >= 1.1) & (mon.t <= 1.4)
    rise = mon.h[settled].mean()
    expected = geometry.body_radius * a / G
    slopes = []
    for tw in (1.1, 1.2, 1.3, 1.4):
        x, y, h = column_levels(case, tw, spec)
        coef, *_ = np.linalg.lstsq(np.column_stack([np.ones_like(x), x, y]), h, rcond=None)
        slopes.append(coef[1:])
    sx, sy = np.mean(slopes, axis=0)
    print(
        f"\ntilt (sigma {sigma:g} N/m): rise {1e3 * rise:.3f} mm vs r a/g = {1e3 * expected:.3f} mm "
        f"({100 * (rise / expected - 1):+.1f} %), oscillation {1e3 * np.ptp(mon.h[settled]):.3f} mm p-p; "
        f"fitted slope {sx:.5f} vs -a/g = {-a / G:.5f} ({100 * (sx * G / -a - 1):+.1f} %), y slope {sy:.1e}"
    )
    assert rise == pytest.approx(expected, rel=rise_tol)
    # The liquid is pushed to -x (OpenFOAM applies g - a): slope -a/g along x, none along y.
    assert sx == pytest.approx(-a / G, rel=slope_tol)
    assert abs(sy) < 0.02 * a / G
    # Around the wall: every wall face lies within a cell of the wall, and the settled rise at the
    # faces is the same plane (its highest face is h_max's wall level).
    t_faces, xy, face_rise = wall_face_levels(case, spec)
    np.testing.assert_array_equal(t_faces, mon.t)
    assert np.all(np.abs(np.hypot(xy[:, 0], xy[:, 1]) - geometry.body_radius) < spec.dx)
    np.testing.assert_allclose(face_rise.max(axis=1), mon.extra["wall_level"], rtol=0, atol=1e-12)
    coef, *_ = np.linalg.lstsq(np.column_stack([np.ones(len(xy)), xy]), face_rise[settled].mean(axis=0), rcond=None)
    print(f"wall faces: {len(xy)}, plane through their rise: slope {coef[1]:.5f} along x, {coef[2]:.1e} along y")
    assert coef[1] == pytest.approx(-a / G, rel=rise_tol)
    assert abs(coef[2]) < 0.02 * a / G


@pytest.fixture(scope="module")
def modified_sine_result(foam, tmp_path_factory):
    work = tmp_path_factory.mktemp("cfd")
    settings = CFDSettings(
        mesh="smoke", geometry=DEFAULT_BOTTLE, work_dir=work, write_interval=0.01, keep_time_dirs=True
    )
    curve = universal_curve(MODIFIED_SINE, name="modified-sine")
    t0 = time.monotonic()
    result = CFDEvaluator(settings).evaluate([curve])[0]
    return result, time.monotonic() - t0


def test_modified_sine_smoke_evaluation(modified_sine_result):
    r, wall = modified_sine_result
    print(
        f"\nmodified sine, smoke: {r.status} H1 = {1e3 * r.H1:.2f} mm, H2 = {1e3 * r.H2:.2f} mm, "
        f"{r.info.cells} cells, {wall:.1f} s"
    )
    assert r.status in ("ok", "reached_top"), r.message
    assert r.units == "m"
    assert 0.005 < r.H1 < 0.040
    assert 0.0 < r.H2 <= r.H1
    assert wall < 90.0
    assert r.info.cells == castellate(DEFAULT_BOTTLE, PRESETS["smoke"]).cells
    assert r.info.h1_lower_bound == (r.status == "reached_top")
    # Fixed sampling <= 10 ms over [0, t_c], and H1 is the maximum of the series.
    assert r.t[0] == 0.0 and r.t[-1] == pytest.approx(1.5) and np.all(np.diff(r.t) <= 0.01 + 1e-12)
    assert r.series.max() == pytest.approx(r.H1, rel=1e-9)
    assert r.series[r.t >= 0.6].max() <= r.H2 + 1e-12
    assert abs(r.info.volume_drift) < VOLUME_TOL


def test_residual_sloshing_has_the_cylinder_mode_frequency(modified_sine_result):
    # h_max is an envelope over the surface (each side rises in turn), so it oscillates at
    # twice the first mode: f = sqrt(g k tanh(k h)) / 2 pi, k = 1.8412 / r, with the body
    # radius and the modelled depth at rest (linear potential flow; 3.5 % off on smoke).
    r, _ = modified_sine_result
    f_mode = cylinder_mode_frequency(DEFAULT_BOTTLE.body_radius, DEFAULT_BOTTLE.rest_level)
    assert dominant_frequency(r.t, r.series, 0.6) == pytest.approx(2 * f_mode, rel=0.06)


def test_evaluator_trims_the_case(foam, tmp_path):
    from sloshopt.physics.motion import MotionParams

    settings = CFDSettings(mesh="smoke", motion=MotionParams(t_c=0.5), t_r=0.45, work_dir=tmp_path)
    r = CFDEvaluator(settings).evaluate([universal_curve(MODIFIED_SINE)])[0]
    assert r.status == "ok", r.message
    case = Path(r.info.case_dir)
    assert not (case / "constant" / "polyMesh").exists()
    assert not [p for p in case.iterdir() if p.name.replace(".", "").isdigit()], "time directories left"
    assert (case / "0.orig").is_dir()
    assert (case / "log.interFoam.gz").is_file() and (case / "system" / "blockMeshDict").is_file()
    assert sum(p.stat().st_size for p in case.rglob("*") if p.is_file()) < 1_000_000
    assert r.info.trimmed_bytes > 0


def test_result_round_trips_through_json(modified_sine_result, tmp_path):
    r, _ = modified_sine_result
    back = read_result(write_result(r, tmp_path / "r.json"))
    assert back.status == r.status and back.H1 == pytest.approx(r.H1) and back.H2 == pytest.approx(r.H2)
    assert back.info.cells == r.info.cells and back.info.case_dir == r.info.case_dir
    np.testing.assert_allclose(back.series, r.series, rtol=1e-9)


def test_small_freeboard_gives_reached_top_with_lower_bound(foam, tmp_path):
    # 10 mm of freeboard in a cylinder: the modified sine's ~18 mm rise reaches the mouth.
    settings = CFDSettings(mesh="smoke", geometry=cylinder(height=0.035), work_dir=tmp_path)
    r = CFDEvaluator(settings).evaluate([universal_curve(MODIFIED_SINE)])[0]
    assert r.status == "reached_top", r.message
    assert r.info.h1_lower_bound is True
    assert 0.0 < r.info.t_top_s < 0.45
    assert r.H1 == pytest.approx(0.010, abs=0.0026)  # capped by the mouth, within a cell


def test_extraction_methods_agree(modified_sine_result):
    r, _ = modified_sine_result
    case = r.info.case_dir
    mon, fld = monitor_series(case), field_series(case)
    assert fld.t.size >= 150
    diffs, wall_diffs = [], []
    for k, tv in enumerate(fld.t[1:], start=1):
        i = int(np.argmin(np.abs(mon.t - tv)))
        assert abs(mon.t[i] - tv) < 1e-6, f"no monitor sample at written time {tv}"
        diffs.append(abs(mon.h[i] - fld.h[k]))
        wall_diffs.append(abs(mon.extra["wall_level"][i] - fld.extra["wall_level"][k]))
    print(
        f"\nextraction: max |monitor - field| = {max(diffs):.3g} m (wall level {max(wall_diffs):.3g} m) "
        f"over {len(diffs)} times"
    )
    assert max(diffs) < AGREEMENT_TOL and max(wall_diffs) < AGREEMENT_TOL
    assert r.info.extraction_max_diff_m == pytest.approx(max(diffs), abs=1e-12)
    # Not trivially equal: the level moved by millimetres.
    assert np.ptp(fld.h) > 0.005


def test_wall_limit_gives_timeout_verdict_not_exception(foam, tmp_path):
    settings = CFDSettings(mesh="smoke", work_dir=tmp_path, wall_limit_s=10.0)
    evaluator = CFDEvaluator(settings)
    r = evaluator.evaluate_one(universal_curve(MODIFIED_SINE), case_dir=tmp_path / "case")
    assert r.status == "timeout", r.message
    assert math.isnan(r.H1) and math.isnan(r.H2)
    assert r.info.wall_time_s < 30
    # Rerunning into the interrupted case starts afresh instead of failing on the old directory.
    again = evaluator.evaluate_one(universal_curve(MODIFIED_SINE), case_dir=tmp_path / "case")
    assert again.status == "timeout", again.message


def test_collapsing_time_step_is_stopped_as_diverged(foam, tmp_path):
    # A time step held at 2 us (a stand-in for a blow-up) is stopped within seconds, not at the wall limit.
    crawl = MeshPreset("crawl", 10, max_delta_t=2e-6)
    case = tmp_path / "case"
    write_case(case, cylinder(), crawl, at_rest(0.5), RunControl(end_time=0.5))
    t0 = time.monotonic()
    outcome = run_case(case, wall_limit_s=120, min_delta_t=5e-6)
    assert outcome.status == "diverged", outcome.message
    assert "time step collapsed" in outcome.message
    assert time.monotonic() - t0 < 60


def test_solver_verdicts_from_logs():
    banner = "trapFpe: Floating point exception trapping enabled (FOAM_SIGFPE).\n"
    ok = banner + "Time = 0.5\n\nExecutionTime = 1 s\n\nEnd\n"
    assert solver_verdict(ok, 0, 0.5)[0] == "ok"
    fpe = banner + "Time = 0.1\n#0  Foam::error::printStack(Foam::Ostream&)\n#1  Foam::sigFpe::sigHandler(int)\n"
    assert solver_verdict(fpe, -8, 0.5) == ("diverged", "solver diverged at t = 0.1 s (sigFpe::sigHandler)")
    assert solver_verdict(banner + "Time = 0.2\nCourant Number mean: nan max: nan\n", 1, 0.5)[0] == "diverged"
    assert solver_verdict(banner + "Time = 0.3\n", None, 0.5)[0] == "timeout"
    fatal = banner + "Time = 0\n--> FOAM FATAL ERROR:\ncannot find file\n"
    assert solver_verdict(fatal, 1, 0.5)[0] == "failed"
    assert solver_verdict(banner + "Time = 0.4\n\nEnd\n", 0, 0.5)[0] == "failed"  # stopped short of endTime


def test_settings_from_dict():
    s = CFDSettings.from_dict(
        {
            "mesh": "study",
            "geometry": {"shape": "cylinder", "neck_radius": 0.025, "shoulder_start": 0.075, "shoulder_end": 0.075},
            "motion": {"t_c": 1.5},
            "threads": 1,
        }
    )
    assert s.mesh_preset.name == "study" and s.geometry.shape == "cylinder"
    with pytest.raises(ValueError, match="unknown CFD setting.*treads"):
        CFDSettings.from_dict({"treads": 2})
    with pytest.raises(ValueError, match="geometry"):
        CFDSettings.from_dict({"geometry": {"radius": 0.02}})


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"threads": 0}, "threads"),
        ({"wall_limit_s": -1.0}, "wall_limit_s"),
        ({"mesh": "huge"}, "mesh"),
        ({"t_r": 2.0}, "t_r"),
        ({"write_interval": 0.0}, "write_interval"),
        ({"sample_interval": 0.02}, "sample_interval"),
        ({"table_dt": 0.1}, "table_dt"),
        ({"keep_time_dirs": "yes"}, "keep_time_dirs"),
        ({"drive": "mrf"}, "drive"),
        ({"work_dir": ""}, "work_dir"),
        ({"geometry": BottleGeometry(rest_level=0.026)}, "rest_level"),
    ],
)
def test_bad_settings_name_the_field(kwargs, field):
    with pytest.raises(ValueError, match=field):
        CFDSettings(**kwargs)


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"rest_level": 0.08}, "geometry.rest_level"),
        ({"neck_radius": 0.03}, "geometry.neck_radius"),
        ({"shoulder_start": 0.02}, "geometry.shoulder_start"),
        ({"body_radius": -1.0}, "geometry.body_radius"),
        ({"shape": "cone"}, "geometry.shape"),
        ({"height": float("nan")}, "geometry.height"),
    ],
)
def test_bad_geometry_names_the_field(kwargs, field):
    with pytest.raises(GeometryError, match=field):
        BottleGeometry(**kwargs)
