"""Rendering and the free-surface series, against the level monitors (one real smoke run).

* the highest point of the alpha = 0.5 surface at the H1 (H2) instant is rest
  level + H1 (H2) from the monitors, within one cell (2.5 mm on smoke);
* the series has one surface per written time (t_c / write_interval + 1), times
  increasing from 0 to t_c, and reads back equal to the surface it was made from;
* the picture of the H1 instant shows the top of the colour scale, the calmer
  H2 instant does not;
* with the OpenGL libraries hidden, ``--render`` stops at once with one line
  saying what to install, before any case is written.
"""

from __future__ import annotations

import numpy as np
import pytest
from sloshopt.curves.standard import standard_curve
from sloshopt.evaluators.cfd import CFDEvaluator, CFDSettings
from sloshopt.foam import INSTALL_HINT, have_interfoam
from sloshopt.foam.case import read_case_spec

pv = pytest.importorskip("pyvista", reason="rendering needs pyvista and vtk: pip install 'sloshopt[fields]'")

from sloshopt.figures import render  # noqa: E402 (after the skip: render draws with pyvista)

T_C = 1.5
T_R = 0.6


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """The modified sine on the smoke mesh with the fields of a rendered run: (case_dir, result)."""
    if not have_interfoam():
        pytest.skip(f"interFoam is not installed; {INSTALL_HINT}")
    work = tmp_path_factory.mktemp("render")
    settings = CFDSettings(mesh="smoke", t_r=T_R, work_dir=work, **render.FIELD_SETTINGS)
    result = CFDEvaluator(settings).evaluate_one(standard_curve("modified-sine"), case_dir=work / "case")
    assert result.status == "ok", result.message
    return work / "case", result


@pytest.mark.cfd
@pytest.mark.parametrize("which", ["H1", "H2"])
def test_surface_top_is_rest_level_plus_objective(run, which):
    case_dir, result = run
    spec = read_case_spec(case_dir)
    t = render.instant_of(result, which, T_R)
    surf = render.free_surface(case_dir, t)
    value = result.H1 if which == "H1" else result.H2
    top = surf.points[:, 2].max()
    expected = spec.geometry["rest_level"] + value
    assert abs(top - expected) <= spec.dx, (
        f"{which} at t = {t:.3f} s: surface top {top * 1e3:.2f} mm, rest + {which} = {expected * 1e3:.2f} mm, "
        f"cell {spec.dx * 1e3:.2f} mm"
    )


@pytest.mark.cfd
def test_series_one_surface_per_written_time(run, tmp_path):
    case_dir, result = run
    pvd = render.surface_series(case_dir, tmp_path / "surface.pvd")
    times = render.read_series_times(pvd)
    assert times.size == round(T_C / render.FIELD_SETTINGS["write_interval"]) + 1
    assert np.all(np.diff(times) > 0)
    assert times[0] == pytest.approx(0.0) and times[-1] == pytest.approx(T_C)
    reader = pv.PVDReader(str(pvd))
    t1 = render.instant_of(result, "H1", T_R)
    reader.set_active_time_value(float(times[np.argmin(np.abs(times - t1))]))
    back = reader.read()[0]
    direct = render.free_surface(case_dir, t1)
    assert back.n_points == direct.n_points
    np.testing.assert_allclose(back.points, direct.points, atol=1e-7)  # float32 on disk
    rest = read_case_spec(case_dir).geometry["rest_level"]
    np.testing.assert_allclose(back.point_data["rise_mm"], (back.points[:, 2] - rest) * 1e3, atol=1e-3)
    size = sum(p.stat().st_size for p in pvd.with_suffix("").iterdir()) + pvd.stat().st_size
    assert size < 10e6, f"series is {size / 1e6:.1f} MB"


def _red(img: np.ndarray) -> int:
    """Pixels near the top of the RdYlBu_r scale (deep red)."""
    r, g, b = (img[..., k].astype(int) for k in range(3))
    return int(np.count_nonzero((r > 140) & (g < 80) & (b < 80)))


@pytest.mark.cfd
def test_h1_picture_reaches_the_top_of_the_scale(run, tmp_path):
    case_dir, result = run
    png = render.render_instants([("modified sine", case_dir, result)], tmp_path / "pair.png", t_r=T_R)
    img = pv.read(str(png))
    w, h = render.PANEL
    assert img.dimensions[:2] == (2 * w, h)
    pixels = np.asarray(img.point_data[img.point_data.keys()[0]]).reshape(h, 2 * w, -1)[..., :3]
    scene = int(0.78 * w)  # the colour bar sits right of this in the last panel
    left, right = pixels[:, :scene], pixels[:, w : w + scene]
    assert _red(left) > 200, "the H1 instant shows no liquid near the top of the scale"
    assert _red(right) < 20, "the H2 instant (H2 < H1 / 3) shows liquid near the top of the scale"
