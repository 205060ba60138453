"""The template case holds the OpenFOAM settings; write_case adds only the run's values.

``cases/bottle_top/system`` (controlDict, fvSolution, fvSchemes, decomposeParDict,
setFieldsDict) is copied byte for byte; ``system/caseParameters`` and
``system/levelGroups`` carry what varies per run.  The checks marked ``cfd`` read
the written case as OpenFOAM does (``foamDictionary``, macros and includes expanded).
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest
from conftest import TEMPLATE_SETTINGS, write_at_rest_case
from sloshopt.foam import DEFAULT_BOTTLE, PRESETS, TEMPLATE_DIR, RunControl
from sloshopt.foam import case as case_module
from sloshopt.foam.case import read_end_time

PER_RUN = ("system/caseParameters", "system/levelGroups")
"""The files write_case writes that those dictionaries include."""


def _entry(text: str, key: str) -> str:
    m = re.search(rf"^{key}\s+([^;]+);", text, re.MULTILINE)
    assert m, f"no {key} entry"
    return m.group(1)


def _keywords(text: str) -> set[str]:
    """First words of the entries of a dictionary text, comments left out."""
    text = re.sub(r"//.*", "", re.sub(r"/\*.*?\*/", "", text, flags=re.DOTALL))
    return set(re.findall(r"^\s*([A-Za-z_][\w.]*)\s", text, re.MULTILINE))


def test_the_settings_are_the_template_files_copied_verbatim(tmp_path):
    case_dir, _ = write_at_rest_case(tmp_path)
    for rel in TEMPLATE_SETTINGS:
        assert (case_dir / rel).read_bytes() == (TEMPLATE_DIR / rel).read_bytes(), rel
    for rel in TEMPLATE_SETTINGS[:2] + TEMPLATE_SETTINGS[3:]:
        assert '#include "caseParameters"' in (TEMPLATE_DIR / rel).read_text(), rel


def test_case_parameters_hold_the_runs_values(tmp_path):
    case_dir, spec = write_at_rest_case(tmp_path)
    text = (case_dir / "system/caseParameters").read_text()
    mesh = PRESETS["study"]
    assert float(_entry(text, "caseEndTime")) == 0.8 == read_end_time(case_dir)
    assert float(_entry(text, "caseWriteInterval")) == 0.02
    assert float(_entry(text, "caseMaxCo")) == mesh.max_co
    assert float(_entry(text, "caseMaxAlphaCo")) == mesh.max_alpha_co
    assert float(_entry(text, "caseMaxDeltaT")) == pytest.approx(mesh.time_step_cap(DEFAULT_BOTTLE), rel=1e-5)
    assert tuple(map(float, _entry(text, "casePRefPoint").strip("()").split())) == pytest.approx(spec.pref_point)
    assert float(_entry(text, "caseFillMax").strip("()").split()[2]) == DEFAULT_BOTTLE.rest_level
    assert int(_entry(text, "caseSubdomains")) == 2
    probes = re.search(r"^caseWallProbes\s*\(([^;]*)\);", text, re.MULTILINE | re.DOTALL).group(1)
    assert probes.count("(") == len(spec.wall_columns)
    groups = (case_dir / "system/levelGroups").read_text()
    assert re.findall(r"^group(\d+) \{ \$groupMonitor; name group\1; \}", groups, re.MULTILINE) == [
        str(i) for i in range(len(spec.groups))
    ]


def test_field_output_at_the_end_only_without_a_write_interval(tmp_path):
    case_dir, _ = write_at_rest_case(tmp_path, control=RunControl(end_time=1.2))
    text = (case_dir / "system/caseParameters").read_text()
    assert float(_entry(text, "caseWriteInterval")) == 1.2
    assert int(_entry(text, "caseSubdomains")) == 1


def test_an_edited_template_setting_reaches_the_run(tmp_path):
    template = tmp_path / "template"
    shutil.copytree(TEMPLATE_DIR, template)
    for rel, old, new in (
        ("system/fvSolution", "nAlphaCorr      2;", "nAlphaCorr      1;"),
        ("system/controlDict", "maxCo           $caseMaxCo;", "maxCo           0.3;"),
    ):
        path = template / rel
        assert path.read_text().count(old) == 1, (rel, old)
        path.write_text(path.read_text().replace(old, new))
    case_dir, _ = write_at_rest_case(tmp_path, template=template)
    assert "nAlphaCorr      1;" in (case_dir / "system/fvSolution").read_text()
    assert "maxCo           0.3;" in (case_dir / "system/controlDict").read_text()


def test_python_writes_no_setting_the_template_holds(tmp_path):
    case_dir, _ = write_at_rest_case(tmp_path)
    generic = {"FoamFile", "version", "format", "class", "location", "object", "type", "name"}
    settings = set().union(*(_keywords((TEMPLATE_DIR / rel).read_text()) for rel in TEMPLATE_SETTINGS)) - generic
    copied = {case_dir / rel for rel in TEMPLATE_SETTINGS} | set((case_dir / "0.orig").iterdir())
    written = [p for p in (case_dir / "system").iterdir() if p not in copied]
    assert {p.name for p in written} == {
        "caseParameters",
        "levelGroups",
        "blockMeshDict",
        "topoSetDict",
        "topoSetDict.groups",
    }
    for path in written:
        assert not _keywords(path.read_text()) & settings, path.name
    assert all(k.startswith("case") for k in _keywords((case_dir / "system/caseParameters").read_text()))
    source = Path(case_module.__file__).read_text()
    for setting in (
        "cAlpha",
        "GAMG",
        "PIMPLE",
        "nAlphaCorr",
        "volFieldValue",
        "volIntegrate",
        "adjustTimeStep",
        "libfieldFunctionObjects",
        "method ",
    ):
        assert setting not in source, setting


# -- as OpenFOAM reads the case --------------------------------------------------------
