"""Figures: each plot function writes a PNG and returns what it drew."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from sloshopt.curves.standard import standard_curve
from sloshopt.figures.plots import ParetoData, plot_convergence, plot_curves, plot_pareto, plot_series

SLOSHOPT = Path(sys.executable).with_name("sloshopt")
PNG = b"\x89PNG\r\n\x1a\n"


def is_png(path):
    data = Path(path).read_bytes()
    return data[:8] == PNG and len(data) > 10_000


def test_curves_legend_gives_the_characteristic_values(tmp_path):
    curves = [standard_curve("modified-sine"), standard_curve("cycloidal")]
    data = plot_curves(curves, tmp_path / "c.png")
    assert is_png(tmp_path / "c.png")
    assert data["legend"][0] == "modified-sine: Vm 1.7596, Am 5.5280, Jm 69.47"
    assert data["legend"][1].startswith("cycloidal: Vm 2.0000, Am 6.2832")
    assert data["maxima"][0]["Vm"] == pytest.approx(1.7596, abs=5e-5)
    assert np.array_equal(data["samples"][1], curves[1].samples)


def test_series_marks_H1_and_H2(tmp_path):
    t = np.linspace(0, 1.5, 501)
    y = np.exp(-t) * np.abs(np.sin(8 * t))
    data = plot_series([("a", t, y), ("b", t, 0.5 * y)], "rad", 0.45, 0.6, tmp_path / "s.png")
    assert is_png(tmp_path / "s.png")
    assert data["H1"][0] == pytest.approx(y.max()) and data["H2"][0] == pytest.approx(y[t >= 0.6].max())
    assert data["H1"][1] == pytest.approx(0.5 * y.max())
    given = plot_series([("a", t, y)], "m", 0.45, 0.6, tmp_path / "g.png", objectives=[(1.0, 0.5)])
    assert given["H1"] == [1.0] and given["H2"] == [0.5]


def test_pareto_marks_standards_front_and_optimum_without_clashing_labels(tmp_path):
    rng = np.random.default_rng(4)
    gens = [np.column_stack([rng.uniform(0.6, 1.2, 20), rng.uniform(0.02, 0.6, 20)]) for _ in range(6)]
    front = np.array([[0.60, 0.30], [0.62, 0.10], [0.66, 0.05], [0.70, 0.03]])
    standards = [(str(k + 1), 0.65 + 0.03 * k, 0.1 + 0.02 * (k % 5), True) for k in range(15)]
    standards[0] = ("1", 0.67, 0.08, "end acceleration ≠ 0 (eq 4)")
    data = plot_pareto(
        ParetoData(
            gens,
            front,
            units="rad",
            standards=standards,
            optimum=("g005-i003", 0.62, 0.10),
            infeasible=np.array([[0.9, 0.9]]),
            rule="knee",
        ),
        tmp_path / "p.png",
    )
    assert is_png(tmp_path / "p.png")
    assert len(data["standards"]) == 15 and data["standards"][0][3] == "end acceleration ≠ 0 (eq 4)"
    assert all(not why for *_, why in data["standards"][1:])
    labelled = {t for panel in data["labels"].values() for t, *_ in panel}
    assert labelled == {str(k + 1) for k in range(15)}
    (zx, zy) = data["zoom"]
    assert zx[0] < 0.60 and zx[1] > 0.70 and zy[0] <= 0.03 and zy[1] > 0.30


def test_convergence_returns_its_columns(tmp_path):
    data = plot_convergence([0, 1, 2], [1.0, 1.2, 1.3], [0.7, 0.66, 0.65], [0.1, 0.05, 0.05], "rad", tmp_path / "v.png")
    assert is_png(tmp_path / "v.png")
    assert list(data["hypervolume"]) == [1.0, 1.2, 1.3]


def test_cli_plot(tmp_path):
    csv = tmp_path / "ms.csv"
    from sloshopt.curves.curve import write_curve_csv

    write_curve_csv(standard_curve("modified-sine"), csv)
    out = tmp_path / "plot.png"
    proc = subprocess.run(
        [str(SLOSHOPT), "plot", "cycloidal", "universal:0.125,0.125,0.5,0.5,0.875,0.875", str(csv), "-o", str(out)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    assert is_png(out)


@pytest.mark.parametrize(
    "args, words",
    [
        (["plot", "modified-sine", "-o", "x.pdf"], ".png"),
        (["plot", "no-such", "-o", "x.png"], "unknown standard curve"),
        (["plot", "-o", "x.png"], "give curve SPECs or --bottle PATH"),
        (["plot", "universal:0.1,0.2", "-o", "x.png"], "universal"),
    ],
)
def test_cli_plot_errors_are_one_line(tmp_path, args, words):
    proc = subprocess.run([str(SLOSHOPT), *args], capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and words in lines[0], proc.stderr
    assert not (tmp_path / "x.png").exists()
