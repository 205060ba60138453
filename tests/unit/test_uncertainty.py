"""The step error of a confirmed value: Richardson extrapolation and the GCI, on synthetic
convergent series f(dt) = f_0 + C dt^p whose zero-step limit f_0 is known exactly."""

import math

import pytest
from sloshopt.study.uncertainty import ASSUMED_ORDER_SAFETY, extrapolate, observed_order

F0, C = 8.85e-3, 0.9  # m, m/s: an H2 that grows as the step falls, as interFoam's does


def f(dt, p=1.0):
    return F0 - C * dt**p


def test_first_order_series_extrapolates_to_its_limit():
    e = extrapolate(f(1.8e-3), f(0.9e-3), 2.0, 1.0)
    assert e.extrapolated == pytest.approx(F0, rel=1e-12)
    assert e.fine == f(0.9e-3)
    assert e.u == pytest.approx(ASSUMED_ORDER_SAFETY * abs(F0 - f(0.9e-3)), rel=1e-9)


@pytest.mark.parametrize("p", [0.8, 0.9, 1.2])
def test_an_assumed_first_order_keeps_the_limit_inside_the_band(p):
    e = extrapolate(f(1.8e-3, p), f(0.9e-3, p), 2.0, 1.0)
    assert abs(F0 - e.fine) <= e.u
    assert abs(F0 - e.extrapolated) < abs(F0 - e.fine)


@pytest.mark.parametrize("p", [0.85, 1.0, 2.0])
def test_three_steps_give_the_order_and_with_it_the_exact_limit(p):
    r = 2.0
    values = [f(dt, p) for dt in (1.8e-3, 0.9e-3, 0.45e-3)]
    order = observed_order(*values, r)
    assert order == pytest.approx(p, rel=1e-9)
    assert extrapolate(values[1], values[2], r, order).extrapolated == pytest.approx(F0, rel=1e-9)


def test_no_order_without_monotone_convergence():
    assert math.isnan(observed_order(7.0, 8.0, 7.5, 2.0))
    with pytest.raises(ValueError, match="ratio"):
        extrapolate(1.0, 2.0, 1.0)
