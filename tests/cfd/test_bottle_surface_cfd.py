"""A bottle given as a surface, in CFD: a box sloshes at the rectangular tank's frequency."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import smoke_run, subset_cells, write_box_stl

pv = pytest.importorskip("pyvista", reason="surface bottles need the fields extra (pyvista, meshio)")
pytest.importorskip("meshio", reason="surface bottles need the fields extra (pyvista, meshio)")

from sloshopt.foam import PRESETS, castellate  # noqa: E402
from sloshopt.foam.geometry import read_surface  # noqa: E402
from sloshopt.physics.motion import MotionParams  # noqa: E402


@pytest.mark.cfd
def test_box_bottle_sloshes_along_the_motion_at_the_tank_frequency(foam, tmp_path):
    a, b = 0.025, 0.015  # across and along the motion, m: 50 x 30 mm
    from sloshopt.foam.levels import wall_face_levels
    from sloshopt.physics.spectra import cylinder_mode_frequency, fitted_frequency, tank_mode_frequency

    geometry = read_surface(write_box_stl(tmp_path / "box.stl", a, b, 0.06), 0.025)
    r = smoke_run(geometry, tmp_path / "run", MotionParams(theta_f=0.01))
    assert r.status == "ok", r.message
    assert r.info.cells == castellate(geometry, PRESETS["smoke"]).cells == subset_cells(r)
    # The rise at the middle of the end wall ahead (y = +b, the two faces at x = +-dx/2): the lateral forcing
    # excites the modes cos(n pi (y + b) / 2b) there; the frame's turning excites modes odd in x, zero there.
    t, xy, rise = wall_face_levels(r.info.case_dir)
    middle = np.isclose(xy[:, 1], xy[:, 1].max()) & (np.abs(xy[:, 0]) < geometry.body_radius / 10)
    assert middle.sum() == 2
    f = fitted_frequency(t, rise[:, middle].mean(axis=1), 0.6)
    along = tank_mode_frequency(2 * b, 0.025, sigma=0.0728)
    across = tank_mode_frequency(2 * a, 0.025, sigma=0.0728)
    equal_area = cylinder_mode_frequency(float(geometry.radius(0.025)), 0.025)
    print(
        f"\nbox {2e3 * a:.0f} x {2e3 * b:.0f} mm: end wall at {f:.4f} Hz; tank along the motion {along:.4f} Hz "
        f"({100 * (f / along - 1):+.2f} %; {tank_mode_frequency(2 * b, 0.025):.4f} Hz without capillarity), "
        f"across {across:.4f} Hz, equal-area cylinder {equal_area:.4f} Hz"
    )
    # smoke: 12 cells along the motion, measured +2.6 % (+1.0 % on study, +0.4 % on fine:
    # benchmarks/validation/box_tank_frequency.py).
    assert f == pytest.approx(along, rel=0.03)
    assert abs(f - along) < min(abs(f - across), abs(f - equal_area)) / 4
