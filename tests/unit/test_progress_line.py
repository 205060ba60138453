"""The progress line of a generation: what a user reads while a study runs."""

from sloshopt.study.steps import progress_line

SUMMARY = {"generation": 3, "evaluations": 68, "budget": 148, "best_H1": 0.0114315, "best_H2": 0.00300296,
           "hypervolume": 7.917e-4, "model_rho_H1": 0.91, "model_rho_H2": None}


def test_cfd_levels_print_in_mm():
    line = progress_line({**SUMMARY, "units": "m"})
    assert "evaluations    68/148" in line
    assert "best H1 11.43 best H2 3.003 mm" in line
    assert "hypervolume 791.7 mm²" in line  # m² -> mm²: 1e6
    assert "model rho H1 0.91 H2 -" in line


def test_surrogate_angles_keep_their_unit():
    line = progress_line({**SUMMARY, "units": "rad", "best_H1": 0.437, "best_H2": 0.0097, "hypervolume": 0.05})
    assert "best H1 0.437 best H2 0.0097 rad" in line
    assert "hypervolume 0.05 rad²" in line
