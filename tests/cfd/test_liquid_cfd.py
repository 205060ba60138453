"""A study's liquid on real interFoam runs: the modified sine on smoke, water against a viscous liquid.

The viscous liquid (rho 1100 kg/m^3, mu 0.02 Pa s, sigma 0.05 N/m: 18 x water's kinematic viscosity)
reaches the case's transportProperties from the study config, and damps the residual sloshing: its H2
is below water's, its H1 (the crest during the move, mostly forced) within a fifth of water's.
Two smoke runs, about a minute.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from conftest import require_interfoam
from sloshopt.curves.standard import standard_curve
from sloshopt.study.config import StudySettings

pytestmark = pytest.mark.cfd

VISCOUS = {"density": 1100.0, "viscosity": 0.02, "surface_tension": 0.05}


def _run(tmp_path, name: str, liquid):
    cfd = {"mesh": "smoke", "work_dir": str(tmp_path / name), **({"liquid": liquid} if liquid else {})}
    settings = StudySettings.from_config({"evaluator": "cfd", "cfd": cfd})
    result = settings.evaluation().new_evaluator().evaluate([standard_curve("modified-sine")])[0]
    assert result.ok, result.message
    return result


def test_a_viscous_liquid_reaches_the_case_and_damps_the_residual_sloshing(tmp_path):
    require_interfoam()
    water, viscous = _run(tmp_path, "water", None), _run(tmp_path, "viscous", VISCOUS)
    text = (Path(viscous.info.case_dir) / "constant/transportProperties").read_text()
    liquid = re.search(r"^water\s*\{([^}]*)\}", text, re.MULTILINE).group(1)
    assert float(re.search(r"\bnu\s+([^;]+);", liquid).group(1)) == pytest.approx(0.02 / 1100, rel=1e-5)
    assert float(re.search(r"\brho\s+([^;]+);", liquid).group(1)) == 1100
    assert float(re.search(r"^sigma\s+([^;]+);", text, re.MULTILINE).group(1)) == 0.05
    print(
        f"\nmodified sine on smoke: water H1 {1e3 * water.H1:.3f} H2 {1e3 * water.H2:.3f} mm; "
        f"viscous H1 {1e3 * viscous.H1:.3f} H2 {1e3 * viscous.H2:.3f} mm"
    )
    assert viscous.H2 < water.H2
    assert viscous.H1 == pytest.approx(water.H1, rel=0.2)
