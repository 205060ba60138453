"""The user's bottle: profile CSVs (``foam.geometry.read_profile``), their validation,
``evaluate --bottle/--rest-level/--config`` and ``plot --bottle``.

Every bad profile exits 2 with one stderr line naming the file and the problem,
before any case directory is written.  The default bottle given as a CSV
(``cases/profiles/default_bottle.csv``) castellates to exactly the built-in
shape's cells on every mesh, so its CFD H1, H2 equal the built-in's
(``test_bottle_cfd``).
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import assert_bottle_refused
from sloshopt.cli import main
from sloshopt.evaluators.cfd import CFDSettings
from sloshopt.foam import DEFAULT_BOTTLE, PRESETS, BottleGeometry, GeometryError, castellate
from sloshopt.foam.geometry import read_profile
from sloshopt.foam.mesh import MIN_CELLS_ACROSS
from sloshopt.physics.pendulum import PendulumParams

PROFILES = Path(__file__).resolve().parents[2] / "cases" / "profiles"
DEFAULT_CSV = PROFILES / "default_bottle.csv"
TALL_CSV = PROFILES / "tall_neck.csv"
GOOD_ROWS = "0,0.025\n0.03,0.025\n0.05,0.0125\n0.075,0.0125\n"


def _bad(kind: str, tmp_path: Path) -> Path:
    """A bad profile file (or a path that is not one)."""
    path = tmp_path / "bottle.csv"
    text = {
        "header": "z,r\n" + GOOD_ROWS,
        "empty": "# only a comment\n",
        "non_numeric": "z_m,r_m\n0,0.025\n0.03,abc\n0.075,0.0125\n",
        "three_values": "z_m,r_m\n0,0.025,1\n0.075,0.0125\n",
        "one_row": "z_m,r_m\n0,0.025\n",
        "not_increasing": "z_m,r_m\n0,0.025\n0.04,0.025\n0.04,0.0125\n0.075,0.0125\n",
        "decreasing": "z_m,r_m\n0,0.025\n0.05,0.02\n0.03,0.0125\n0.075,0.0125\n",
        "not_from_zero": "z_m,r_m\n0.01,0.025\n0.075,0.0125\n",
        "negative_radius": "z_m,r_m\n0,0.025\n0.05,-0.01\n0.075,0.0125\n",
        "zero_radius": "z_m,r_m\n0,0.025\n0.05,0\n0.075,0.0125\n",
        "wider_than_cut": "z_m,r_m\n0,0.025\n0.03,0.027\n0.075,0.0125\n",
        "body_too_wide": "z_m,r_m\n0,0.6\n0.075,0.3\n",
        "narrow_neck": "z_m,r_m\n0,0.025\n0.04,0.025\n0.05,0.003\n0.075,0.003\n",
        "nan": "z_m,r_m\n0,0.025\n0.05,nan\n0.075,0.0125\n",
        "inf": "z_m,r_m\n0,0.025\ninf,0.02\n",
    }.get(kind)
    if text is not None:
        path.write_text(text)
    elif kind == "binary":
        path.write_bytes(b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR")
    elif kind == "directory":
        path.mkdir()
    else:
        assert kind in ("missing", "rest_above_mouth", "rest_below_cut", "rest_off_grid"), kind
        if kind != "missing":
            path.write_text("z_m,r_m\n" + GOOD_ROWS)
    return path


BAD = [  # kind, rest level (m), words the one-line message must hold
    ("missing", 0.025, "no such profile file"),
    ("directory", 0.025, "cannot read the profile"),
    ("binary", 0.025, "binary"),
    ("empty", 0.025, "empty profile"),
    ("header", 0.025, "header must be z_m,r_m"),
    ("non_numeric", 0.025, "line 3: 'abc' is not a number"),
    ("three_values", 0.025, "line 2 has 3 values"),
    ("one_row", 0.025, "at least 2 rows"),
    ("not_increasing", 0.025, "z must increase strictly"),
    ("decreasing", 0.025, "z = 0.03 m on line 4 follows 0.05 m"),
    ("not_from_zero", 0.025, "z must start at 0"),
    ("negative_radius", 0.025, "radius must be > 0, got -0.01 m on line 3"),
    ("zero_radius", 0.025, "radius must be > 0, got 0 m on line 3"),
    ("wider_than_cut", 0.025, "radius 0.027 m on line 3 exceeds the body radius at the cut"),
    ("body_too_wide", 0.025, "radius at the cut must be in [0.002, 0.5] m"),
    ("narrow_neck", 0.025, f"keeps 2 cells across the bottle, at least {MIN_CELLS_ACROSS} are needed"),
    ("nan", 0.025, "r_m on line 3 is not finite"),
    ("inf", 0.025, "z_m on line 3 is not finite"),
    ("rest_above_mouth", 0.08, "below the mouth (z = 0.075 m)"),
    ("rest_below_cut", -0.01, "above the cut"),
    ("rest_off_grid", 0.026, "must lie on a cell face of mesh 'smoke'"),
]


@pytest.mark.parametrize("kind, rest, words", BAD, ids=[b[0] for b in BAD])
def test_bad_profile_exits_2_with_one_line_before_any_case(kind, rest, words, tmp_path, capsys):
    assert_bottle_refused(_bad(kind, tmp_path), rest, words, tmp_path, capsys)


@pytest.mark.parametrize("kind, rest, words", [b for b in BAD if b[0] in ("narrow_neck", "rest_above_mouth")])
def test_bad_profile_in_a_config_and_in_plot(kind, rest, words, tmp_path, capsys):
    path = _bad(kind, tmp_path)
    config = tmp_path / "study.yaml"
    config.write_text(
        yaml.safe_dump(
            {"evaluator": "cfd", "cfd": {"mesh": "smoke", "geometry": {"profile": str(path), "rest_level": rest}}}
        )
    )
    assert main(["evaluate", "modified-sine", "--config", str(config), "--out", str(tmp_path / "out")]) == 2
    assert (
        main(
            ["plot", "--bottle", str(path), "--rest-level", str(rest), "--mesh", "smoke", "-o", str(tmp_path / "b.png")]
        )
        == 2
    )
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 2 and all(str(path) in ln and words in ln for ln in lines), lines
    assert not (tmp_path / "out").exists() and not (tmp_path / "b.png").exists()


def test_default_profile_is_the_built_in_bottle_cell_for_cell():
    profile = read_profile(DEFAULT_CSV, DEFAULT_BOTTLE.rest_level)
    z = np.linspace(0.0, DEFAULT_BOTTLE.height, 30001)
    # Linear interpolation of the 0.25 mm shoulder rows: within (dz)^2 r'' / 8 = 1.2 um of the cosine.
    assert np.max(np.abs(profile.radius(z) - DEFAULT_BOTTLE.radius(z))) < 1.3e-6
    for mesh in PRESETS.values():
        a, b = castellate(DEFAULT_BOTTLE, mesh), castellate(profile, mesh)
        assert np.array_equal(a.keep, b.keep) and a.groups == b.groups and a.n == b.n, mesh.name


def test_profile_radius_is_linear_between_rows_and_nan_outside():
    g = BottleGeometry.from_profile([0.0, 0.04, 0.06], [0.02, 0.02, 0.01], 0.02)
    assert (g.body_radius, g.neck_radius, g.height) == (0.02, 0.01, 0.06)
    np.testing.assert_allclose(g.radius([0.0, 0.02, 0.045, 0.05, 0.06]), [0.02, 0.02, 0.0175, 0.015, 0.01])
    assert np.isnan(g.radius(-1e-4)) and np.isnan(g.radius(0.0601))


def test_profile_round_trips_through_the_case_record(tmp_path):
    g = read_profile(TALL_CSV, 0.03)
    back = BottleGeometry.from_dict(json.loads(json.dumps(g.as_dict())))
    assert back == g and back.profile == str(TALL_CSV)


def test_config_profile_is_relative_to_the_working_directory(tmp_path, monkeypatch):
    (tmp_path / "bottles").mkdir()
    (tmp_path / "bottles" / "mine.csv").write_text(TALL_CSV.read_text())
    monkeypatch.chdir(tmp_path)
    s = CFDSettings.from_dict({"mesh": "smoke", "geometry": {"profile": "bottles/mine.csv", "rest_level": 0.03}})
    assert s.geometry.shape == "profile" and s.geometry.height == pytest.approx(0.110)
    assert (
        castellate(s.geometry, PRESETS["smoke"]).cells
        == castellate(read_profile(TALL_CSV, 0.03), PRESETS["smoke"]).cells
    )


def test_settings_from_snakemake_config_strings_equal_the_numbers(tmp_path, monkeypatch):
    """Snakemake's --config passes every scalar nested in a mapping as a string: 'cfd={geometry:
    {rest_level: 0.024}}' must give the same settings as the number, and a word still names its field."""
    import snakemake.cli

    monkeypatch.chdir(PROFILES.parent.parent)
    parsed = snakemake.cli.parse_config(
        [
            "cfd={t_r: 0.7, keep_time_dirs: true, "
            "geometry: {profile: cases/profiles/narrow.csv, rest_level: 0.024}, "
            "motion: {t_f: 0.405}, mesh: {name: m, cells_per_radius: 10, max_co: 0.4}}"
        ]
    )["cfd"]
    assert parsed["geometry"]["rest_level"] == "0.024"  # what the workflow receives
    s = CFDSettings.from_dict(parsed)
    assert (s.geometry.rest_level, s.t_r, s.keep_time_dirs, s.motion.t_f) == (0.024, 0.7, True, 0.405)
    assert (s.mesh_preset.cells_per_radius, s.mesh_preset.max_co) == (10, 0.4) and isinstance(
        s.mesh_preset.cells_per_radius, int
    )
    assert s.geometry == read_profile("cases/profiles/narrow.csv", 0.024)
    with pytest.raises(GeometryError, match="rest_level must be a finite number, got 'deep'"):
        CFDSettings.from_dict({"geometry": {"profile": "cases/profiles/narrow.csv", "rest_level": "deep"}})


@pytest.mark.parametrize(
    "data, words",
    [
        ({"profile": "x.csv"}, "rest_level (m above the cut) is required"),
        ({"profile": "x.csv", "rest_level": 0.02, "body_radius": 0.03}, "drop body_radius"),
        ({"profile": "x.csv", "rest_level": 0.02, "shape": "cylinder"}, "drop shape"),
    ],
)
def test_profile_config_fields(data, words):
    with pytest.raises(GeometryError, match=re.escape(words)):
        BottleGeometry.from_dict(data)


def test_mouth_between_cell_faces_is_rounded_down_to_the_grid():
    # 2.5 mm cells: a mouth at 74 mm puts the mesh top on the face at 72.5 mm, less than a cell below.
    g = BottleGeometry.from_profile([0.0, 0.074], [0.025, 0.025], 0.025)
    layout = castellate(g, PRESETS["smoke"])
    assert layout.top == pytest.approx(0.0725) and layout.n[2] == 29


def test_neck_limit_is_the_stated_cell_count():
    # Smoke cells 2.5 mm: a neck of radius 2 dx = 5 mm keeps 4 cells across; 3.5 mm keeps 2 and is refused.
    ok = BottleGeometry.from_profile([0.0, 0.03, 0.04, 0.05], [0.025, 0.025, 0.005, 0.005], 0.025)
    layout = castellate(ok, PRESETS["smoke"])
    assert layout.keep[:, layout.n[1] // 2, :].sum(axis=1).min() == MIN_CELLS_ACROSS
    with pytest.raises(GeometryError, match="keeps 2 cells across"):
        castellate(
            BottleGeometry.from_profile([0.0, 0.03, 0.04, 0.05], [0.025, 0.025, 0.0035, 0.0035], 0.025),
            PRESETS["smoke"],
        )


def test_plot_bottle_draws_the_kept_cells(tmp_path):
    from sloshopt.figures.bottle import half_section

    out = tmp_path / "tall.png"
    assert main(["plot", "--bottle", str(TALL_CSV), "--rest-level", "0.03", "--mesh", "smoke", "-o", str(out)]) == 0
    assert out.stat().st_size > 10_000
    layout = castellate(read_profile(TALL_CSV, 0.03), PRESETS["smoke"])
    x0, z0, liquid = half_section(layout)
    # 10 cells across the half body below the rest level (12 layers of 2.5 mm), all liquid.
    assert liquid.sum() == 10 * 12 and np.all(z0[liquid] < 0.03)
    # Every drawn cell lies inside the profile, and the section holds every kept cell of its row.
    r_centre = np.hypot(x0 + 0.5 * layout.dx, 0.5 * layout.dx)
    assert np.all(r_centre < layout.geometry.radius(z0 + 0.5 * layout.dx))
    assert x0.size == layout.keep[:, layout.n[1] // 2, layout.n[0] // 2 :].sum()


def test_evaluate_config_takes_the_machine_from_the_study_config(tmp_path, capsys):
    config = tmp_path / "machine.yaml"
    config.write_text(yaml.safe_dump({"evaluator": "surrogate", "theta_f": 0.2, "t_r": 0.8, "R_w": 0.3}))
    assert main(["evaluate", "modified-sine", "--config", str(config), "--json"]) == 0
    from_config = json.loads(capsys.readouterr().out)
    assert main(["evaluate", "modified-sine", "--json"]) == 0
    default = json.loads(capsys.readouterr().out)
    from sloshopt.curves.standard import standard_curve
    from sloshopt.evaluators import SurrogateEvaluator
    from sloshopt.physics.motion import MotionParams
    from sloshopt.physics.pendulum import PendulumParams

    direct = SurrogateEvaluator(MotionParams(R_w=0.3, theta_f=0.2), PendulumParams(), 0.8).evaluate(
        [standard_curve("modified-sine")]
    )[0]
    assert from_config["H1"] == pytest.approx(direct.H1, rel=1e-12)
    assert from_config["H2"] == pytest.approx(direct.H2, rel=1e-12)
    assert from_config["H1"] != pytest.approx(default["H1"], rel=1e-3)


def test_evaluate_bottle_needs_the_cfd_evaluator(capsys):
    assert main(["evaluate", "modified-sine", "--bottle", str(TALL_CSV)]) == 2
    assert "need --evaluator cfd" in capsys.readouterr().err


def test_the_narrow_bottle_sloshes_at_the_pendulums_frequency():
    """cases/profiles/narrow.csv at its rest level: the first mode of potential-flow theory,
    f = sqrt(g k tanh(k h)) / (2 pi), k = 1.8412 / R, is the method's pendulum's sqrt(g / l) / (2 pi)."""
    g = read_profile(PROFILES / "narrow.csv", 0.024)
    assert g.shape == "profile" and g.body_radius == pytest.approx(0.015) and g.height == pytest.approx(0.045)
    k = 1.8412 / 0.015
    f_cylinder = np.sqrt(9.81 * k * np.tanh(k * 0.024)) / (2 * np.pi)
    f_pendulum = np.sqrt(9.81 / PendulumParams().l) / (2 * np.pi)
    assert f_cylinder == pytest.approx(f_pendulum, rel=0.005)
