import re

import numpy as np
import pytest
from sloshopt.curves.curve import CurveError, check_curve
from sloshopt.curves.standard import (
    CONFIDENCE_LEVELS,
    GUTMAN_F3,
    GUTMAN_F5,
    STANDARD_CURVES,
    UNSYMMETRICAL_PEAK,
    standard_curve,
    standard_curves,
)
from sloshopt.curves.universal import UNIVERSAL_PRESETS

TABLE_I = [
    "cubic",
    "poly5",
    "cycloidal",
    "gutman-f3",
    "gutman-f5",
    "modified-trapezoid",
    "modified-sine",
    "modified-constant-velocity",
    "kubota-parabolic-sine",
    "jimbo-exponential",
    "unsymmetrical-poly4",
    "unsymmetrical-poly6",
    "unsymmetrical-poly7",
    "unsymmetrical-cycloidal",
    "ferguson-iv",
    "makino-trapezoid",
]
UNIVERSAL = {3, 6, 7, 8, 14, 15, 16}  # the paper: expressible by the universal cam
UNSYMMETRICAL = ["unsymmetrical-poly4", "unsymmetrical-poly6", "unsymmetrical-poly7", "unsymmetrical-cycloidal"]
ASYMMETRIC = set(UNSYMMETRICAL) | {"makino-trapezoid"}

# Characteristic values as printed in the literature (hikari-cam.co.jp table of Makino's
# values); the last printed digit sets the tolerance (MCV50's 201.38 is printed 201.3).
PRINTED = {
    "poly5": {"Vm": "1.875", "Am": "5.7735"},
    "cycloidal": {"Vm": "2.000", "Am": "6.283", "Jm": "39.48"},
    "modified-trapezoid": {"Vm": "2.000", "Am": "4.888", "Jm": "61.43"},
    "modified-sine": {"Vm": "1.7596", "Am": "5.528", "Jm": "69.47"},
    "modified-constant-velocity": {"Vm": "1.2753", "Am": "8.0127", "Jm": "201.3"},
}

# 48000 intervals: every breakpoint used (1/16, 1/6, 1/8, 0.4, 0.7, ...) is a grid point.
FINE = 48001


@pytest.fixture(scope="module")
def fine():
    return {name: standard_curve(name, FINE) for name in STANDARD_CURVES}


def test_table_order_names_and_numbers():
    assert list(STANDARD_CURVES) == TABLE_I
    assert [e.number for e in STANDARD_CURVES.values()] == list(range(1, 17))
    for name, e in STANDARD_CURVES.items():
        assert e.name == name and re.fullmatch(r"[a-z0-9]+(-[a-z0-9]+)*", name)
        assert e.confidence in CONFIDENCE_LEVELS
        assert set(e.published) <= {"Vm", "Am", "Jm"}
        assert (e.breakpoints is not None) == (e.number in UNIVERSAL)
        assert e.title and e.formula and "\n" not in e.formula and e.note
        if e.source.startswith("derived here:"):
            assert e.confidence == "low" and not e.published


def test_standard_curves_in_order_with_meta():
    curves = standard_curves(501)
    assert [c.name for c in curves] == TABLE_I
    for c, e in zip(curves, STANDARD_CURVES.values()):
        assert c.n_points == 501
        assert (c.meta["number"], c.meta["source"], c.meta["confidence"]) == (e.number, e.source, e.confidence)


def test_unknown_name_lists_known_names():
    with pytest.raises(CurveError) as info:
        standard_curve("modified-sinus")
    assert "modified-sinus" in str(info.value)
    for name in TABLE_I:
        assert name in str(info.value)


@pytest.mark.parametrize("name", TABLE_I)
def test_end_conditions(name, fine):
    c = fine[name]
    S, V, A = c.S, c.V, c.A
    assert abs(S[0]) < 1e-12 and abs(S[-1] - 1) < 1e-12
    assert abs(V[0]) < 1e-12 and abs(V[-1]) < 1e-12
    if name == "cubic":
        assert A[0] == pytest.approx(6, abs=1e-12) and A[-1] == pytest.approx(-6, abs=1e-12)
        assert not STANDARD_CURVES[name].dwell_rise_dwell
    else:
        assert abs(A[0]) < 1e-12 and abs(A[-1]) < 1e-12
        assert STANDARD_CURVES[name].dwell_rise_dwell
    assert check_curve(c).dwell_rise_dwell == STANDARD_CURVES[name].dwell_rise_dwell
    assert V.min() > -1e-12  # monotone rise


@pytest.mark.parametrize("name", TABLE_I)
def test_derivatives_match_central_differences(name, fine):
    c = fine[name]
    T, h = c.T, c.T[1]
    kinks = set(STANDARD_CURVES[name].breakpoints or ()) | {UNSYMMETRICAL_PEAK, 0.5}
    smooth = np.min(np.abs(T[1:-1, None] - np.array(sorted(kinks))[None]), axis=1) > 2.5 * h
    for lower, upper in ((c.S, c.V), (c.V, c.A), (c.A, c.J)):
        diff = (lower[2:] - lower[:-2]) / (2 * h)
        err = np.max(np.abs(diff - upper[1:-1])[smooth])
        assert err < 1e-6 * max(1.0, np.max(np.abs(upper))), err


@pytest.mark.parametrize("name", TABLE_I)
def test_integrals(name, fine):
    c = fine[name]
    T = c.T
    assert np.trapezoid(c.V, T) == pytest.approx(1, abs=1e-8)
    assert np.trapezoid(c.A, T) == pytest.approx(c.V[-1] - c.V[0], abs=1e-8)
    assert np.trapezoid((1 - T) * c.A, T) == pytest.approx(1, abs=1e-7)  # S(1) from A alone (V(0) = 0)
    mirror = np.max(np.abs(c.S + c.S[::-1] - 1))
    if name in ASYMMETRIC:
        assert mirror > 1e-3
    else:
        assert mirror < 1e-12


@pytest.mark.parametrize("name", PRINTED)
def test_published_maxima(name, fine):
    m = fine[name].maxima()
    assert STANDARD_CURVES[name].published == {k: float(v) for k, v in PRINTED[name].items()}
    for key, text in PRINTED[name].items():
        unit = 10.0 ** -len(text.partition(".")[2])
        assert abs(m[key] - float(text)) <= unit, (key, m[key])


def test_analytic_maxima(fine):
    # Exact values of the closed forms (not printed in a source we read).
    expected = {
        "cubic": (1.5, 6.0, 12.0),
        "poly5": (1.875, 10 / np.sqrt(3), 60.0),
        "gutman-f3": (2.0, 2 * np.pi * np.sqrt(2 / 3), 6 * np.pi**2),
        "kubota-parabolic-sine": (2.0, 6.0, 48.0),
        "unsymmetrical-cycloidal": (2.0, np.pi / 0.4, (np.pi / 0.4) ** 2),
    }
    for name, values in expected.items():
        m = fine[name].maxima()
        # rtol covers sampling a peak that falls between grid points (poly5, gutman-f3 Am)
        np.testing.assert_allclose([m["Vm"], m["Am"], m["Jm"]], values, rtol=1e-8, err_msg=name)
    assert fine["unsymmetrical-cycloidal"].maxima()["Am-"] == pytest.approx(np.pi / 0.6, rel=1e-9)


def test_modified_sine_negative_jerk(fine):
    assert fine["modified-sine"].J.min() == pytest.approx(-23.16, abs=0.01)


def test_universal_entries_use_the_presets():
    for name, vector in UNIVERSAL_PRESETS.items():
        assert STANDARD_CURVES[name].breakpoints == pytest.approx(vector)


def test_gutman_f3_is_the_published_closed_form():
    T = np.linspace(0, 1, 3001)
    S = T - 15 / (32 * np.pi) * np.sin(2 * np.pi * T) - 1 / (96 * np.pi) * np.sin(6 * np.pi * T)
    np.testing.assert_allclose(STANDARD_CURVES["gutman-f3"].samples(T)[0], S, atol=1e-15)


def _peak_acceleration(coeffs):
    x = np.linspace(0, np.pi, 20001)
    return max(2 * np.pi * sum(k * v * np.sin(k * x) for k, v in coeffs.items()))


@pytest.mark.parametrize("coeffs", [GUTMAN_F3, GUTMAN_F5], ids=["F-3", "F-5"])
def test_gutman_coefficients_minimise_peak_acceleration(coeffs):
    # The rule that defines F-5 reproduces F-3: any change of the harmonic amplitudes that keeps
    # V(0) = 0 (sum of v_k = 1) raises the peak acceleration.
    assert sum(coeffs.values()) == pytest.approx(1, abs=1e-15)
    best = _peak_acceleration(coeffs)
    ks = sorted(coeffs)
    for i in range(len(ks)):
        for j in range(len(ks)):
            if i != j:
                for eps in (1e-3, 1e-2):
                    moved = dict(coeffs)
                    moved[ks[i]] += eps
                    moved[ks[j]] -= eps
                    assert _peak_acceleration(moved) > best
    assert _peak_acceleration(GUTMAN_F5) < _peak_acceleration(GUTMAN_F3)


def test_unsymmetrical_velocity_peak(fine):
    p = UNSYMMETRICAL_PEAK
    for name in UNSYMMETRICAL:
        c = fine[name]
        i = int(round(p * (FINE - 1)))
        assert np.argmax(c.V) == i, name
        assert abs(c.A[i]) < 1e-9 and c.S[i] == pytest.approx(p, abs=1e-12), name


def test_unsymmetrical_cycloidal_is_the_closed_form():
    p, q = UNSYMMETRICAL_PEAK, 1 - UNSYMMETRICAL_PEAK
    T = np.linspace(0, 1, 4001)
    first = T <= p
    A = np.where(first, np.pi / p * np.sin(np.pi * T / p), -np.pi / q * np.sin(np.pi * (1 - T) / q))
    S = np.where(first, T - p / np.pi * np.sin(np.pi * T / p), T + q / np.pi * np.sin(np.pi * (1 - T) / q))
    samples = STANDARD_CURVES["unsymmetrical-cycloidal"].samples(T)
    np.testing.assert_allclose(samples[2], A, atol=1e-12)
    np.testing.assert_allclose(samples[0], S, atol=1e-12)


def test_kubota_is_piecewise_quartic():
    T = np.linspace(0, 0.5, 1001)
    np.testing.assert_allclose(STANDARD_CURVES["kubota-parabolic-sine"].samples(T)[0], 8 * T**3 - 8 * T**4, atol=1e-15)


def test_makino_trapezoid_joins_modified_trapezoid_and_cycloid(fine):
    c, mt, cy = fine["makino-trapezoid"], fine["modified-trapezoid"], fine["cycloidal"]
    half = FINE // 2
    # S, V, A agree up to and from T = 1/2; J jumps there (sampled as its right-hand value)
    np.testing.assert_allclose(c.samples[:3, : half + 1], mt.samples[:3, : half + 1], atol=1e-12)
    np.testing.assert_allclose(c.samples[:3, half:], cy.samples[:3, half:], atol=1e-12)
    np.testing.assert_allclose(c.J[:half], mt.J[:half], atol=1e-9)
    np.testing.assert_allclose(c.J[half:], cy.J[half:], atol=1e-9)


def test_exponential_is_flat_to_all_orders_at_the_dwells():
    T = np.linspace(0, 0.01, 101)
    entry = STANDARD_CURVES["jimbo-exponential"]
    assert np.max(np.abs(entry.samples(T))) < 1e-25
    tail = entry.samples(1 - T)
    assert np.max(np.abs(tail[0] - 1)) < 1e-15 and np.max(np.abs(tail[1:])) < 1e-25
