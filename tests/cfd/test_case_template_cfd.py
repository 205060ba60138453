"""The written case as OpenFOAM reads it (foamDictionary: macros and includes expanded): the run's values
inside the template's settings."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest
from conftest import TEMPLATE_SETTINGS, write_at_rest_case
from sloshopt.foam import DEFAULT_BOTTLE, PRESETS, have_interfoam


def _value(case_dir: Path, dictionary: str, entry: str) -> str:
    from sloshopt.foam.environment import foam_env

    proc = subprocess.run(
        ["foamDictionary", "-entry", entry, "-value", dictionary],
        cwd=case_dir,
        env=dict(foam_env(), PWD=str(case_dir)),
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return proc.stdout.strip()


def _floats(value: str) -> tuple[float, ...]:
    return tuple(float(x) for x in value.replace("(", " ").replace(")", " ").split())


@pytest.fixture(scope="module")
def expanded(tmp_path_factory):
    if not have_interfoam():
        pytest.skip("interFoam is not installed")
    return write_at_rest_case(tmp_path_factory.mktemp("expanded"))


@pytest.mark.cfd
def test_openfoam_reads_the_runs_values_in_the_templates_settings(expanded):
    case_dir, spec = expanded
    assert float(_value(case_dir, "system/controlDict", "endTime")) == 0.8
    assert float(_value(case_dir, "system/controlDict", "writeInterval")) == 0.02
    assert float(_value(case_dir, "system/controlDict", "maxCo")) == PRESETS["study"].max_co
    assert _floats(_value(case_dir, "system/fvSolution", "PIMPLE/pRefPoint")) == pytest.approx(spec.pref_point)
    assert float(_value(case_dir, "system/fvSolution", 'solvers/"alpha.water.*"/cAlpha')) == 2
    assert _value(case_dir, "system/fvSolution", "solvers/p_rgh/solver") == "GAMG"
    assert int(_value(case_dir, "system/decomposeParDict", "numberOfSubdomains")) == 2
    assert _floats(_value(case_dir, "system/decomposeParDict", "coeffs/n")) == (1, 2, 1)
    box = _floats(re.search(r"box\s*(\([^;]*);", _value(case_dir, "system/setFieldsDict", "regions")).group(1))
    assert box[5] == DEFAULT_BOTTLE.rest_level


@pytest.mark.cfd
def test_openfoam_sees_one_monitor_per_group_and_every_wall_probe(expanded):
    case_dir, spec = expanded
    functions = _value(case_dir, "system/controlDict", "functions").split()
    names = [f"group{i}" for i in range(len(spec.groups))]
    for name in names:
        assert _value(case_dir, "system/controlDict", f"functions/{name}/type") == "volFieldValue"
        assert _value(case_dir, "system/controlDict", f"functions/{name}/name") == name
        assert _value(case_dir, "system/controlDict", f"functions/{name}/writeInterval") == "1"
    assert f"group{len(names)}" not in functions
    probes = _floats(_value(case_dir, "system/controlDict", "functions/wallColumns/probeLocations"))
    assert len(probes) == 3 * len(spec.wall_columns)


@pytest.mark.cfd
def test_the_macros_do_not_stay_in_the_dictionaries(expanded):
    case_dir, _ = expanded
    from sloshopt.foam.environment import foam_env

    for rel in TEMPLATE_SETTINGS:
        proc = subprocess.run(
            ["foamDictionary", "-keywords", rel],
            cwd=case_dir,
            env=dict(foam_env(), PWD=str(case_dir)),
            capture_output=True,
            text=True,
        )
        assert proc.returncode == 0, proc.stdout + proc.stderr
        keys = proc.stdout.split()
        assert keys and not [k for k in keys if k.startswith("case") or k == "groupMonitor"], (rel, keys)
