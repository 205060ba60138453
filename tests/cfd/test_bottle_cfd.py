"""Bottles given as files, in CFD (smoke mesh, the modified sine): the built-in bottle as a profile CSV
gives the built-in's H1, H2 (the same cells: identical, held within 2 %; as an STL it writes the very
same case, ``test_bottle_surface``), and the example bottles run with topoSet keeping the mesher's
layout, cell for cell in number."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import smoke_run, subset_cells
from sloshopt.foam import DEFAULT_BOTTLE, PRESETS, castellate
from sloshopt.foam.geometry import read_bottle

pytestmark = pytest.mark.cfd

CASES = Path(__file__).resolve().parents[2] / "cases"


@pytest.fixture
def built_in(foam, tmp_path_factory):
    return smoke_run(DEFAULT_BOTTLE, tmp_path_factory.mktemp("built-in"))


def test_default_profile_gives_the_built_in_h1_h2(built_in, tmp_path):
    r = smoke_run(read_bottle(CASES / "profiles" / "default_bottle.csv", DEFAULT_BOTTLE.rest_level), tmp_path)
    print(
        f"\nbuilt-in H1 {1e3 * built_in.H1:.3f} mm H2 {1e3 * built_in.H2:.3f} mm; "
        f"profile H1 {1e3 * r.H1:.3f} mm H2 {1e3 * r.H2:.3f} mm"
    )
    assert built_in.status == r.status == "ok", (built_in.message, r.message)
    assert r.info.cells == built_in.info.cells == subset_cells(r)
    assert r.H1 == pytest.approx(built_in.H1, rel=0.02)
    assert r.H2 == pytest.approx(built_in.H2, rel=0.02)


@pytest.mark.parametrize(
    "path, rest",
    [(CASES / "profiles" / "tall_neck.csv", 0.03), (CASES / "surfaces" / "oval_flask.stl", 0.025)],
    ids=["tall-neck", "oval-flask"],
)
def test_example_bottle_runs(foam, path, rest, tmp_path):
    geometry = read_bottle(path, rest)
    r = smoke_run(geometry, tmp_path)
    print(f"\n{path.name}: {r.status} H1 {1e3 * r.H1:.2f} mm H2 {1e3 * r.H2:.2f} mm, {r.info.cells} cells")
    assert r.status == "ok", r.message
    assert r.info.cells == castellate(geometry, PRESETS["smoke"]).cells == subset_cells(r)
    assert abs(r.info.volume_drift) < 1e-4
    assert 0.0 < r.H2 <= r.H1 < geometry.height - geometry.rest_level
