"""The bottle's liquid: config presets and values, what reaches the interFoam case, the surrogate's damping."""

import filecmp
import math
import re

import numpy as np
import pytest
from sloshopt.curves.standard import standard_curve
from sloshopt.foam import PRESETS as MESHES
from sloshopt.foam.acceleration import at_rest
from sloshopt.foam.case import TEMPLATE_DIR, write_case
from sloshopt.foam.geometry import DEFAULT_BOTTLE
from sloshopt.physics.damping import viscous_damping
from sloshopt.physics.liquid import PRESETS, RANGES, WATER, Liquid, damping_ratio, liquid_from_config
from sloshopt.study.config import ConfigError, StudySettings

VISCOUS = {"density": 1100.0, "viscosity": 0.02, "surface_tension": 0.05}


def _entries(case_dir) -> dict:
    """nu and rho of the liquid phase and sigma, as written in constant/transportProperties."""
    text = (case_dir / "constant/transportProperties").read_text()
    block = re.search(r"^water\s*\{([^}]*)\}", text, re.MULTILINE).group(1)
    value = lambda key, where: float(re.search(rf"^\s*{key}\s+([^;]+);", where, re.MULTILINE).group(1))  # noqa: E731
    return {"nu": value("nu", block), "rho": value("rho", block), "sigma": value("sigma", text)}


def test_a_case_holds_the_liquids_kinematic_viscosity_density_and_surface_tension(tmp_path):
    write_case(tmp_path / "c", DEFAULT_BOTTLE, MESHES["smoke"], at_rest(1.6), liquid=liquid_from_config(VISCOUS))
    got = _entries(tmp_path / "c")
    assert got["nu"] == pytest.approx(0.02 / 1100.0, rel=1e-5)
    assert got["rho"] == 1100.0 and got["sigma"] == 0.05


def test_water_leaves_the_templates_transport_properties_as_they_are(tmp_path):
    write_case(tmp_path / "c", DEFAULT_BOTTLE, MESHES["smoke"], at_rest(1.6))
    rel = "constant/transportProperties"
    assert filecmp.cmp(tmp_path / "c" / rel, TEMPLATE_DIR / rel, shallow=False)
    assert _entries(tmp_path / "c") == {"nu": 1.004e-6, "rho": 998.2, "sigma": 0.0728}


def test_the_capillary_time_step_cap_scales_as_sqrt_density_over_surface_tension():
    mesh, bottle = MESHES["smoke"], DEFAULT_BOTTLE
    oil = Liquid(density=2 * WATER.density, viscosity=0.05, surface_tension=WATER.surface_tension / 2)
    capped = mesh.time_step_cap(bottle) < mesh.max_delta_t
    assert capped  # the capillary limit decides on smoke for water
    assert mesh.time_step_cap(bottle, oil) == pytest.approx(min(mesh.max_delta_t, 2 * mesh.time_step_cap(bottle)))
    assert mesh.time_step_cap(bottle, Liquid(998.2, 1e-3, 0.0)) == mesh.max_delta_t


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_presets_are_in_the_allowed_ranges(name):
    liquid = liquid_from_config(name)
    for field, (lo, hi, _) in RANGES.items():
        assert lo <= getattr(liquid, field) <= hi
    assert liquid.name == name


@pytest.mark.parametrize(
    "liquid, field",
    [
        ({**VISCOUS, "density": 5.0}, "cfd.liquid.density"),
        ({**VISCOUS, "viscosity": 2.0}, "cfd.liquid.viscosity"),
        ({**VISCOUS, "surface_tension": -0.01}, "cfd.liquid.surface_tension"),
        ({"density": 1000.0, "viscosity": 1e-3}, "cfd.liquid"),
        ({**VISCOUS, "colour": "amber"}, "cfd.liquid"),
        ("honey-wine", "cfd.liquid"),
    ],
)
def test_a_bad_liquid_fails_at_config_validation_naming_the_field(liquid, field):
    with pytest.raises(ConfigError) as err:
        StudySettings.from_config({"evaluator": "cfd", "cfd": {"liquid": liquid}})
    assert str(err.value).startswith(f"config field '{field}'"), err.value


def test_the_damping_ratio_follows_sqrt_viscosity_in_the_stokes_layers_and_viscosity_in_the_interior():
    """The wall and bottom layers dissipate in proportion to sqrt(nu), the interior to nu: from water's
    parts alone, zeta(liquid) = (wall + bottom) sqrt(r) + interior r with r = nu / nu_water."""
    R, h = DEFAULT_BOTTLE.body_radius, DEFAULT_BOTTLE.rest_level
    viscous, w = liquid_from_config(VISCOUS), viscous_damping(R, h, WATER.nu)
    r = viscous.nu / WATER.nu
    assert damping_ratio(R, h, WATER) == 1.0
    expected = ((w.wall + w.bottom) * math.sqrt(r) + w.interior * r) / w.zeta
    assert damping_ratio(R, h, viscous) == pytest.approx(expected, rel=1e-9)
    assert math.sqrt(r) < damping_ratio(R, h, viscous) < r


def test_the_surrogate_and_the_features_damp_a_viscous_liquid_more_and_its_h2_is_lower():
    water = StudySettings.from_config({})
    syrup = StudySettings.from_config({"cfd": {"liquid": VISCOUS}})
    R, h = DEFAULT_BOTTLE.radius(DEFAULT_BOTTLE.rest_level), DEFAULT_BOTTLE.rest_level
    scale = damping_ratio(float(R), h, liquid_from_config(VISCOUS))
    assert scale > 3
    assert syrup.pendulum.c_m == pytest.approx(water.pendulum.c_m * scale, rel=1e-12)
    assert syrup.feature_settings().zeta == pytest.approx(water.feature_settings().zeta * scale, rel=1e-12)
    curve = standard_curve("modified-sine")
    h_water, h_syrup = (s.evaluation().new_evaluator().evaluate([curve])[0] for s in (water, syrup))
    assert h_syrup.H2 < h_water.H2 and np.isclose(h_syrup.H1, h_water.H1, rtol=0.2)
