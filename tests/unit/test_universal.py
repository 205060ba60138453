import numpy as np
import pytest
from conftest import random_breakpoints
from sloshopt.curves.curve import CurveError
from sloshopt.curves.universal import UNIVERSAL_PRESETS, universal_curve, universal_samples

# Published characteristic values (dimensionless): Vm, Am, Jm.
PUBLISHED = {
    "modified-sine": (1.7596, 5.528, 69.47),
    "modified-trapezoid": (2.0, 4.888, 61.43),
    "cycloidal": (2.0, 6.283, 39.48),
    "modified-constant-velocity": (1.2753, 8.0127, 201.3),
}


@pytest.mark.parametrize("name", PUBLISHED)
def test_presets_match_published_maxima(name):
    # The printed values carry 4-5 significant figures (MCV50's Jm 201.38 is printed 201.3).
    m = universal_curve(UNIVERSAL_PRESETS[name], 20001).maxima()
    for key, value in zip(("Vm", "Am", "Jm"), PUBLISHED[name]):
        assert m[key] == pytest.approx(value, rel=5e-4), key


def test_modified_sine_amplitude_from_corrected_eq9():
    # Corrected eq 9 gives Amp = Amm = 5.527957 (printed eq 9 would give 4 pi).
    c = universal_curve(UNIVERSAL_PRESETS["modified-sine"])
    assert c.meta["Amp"] == pytest.approx(5.527957, abs=1e-6)
    assert c.meta["Amm"] == pytest.approx(c.meta["Amp"], rel=1e-12)


def test_cycloidal_is_the_closed_form(rng):
    T = np.linspace(0, 1, 2001)
    samples, _ = universal_samples(UNIVERSAL_PRESETS["cycloidal"], T)
    w = 2 * np.pi
    exact = [T - np.sin(w * T) / w, 1 - np.cos(w * T), w * np.sin(w * T), w * w * np.cos(w * T)]
    np.testing.assert_allclose(samples, exact, atol=1e-11)


def test_random_vectors_meet_end_conditions_and_derivatives(rng):
    for b in random_breakpoints(rng, 20):
        c = universal_curve(b, 40001)
        S, V, A = c.S, c.V, c.A
        assert abs(S[0]) < 1e-14 and abs(S[-1] - 1) < 1e-12
        assert abs(V[0]) < 1e-14 and abs(V[-1]) < 1e-12
        T = c.T
        smooth = np.min(np.abs(T[:, None] - np.concatenate([[0, 1], b])[None]), axis=1) > 1e-4
        np.testing.assert_allclose(np.gradient(S, T)[smooth], V[smooth], atol=1e-6)
        np.testing.assert_allclose(np.gradient(V, T)[smooth], A[smooth], atol=1e-5)
        np.testing.assert_allclose(np.gradient(A, T)[smooth], c.J[smooth], atol=1e-3)
        # V(1) = integral of A = 0 and S(1) = integral of (1 - T) A = 1 (trapezoid rule)
        assert np.trapezoid(A, T) == pytest.approx(0, abs=1e-7)
        assert np.trapezoid((1 - T) * A, T) == pytest.approx(1, abs=1e-7)


@pytest.mark.parametrize(
    "vector, field",
    [
        ((0.2, 0.1, 0.5, 0.5, 0.8, 0.9), "ordered"),
        ((-0.1, 0.1, 0.5, 0.5, 0.8, 0.9), "T1"),
        ((0.1, 0.1, 0.5, 0.5, 0.8, 1.2), "T6"),
        ((0.1, 0.2, 0.3), "6 numbers"),
        ((0, 0, 0, 0.5, 0.8, 0.9), "T3"),
        ((0.1, 0.2, 0.3, 1, 1, 1), "T4"),
        ((0.1, np.nan, 0.3, 0.5, 0.6, 0.7), "finite"),
    ],
)
def test_invalid_vectors_are_clear_errors(vector, field):
    with pytest.raises(CurveError, match=field):
        universal_curve(vector)
