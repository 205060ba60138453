"""Bottles given as closed surfaces (``foam.surface``, ``foam.geometry.read_surface``), axisymmetric or not.

* The built-in bottle lofted into an STL castellates to exactly its cells on
  every preset and writes the built-in's case byte for byte; a box bottle keeps exactly the
  cells inside it; the equal-area radius of a lofted ellipse is the polygon's
  known area.
* Every bad surface exits 2 with one stderr line naming the file, before any
  case is written.
* In CFD (``cfd``): a box bottle at small amplitude sloshes at the frequency of
  a rectangular tank along the motion (y), not across it and not at its
  equal-area cylinder's, within 3 % on ``smoke``.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import assert_bottle_refused, write_box_stl

pv = pytest.importorskip("pyvista", reason="surface bottles need the fields extra (pyvista, meshio)")
pytest.importorskip("meshio", reason="surface bottles need the fields extra (pyvista, meshio)")

from sloshopt.cli import main  # noqa: E402
from sloshopt.curves.standard import standard_curve  # noqa: E402
from sloshopt.evaluators.cfd import CFDSettings  # noqa: E402
from sloshopt.foam import DEFAULT_BOTTLE, PRESETS, BottleGeometry, GeometryError, castellate  # noqa: E402
from sloshopt.foam.geometry import read_surface  # noqa: E402
from sloshopt.foam.loft import loft, write_surface  # noqa: E402
from sloshopt.foam.mesh import MIN_CELLS_ACROSS, cells_across  # noqa: E402
from sloshopt.physics.motion import MotionParams  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
FLASK = ROOT / "cases" / "surfaces" / "oval_flask.stl"


def _round(path: Path, z, r, n_phi: int = 96) -> Path:
    return write_surface(path, *loft(z, r, r, 2.0, n_phi=n_phi))


def test_default_surface_is_the_built_in_bottle_cell_for_cell(default_bottle_stl):
    g = read_surface(default_bottle_stl, DEFAULT_BOTTLE.rest_level)
    assert (g.shape, g.body_radius, g.height) == ("surface", DEFAULT_BOTTLE.body_radius, DEFAULT_BOTTLE.height)
    z = np.linspace(0.0, DEFAULT_BOTTLE.height, 3001)
    # Linear rows (1.2 um from the cosine) and 720 chords (sag 0.24 um): the equal-area radius within 2 um.
    assert np.max(np.abs(g.radius(z) - DEFAULT_BOTTLE.radius(z))) < 2e-6
    for name in ("smoke", "study", "fine"):
        a, b = castellate(DEFAULT_BOTTLE, PRESETS[name]), castellate(g, PRESETS[name])
        assert np.array_equal(a.keep, b.keep) and a.groups == b.groups and a.n == b.n, name


def test_default_surface_writes_the_built_in_case(default_bottle_stl, tmp_path):
    # The same cells make the same dictionaries, byte for byte: the CFD run cannot differ.
    from sloshopt.foam import acceleration
    from sloshopt.foam.case import CASE_JSON, write_case

    table = acceleration.from_curve(standard_curve("modified-sine").samples, MotionParams(), t_end=1.5)
    write_case(tmp_path / "built-in", DEFAULT_BOTTLE, PRESETS["smoke"], table)
    write_case(
        tmp_path / "surface", read_surface(default_bottle_stl, DEFAULT_BOTTLE.rest_level), PRESETS["smoke"], table
    )
    files = sorted(p.relative_to(tmp_path / "built-in") for p in (tmp_path / "built-in").rglob("*") if p.is_file())
    assert len(files) > 10 and Path("system/topoSetDict.groups") in files
    for name in files:
        if name.name != CASE_JSON:
            assert (tmp_path / "surface" / name).read_bytes() == (tmp_path / "built-in" / name).read_bytes(), name


def test_box_bottle_keeps_exactly_the_cells_inside(tmp_path):
    # Half-widths 25 x 15 mm, 60 mm tall: on smoke (2.5 mm cells) 20 x 12 columns of 24 cells.
    g = read_surface(write_box_stl(tmp_path / "box.stl", 0.025, 0.015, 0.060), 0.025)
    layout = castellate(g, PRESETS["smoke"])
    assert layout.n == (20, 20, 24) and layout.cells == 20 * 12 * 24
    assert layout.groups == ((24, 240),)
    assert np.all(layout.keep[:, 4:16, :]) and not layout.keep[:, :4].any() and not layout.keep[:, 16:].any()
    assert np.all(cells_across(layout.keep) == 20)
    # A section of 50 x 30 mm has the area of a circle of radius sqrt(4 a b / pi).
    np.testing.assert_allclose(g.radius([0.0, 0.03, 0.06]), np.sqrt(4 * 0.025 * 0.015 / np.pi), rtol=1e-6)
    assert g.liquid_volume() == pytest.approx(0.05 * 0.03 * 0.025, rel=1e-6)


def test_equal_area_radius_of_a_lofted_ellipse(tmp_path):
    # An ellipse of half-axes a, b has the area pi a b; 720 chords take less than 1e-4 of it.
    a, b = 0.02, 0.012
    g = read_surface(write_surface(tmp_path / "e.obj", *loft([0.0, 0.05], a, b, 2.0, n_phi=720)), 0.02)
    np.testing.assert_allclose(g.radius([0.0, 0.025, 0.05]), np.sqrt(a * b), rtol=5e-5)
    assert g.body_radius == a and g.height == 0.05


def test_sloshing_mode_of_a_box_is_the_tank_mode_along_the_motion(tmp_path):
    # 50 mm across (x), 30 mm along the motion (y): cos(pi (y + b) / 2b), k = pi / 2b, not the equal-area
    # cylinder's 1.8412 / sqrt(4 a b / pi) (12 % lower) nor the mode across (pi / 2a).
    a, b = 0.025, 0.015
    g = read_surface(write_box_stl(tmp_path / "box.stl", a, b, 0.06), 0.025)
    assert g.mode_wavenumber(0.025) == pytest.approx(np.pi / (2 * b), rel=1e-3)
    assert DEFAULT_BOTTLE.mode_wavenumber(0.025) == pytest.approx(1.8411837813406593 / 0.025, rel=1e-12)
    with pytest.raises(GeometryError, match=r"box\.stl: a liquid surface at z = 0\.07 m is outside \(0, 0\.06\]"):
        g.mode_wavenumber(0.07)


def _bad(kind: str, tmp_path: Path) -> Path:
    """A bad surface file (or a path that is not one)."""
    path = tmp_path / "bottle.stl"
    if kind == "missing":
        return path
    if kind == "directory":
        path.mkdir()
    elif kind == "garbage":
        path.write_bytes(b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR" * 20)
    elif kind == "text":
        path.write_text("not a surface\n")
    elif kind == "no_faces":
        import meshio

        path = tmp_path / "bottle.vtu"
        meshio.write(path, meshio.Mesh(np.eye(3), [("line", np.array([[0, 1], [1, 2]]))]))
    elif kind == "open":
        box = pv.Box(bounds=(-0.025, 0.025, -0.025, 0.025, 0.0, 0.06)).triangulate()
        box.extract_cells(np.arange(1, box.n_cells)).extract_surface(algorithm="dataset_surface").save(str(path))
    elif kind == "non_manifold":  # two boxes sharing one edge
        one = pv.Box(bounds=(-0.02, 0.0, -0.02, 0.0, 0.0, 0.06)).triangulate()
        (one + one.translate((0.02, 0.02, 0.0))).save(str(path))
    elif kind == "lifted":
        write_box_stl(path, 0.025, 0.025, 0.06, shift=(0.0, 0.0, 0.001))
    elif kind == "millimetres":
        write_box_stl(path, 25.0, 25.0, 60.0)
    elif kind == "narrow_neck":
        _round(path, [0.0, 0.03, 0.04, 0.05], [0.025, 0.025, 0.0035, 0.0035])
    elif kind == "waist":
        _round(path, [0.0, 0.03, 0.04, 0.05, 0.06], [0.025, 0.025, 0.012, 0.02, 0.02])
    elif kind == "wider_above_cut":
        _round(path, [0.0, 0.03, 0.06], [0.02, 0.025, 0.025])
    else:
        assert kind in ("rest_above_mouth", "rest_off_grid"), kind
        write_box_stl(path, 0.025, 0.025, 0.06)
    return path


BAD = [  # kind, rest level (m), words the one-line message must hold
    ("missing", 0.025, "no such surface file"),
    ("directory", 0.025, "cannot read the surface"),
    ("garbage", 0.025, "not a surface meshio can read"),
    ("text", 0.025, "not a surface meshio can read"),
    ("no_faces", 0.025, "holds no triangles or polygons"),
    ("open", 0.025, "is not closed (3 open edges)"),
    ("non_manifold", 0.025, "is not manifold"),
    ("lifted", 0.025, "the lowest point is at z = 0.001 m"),
    ("millimetres", 0.025, "a file in mm needs scaling by 0.001"),
    ("narrow_neck", 0.025, f"keeps 2 cells across the bottle, at least {MIN_CELLS_ACROSS} are needed"),
    ("waist", 0.025, "the bottle widens again above a narrowing, at z = 0.04"),
    ("wider_above_cut", 0.025, "every column of mesh 'smoke' must start at the bottom cut"),
    ("rest_above_mouth", 0.07, "below the mouth (z = 0.06 m)"),
    ("rest_off_grid", 0.026, "must lie on a cell face of mesh 'smoke'"),
]


@pytest.mark.parametrize("kind, rest, words", BAD, ids=[b[0] for b in BAD])
def test_bad_surface_exits_2_with_one_line_before_any_case(kind, rest, words, tmp_path, capsys):
    assert_bottle_refused(_bad(kind, tmp_path), rest, words, tmp_path, capsys)


def test_surface_in_a_config_is_relative_and_its_record_is_checked(tmp_path, monkeypatch):
    (tmp_path / "bottles").mkdir()
    write_box_stl(tmp_path / "bottles" / "box.stl", 0.025, 0.015, 0.06)
    monkeypatch.chdir(tmp_path)
    s = CFDSettings.from_dict({"mesh": "smoke", "geometry": {"surface": "bottles/box.stl", "rest_level": 0.025}})
    assert s.geometry.shape == "surface" and castellate(s.geometry, PRESETS["smoke"]).cells == 20 * 12 * 24
    record = json.loads(json.dumps(s.geometry.as_dict()))
    assert BottleGeometry.from_dict(record) == s.geometry
    write_box_stl(tmp_path / "bottles" / "box.stl", 0.025, 0.0125, 0.06)  # the file changes under the record
    with pytest.raises(GeometryError, match="changed since this bottle was recorded"):
        BottleGeometry.from_dict(record)
    with pytest.raises(GeometryError, match=re.escape("geometry.surface gives the whole shape; drop height")):
        BottleGeometry.from_dict({"surface": "bottles/box.stl", "rest_level": 0.025, "height": 0.06})


def test_evaluate_config_takes_a_surface_bottle(tmp_path, capsys):
    config = tmp_path / "study.yaml"
    config.write_text(
        yaml.safe_dump(
            {
                "evaluator": "cfd",
                "cfd": {"mesh": "smoke", "geometry": {"surface": str(_bad("waist", tmp_path)), "rest_level": 0.025}},
            }
        )
    )
    assert main(["evaluate", "modified-sine", "--config", str(config), "--out", str(tmp_path / "out")]) == 2
    assert "widens again" in capsys.readouterr().err and not (tmp_path / "out").exists()


def test_plot_bottle_draws_both_sections_of_a_surface(tmp_path):
    from sloshopt.figures.bottle import plot_bottle, section

    g = read_surface(FLASK, 0.025)
    drawn = plot_bottle(g, PRESETS["smoke"], tmp_path / "flask.png")
    assert (tmp_path / "flask.png").stat().st_size > 10_000
    layout = castellate(g, PRESETS["smoke"])
    ux, zx, liquid_x = section(layout, "x")
    uy, zy, liquid_y = section(layout, "y")
    assert drawn["section_cells"] == ux.size + uy.size and drawn["cells"] == layout.cells
    # Below the shoulder the flask is 50 mm across x and 30 mm across y: 20 and 12 cells of 2.5 mm, 10 layers of liquid.
    assert liquid_x.sum() == 20 * 10 and liquid_y.sum() == 12 * 10
    assert (
        main(
            [
                "plot",
                "--bottle",
                str(FLASK),
                "--rest-level",
                "0.025",
                "--mesh",
                "smoke",
                "-o",
                str(tmp_path / "cli.png"),
            ]
        )
        == 0
    )
