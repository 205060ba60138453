"""Config validation: defaults, ranges naming the field, numbers given as strings."""

import pytest
from sloshopt.study.config import ConfigError, StudySettings, validate_config


def test_defaults_are_the_paper():
    c = validate_config({})
    assert (c["generations"], c["population"], c["sigma_c"], c["sigma_m"], c["t_r"]) == (50, 36, 1.0, 0.1, 0.6)
    assert (c["R_w"], c["theta_f"], c["t_f"], c["t_c"], c["tau"]) == (0.45, 0.35, 0.45, 1.5, 0.02)
    assert (c["pendulum_l"], c["gravity"], c["c_m"]) == (0.0082, 9.81, 0.05)
    assert c["resources"] == {"threads": 1, "mem_mb": 2000, "runtime": 60, "retries": 1}


def test_nested_numbers_given_as_strings_are_numbers():
    # Snakemake's --config 'resources={threads: 2}' hands nested values over as strings.
    c = validate_config(
        {"resources": {"threads": "2", "runtime": "30"}, "optimum": {"rule": "knee", "H1_bound": "0.7"}}
    )
    assert c["resources"]["threads"] == 2 and isinstance(c["resources"]["threads"], int)
    assert c["optimum"]["H1_bound"] == 0.7


@pytest.mark.parametrize(
    "config, words",
    [
        ({"resources": {"threads": "two"}}, ["resources.threads", "integer >= 1"]),
        ({"resources": {"threads": 0}}, ["resources.threads", ">= 1"]),
        ({"reading": "both"}, ["reading", "one of physical, paper"]),
        ({"study": "a b"}, ["study", "matching"]),
        ({"resources": {"gpus": 1}}, ["gpus", "known fields"]),
        ({"early_stop": "sometimes"}, ["early_stop", "boolean"]),
        ({"early_stop": 2}, ["early_stop", "boolean"]),
    ],
)
def test_bad_values_name_the_field_and_range(config, words):
    with pytest.raises(ConfigError) as err:
        validate_config(config)
    for word in words:
        assert word in str(err.value)


def test_settings_carry_table_ii_into_the_models():
    s = StudySettings.from_config({"R_w": 0.5, "pendulum_l": 0.01, "reading": "paper"})
    assert s.motion.R_w == 0.5 and s.pendulum.l == 0.01 and s.pendulum.reading == "paper"
    assert s.breeding().rng(3, 1).random() == StudySettings.from_config({}).breeding().rng(3, 1).random()


def test_auto_mode_is_screened_for_cfd_and_the_papers_plain_study_for_the_surrogate():
    assert validate_config({"evaluator": "surrogate"})["mode"] == "plain"
    assert validate_config({"evaluator": "cfd"})["mode"] == "screened"
    assert validate_config({"evaluator": "surrogate", "mode": "screened"})["mode"] == "screened"
    line = StudySettings.from_config({"evaluator": "surrogate", "generations": 5, "population": 12}).summary_line()
    assert "mode plain (every child is evaluated, as in the paper)" in line and "60 evaluations" in line


def test_early_stopping_is_on_by_default_for_cfd_studies_and_off_in_the_config():
    assert StudySettings.from_config({"evaluator": "cfd"}).stops_early
    assert not StudySettings.from_config({"evaluator": "cfd", "early_stop": "false"}).stops_early
    assert not StudySettings.from_config(
        {"evaluator": "surrogate"}
    ).stops_early  # microseconds per run: nothing to save
    assert "early stopping on" in StudySettings.from_config({"evaluator": "cfd"}).summary_line()
