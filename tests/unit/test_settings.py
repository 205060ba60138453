"""The typed settings of each config section agree with the schema: the same fields, the same defaults."""

from dataclasses import fields, is_dataclass

import pytest
import yaml
from sloshopt.optimize.optimum import OptimumRule, check_optimum_config
from sloshopt.study.config import SCHEMA_PATH, ConfigError, StudySettings, validate_config
from sloshopt.study.settings import (
    CFDSection,
    ConfirmSettings,
    EnvelopeSettings,
    ResourceSettings,
    ScreeningSettings,
    SpeedupSettings,
    SurrogateSeedSettings,
)

SCHEMA = yaml.safe_load(SCHEMA_PATH.read_text())["properties"]
SECTIONS = {
    "resources": ResourceSettings,
    "screening": ScreeningSettings,
    "confirm": ConfirmSettings,
    "surrogate_seeds": SurrogateSeedSettings,
    "speedup": SpeedupSettings,
    "envelope": EnvelopeSettings,
}


def _field_names(cls) -> list[str]:
    return [f.name for f in fields(cls)] if is_dataclass(cls) else list(cls._fields)


@pytest.mark.parametrize("name", sorted(SECTIONS))
def test_a_section_has_the_schema_fields_and_defaults(name):
    cls, spec = SECTIONS[name], SCHEMA[name]["properties"]
    assert sorted(_field_names(cls)) == sorted(spec)
    defaults = {k: v["default"] for k, v in spec.items() if "default" in v}
    built = cls.from_dict(validate_config({})[name])
    for key, value in defaults.items():
        assert getattr(built, key) == getattr(cls(), key) == value, key


@pytest.mark.parametrize("name", sorted(SECTIONS))
def test_a_section_gives_back_its_plain_data(name):
    cls = SECTIONS[name]
    section = cls.from_dict(validate_config({})[name])
    assert cls.from_dict(section.as_dict()) == section


def test_the_optimum_rule_is_the_schema_section():
    spec = SCHEMA["optimum"]["properties"]
    assert sorted(_field_names(OptimumRule)) == sorted(spec)
    rule = check_optimum_config({"rule": "min_H2_with_H1_bound", "H1_bound": 0.01})
    assert check_optimum_config(rule.as_dict()) == rule == check_optimum_config(rule)


def test_the_cfd_section_holds_the_fields_docs_list_and_refuses_what_the_study_sets():
    section = CFDSection.from_dict({"mesh": "smoke", "table_dt": 0.002})
    assert section.as_dict() == {"mesh": "smoke", "table_dt": 0.002}
    with pytest.raises(ValueError, match=r"treads \(did you mean resources\.threads\?\)"):
        CFDSection.from_dict({"treads": 2})
    with pytest.raises(ValueError, match=r"t_r \(set by the study"):
        CFDSection.from_dict({"t_r": 0.5})


def test_study_settings_hold_typed_sections():
    s = StudySettings.from_config({"evaluator": "cfd", "resources": {"runtime": 10}, "confirm": {"mesh": "study"}})
    assert isinstance(s.resources, ResourceSettings) and s.resources.wall_limit_s == pytest.approx(540.0)
    assert s.cfd_settings().wall_limit_s == pytest.approx(540.0) and s.confirm.count == 6 and s.confirming
    with pytest.raises(ConfigError, match=r"config field 'cfd': unknown CFD setting\(s\): motion"):
        StudySettings.from_config({"cfd": {"motion": {}}})


def test_what_rules_pass_as_params_is_a_tuple_snakemake_compares():
    """Snakemake compares a rule's params between runs only for builtin values (by repr): every record a rule
    passes is a tuple whose repr spells out each field, down to the nested settings."""
    s = StudySettings.from_config(
        {"evaluator": "cfd", "drive": {"max_abs_A": 6.91}, "envelope": {"t_f_scale": [0.9, 1.1]}}
    )
    records = [s.evaluation(), s.breeding(), s.resources, s.confirm, s.screening, s.optimum, s.speedup]
    assert all(isinstance(r, tuple) for r in records)
    assert "max_abs_A=5.5971" in repr(s.breeding()) and "t_f=0.45" in repr(s.evaluation())
    assert repr(StudySettings.from_config({"evaluator": "cfd", "t_f": 0.46}).evaluation()) != repr(s.evaluation())
