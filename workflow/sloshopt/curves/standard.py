"""The 16 standard dwell-rise-dwell cam curves of the paper's Table I.

Each entry gives S, V, A, J exactly: from a closed form, or from the
universal cam curve (``sloshopt.universal``) for Nos. 3, 6, 7, 8, 14, 15 and
16, never by differencing.  Everything is dimensionless: T = t / t_f in
[0, 1], S = s / s_f, V = dS/dT, A = d2S/dT2, J = d3S/dT3.

Only Nos. 1-4 and 6-8 are pinned down by sources we could read.  The others
come from the name and a stated rule, with ``source`` starting
"derived here:" and ``confidence`` "low"; ``note`` gives the rule.  The
unsymmetrical curves (Nos. 11-14) share one construction: an acceleration
phase on [0, p] and a deceleration phase on [p, 1], each an "arch" of
acceleration that is zero at both of its ends, with the velocity peak at
T = p = ``UNSYMMETRICAL_PEAK``.  Kubota's parabolic sine (No. 9) is the same
construction with parabolic arches and p = 1/2.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import partial

import numpy as np
from numpy.polynomial import Polynomial
from scipy.special import expit

from .curve import DEFAULT_POINTS, Curve, CurveError, grid
from .universal import UNIVERSAL_PRESETS, universal_samples, validate_breakpoints

__all__ = [
    "CONFIDENCE_LEVELS",
    "GUTMAN_F3",
    "GUTMAN_F5",
    "UNSYMMETRICAL_PEAK",
    "StandardCurve",
    "STANDARD_CURVES",
    "standard_curve",
    "standard_curves",
]

CONFIDENCE_LEVELS = ("high", "medium", "low")
"""high: the curve is unambiguous and sourced; medium: sourced, but through a
secondary source or with a variant choice; low: derived here from the name."""

UNSYMMETRICAL_PEAK = 0.4
"""T of the velocity peak of the unsymmetrical curves (Nos. 11-14): a choice
made here (a shorter acceleration phase and a gentler stop), not a published
value."""

SamplesFn = Callable[[np.ndarray], tuple]


@dataclass(frozen=True)
class StandardCurve:
    """One row of Table I with what we know about it.

    Parameters
    ----------
    number : int
        Table I No. (1-16).
    name : str
        Stable kebab-case name, the key of ``STANDARD_CURVES``.
    title : str
        Table I wording.
    formula : str
        One line of plain text.
    source : str
        The reference the definition rests on, or ``"derived here: ..."``.
    confidence : str
        One of ``CONFIDENCE_LEVELS``.
    note : str
        Caveats and, for derived curves, the derivation.
    published : dict
        Characteristic values a source really prints (keys ``Vm``, ``Am``,
        ``Jm``); empty if none.
    function : callable, optional
        ``function(T) -> (S, V, A, J)`` for closed forms.
    breakpoints : tuple of 6 floats, optional
        Universal cam vector T1..T6; exactly one of ``function`` and
        ``breakpoints`` is given.
    dwell_rise_dwell : bool
        Whether eq 4 holds (V = A = 0 at both ends).
    """

    number: int
    name: str
    title: str
    formula: str
    source: str
    confidence: str
    note: str
    published: dict = field(default_factory=dict, compare=False)
    function: SamplesFn | None = None
    breakpoints: tuple[float, ...] | None = None
    dwell_rise_dwell: bool = True

    def __post_init__(self):
        if (self.function is None) == (self.breakpoints is None):
            raise ValueError(f"{self.name}: give exactly one of function and breakpoints")
        if self.confidence not in CONFIDENCE_LEVELS:
            raise ValueError(f"{self.name}: confidence must be one of {', '.join(CONFIDENCE_LEVELS)}")
        if self.breakpoints is not None:
            object.__setattr__(self, "breakpoints", tuple(float(v) for v in validate_breakpoints(self.breakpoints)))

    def samples(self, T) -> np.ndarray:
        """S, V, A, J at ``T`` (values in [0, 1]); shape ``(4, len(T))``."""
        T = np.asarray(T, dtype=float)
        if self.breakpoints is not None:
            return universal_samples(self.breakpoints, T)[0]
        return np.array([np.broadcast_to(np.asarray(c, float), T.shape) for c in self.function(T)])

    def curve(self, n_points: int = DEFAULT_POINTS) -> Curve:
        """The curve on the uniform grid; ``meta`` carries number, title, source, confidence."""
        meta = {
            "number": self.number,
            "title": self.title,
            "source": self.source,
            "confidence": self.confidence,
            "dwell_rise_dwell": self.dwell_rise_dwell,
        }
        if self.breakpoints is not None:
            meta["breakpoints"] = list(self.breakpoints)
        return Curve(self.samples(grid(n_points)), self.name, meta)


# --- closed forms -----------------------------------------------------------------


def _cubic(T):
    return 3 * T**2 - 2 * T**3, 6 * T * (1 - T), 6 - 12 * T, -12.0


def _poly5(T):
    return (
        10 * T**3 - 15 * T**4 + 6 * T**5,
        30 * T**2 * (1 - T) ** 2,
        60 * T * (1 - T) * (1 - 2 * T),
        60 - 360 * T + 360 * T**2,
    )


def _harmonic(T, coeffs):
    """S = T - sum_k v_k sin(2 pi k T) / (2 pi k); V(0) = 0 needs sum v_k = 1.

    ``coeffs`` maps the harmonic k to v_k, the amplitude of cos(2 pi k T) in V.
    """
    w = 2 * math.pi
    S, V, A, J = T.copy(), np.ones_like(T), np.zeros_like(T), np.zeros_like(T)
    for k, v in coeffs.items():
        x = w * k * T
        S -= v * np.sin(x) / (w * k)
        V -= v * np.cos(x)
        A += v * w * k * np.sin(x)
        J += v * (w * k) ** 2 * np.cos(x)
    return S, V, A, J


def _minimax_135():
    """v1, v3, v5 of the harmonic 1-3-5 curve with the least peak acceleration.

    Write A / (2 pi) = sin(x) Q(cos^2 x) with Q quadratic; V(0) = 0 becomes
    the integral of Q(c^2) over c in [0, 1] equal to 1.  At the optimum the
    peak is reached at x = pi/2 and where cos^2 x = 3/5 (the KKT condition),
    which gives the peak M = 9 / (4 + 5 sqrt(5/2)) in closed form.
    """
    r = math.sqrt(2.5)
    m = 9 / (4 + 5 * r)
    gamma = 25 / 36 * (4 - r) * m  # Q(w) = m + beta w + gamma w^2
    beta = (25 * r / 12 - 10 / 3) * m
    v5 = gamma / 80
    v3 = beta / 12 + gamma / 16
    return {1: 1 - v3 - v5, 3: v3, 5: v5}


GUTMAN_F3 = {1: 15 / 16, 3: 1 / 16}
"""Harmonic amplitudes v_k (k -> v_k) of Gutman F-3 (Chen 1982, Rothbart 2004)."""
GUTMAN_F5 = _minimax_135()
"""Harmonic amplitudes v_k of our Gutman F-5 (least peak acceleration, harmonics 1, 3, 5)."""


def _exponential(T):
    """S = 1 / (1 + exp(phi)), phi = 1/T - 1/(1 - T): all derivatives vanish at both ends."""
    S, V, A, J = np.zeros_like(T), np.zeros_like(T), np.zeros_like(T), np.zeros_like(T)
    S[T >= 1] = 1.0
    inner = (T > 0) & (T < 1)
    t, u = T[inner], 1 - T[inner]
    s = expit(1 / u - 1 / t)
    g = s * expit(1 / t - 1 / u)  # S (1 - S) without cancellation
    d1 = -(t**-2 + u**-2)  # phi', phi'', phi'''
    d2 = 2 * (t**-3 - u**-3)
    d3 = -6 * (t**-4 + u**-4)
    s1, s2, s3 = -g, (1 - 2 * s) * g, 2 * g * g - (1 - 2 * s) ** 2 * g  # dS/dphi, d2S/dphi2, d3S/dphi3
    S[inner] = s
    V[inner] = s1 * d1
    A[inner] = s2 * d1**2 + s1 * d2
    J[inner] = s3 * d1**3 + 3 * s2 * d1 * d2 + s1 * d3
    return S, V, A, J


def _arch_peak_velocity(a, b):
    """V at the junction of the two arch phases: S(1) = 1 fixes it at (a + b + 2) / (b + 1)."""
    return (a + b + 2) / (b + 1)


def _arch_phase(t, length, a, b, v_peak):
    """S, V, A, J of one phase that leaves a dwell at t = 0 and peaks at t = ``length``.

    The acceleration is the arch u^a (1 - u)^b, u = t / length, scaled so that
    V(length) = ``v_peak``.
    """
    u = t / length
    arch = Polynomial([0, 1]) ** a * Polynomial([1, -1]) ** b
    unit = arch / arch.integ()(1.0)  # unit area over u in [0, 1]
    vel = unit.integ()
    return (
        length * v_peak * vel.integ()(u),
        v_peak * vel(u),
        v_peak / length * unit(u),
        v_peak / length**2 * unit.deriv()(u),
    )


def _two_phase_arch(T, peak, a, b):
    """Acceleration arch on [0, peak], mirrored deceleration arch on [peak, 1].

    The mirror is S(T) = 1 - S_h(1 - T) with the phase of length 1 - peak;
    both phases reach the same V (``_arch_peak_velocity``), and S(peak) = peak.
    """
    v_peak = _arch_peak_velocity(a, b)
    first = T <= peak
    out = np.empty((4,) + T.shape)
    out[:, first] = _arch_phase(T[first], peak, a, b, v_peak)
    S, V, A, J = _arch_phase(1 - T[~first], 1 - peak, a, b, v_peak)
    out[:, ~first] = 1 - S, V, -A, J
    return tuple(out)


def _arch_formula(peak, a, b):
    """One-line text of ``_two_phase_arch``: the two arch amplitudes in T units."""
    beta = math.gamma(a + 1) * math.gamma(b + 1) / math.gamma(a + b + 2)
    v_peak = _arch_peak_velocity(a, b)

    def arch(var, exp_a, exp_b):
        return f"{var}" + (f"^{exp_a}" if exp_a > 1 else "") + f"(1-{var})" + (f"^{exp_b}" if exp_b > 1 else "")

    up, down = v_peak / (peak * beta), v_peak / ((1 - peak) * beta)
    return (
        f"A = {up:.6g} {arch('u', a, b)}, u = T/{peak:g} on [0, {peak:g}]; "
        f"A = -{down:.6g} {arch('w', a, b)}, w = (1-T)/{1 - peak:g} on [{peak:g}, 1]; V(T={peak:g}) = {v_peak:.6g}"
    )


# --- Table I ------------------------------------------------------------------------

_P = UNSYMMETRICAL_PEAK
_ARCH_RULE = (
    "two phases split at the velocity peak T = p: the acceleration on [0, p] is the arch u^a(1-u)^b "
    "(u = T/p), the deceleration on [p, 1] the same arch mirrored (w = (1-T)/(1-p)); V(p) from S(1) = 1. "
    "Every phase is a polynomial of the named degree a + b + 2 in T, V >= 0, and eq 4 holds."
)

_ENTRIES = (
    StandardCurve(
        1,
        "cubic",
        "Cubic",
        "S = 3T^2 - 2T^3",
        "classical cubic ('2-3 polynomial'), Norton, Cam Design and Manufacturing Handbook (2009), ch. 3",
        "high",
        "NOT dwell-rise-dwell: S and V meet eq 4 but A(0) = 6 and A(1) = -6, so the acceleration jumps "
        "at both ends and the jerk is infinite there (Table I lists it anyway).",
        {},
        _cubic,
        dwell_rise_dwell=False,
    ),
    StandardCurve(
        2,
        "poly5",
        "5th Power Polynomial",
        "S = 10T^3 - 15T^4 + 6T^5",
        "3-4-5 polynomial, Rothbart, Cam Design Handbook (2004), ch. 4; Norton (2009)",
        "high",
        "Lowest-degree polynomial meeting eq 4; Jm = J(0) = 60.",
        {"Vm": 1.875, "Am": 5.7735},
        _poly5,
    ),
    StandardCurve(
        3,
        "cycloidal",
        "Cycloidal",
        "S = T - sin(2 pi T)/(2 pi); universal cam (1/4, 1/4, 1/2, 1/2, 3/4, 3/4)",
        "classical cycloidal; values from the universal-cam table of Makino's characteristic values "
        "(hikari-cam.co.jp, 'CY 2.000 6.283 39.48')",
        "high",
        "Built through the universal cam; equal to the closed form.",
        {"Vm": 2.0, "Am": 6.283, "Jm": 39.48},
        breakpoints=UNIVERSAL_PRESETS["cycloidal"],
    ),
    StandardCurve(
        4,
        "gutman-f3",
        "Gutman F-3",
        "S = T - 15/(32 pi) sin(2 pi T) - 1/(96 pi) sin(6 pi T)",
        "Gutman (1951), 'To avoid vibration, try this new cam profile', via Chen, Mechanics and Design of "
        "Cam Mechanisms (1982) and Rothbart (2004) sec. 4 ('Gutman 1-3 harmonic', fig. 4.10, dated 1961 there)",
        "medium",
        "Harmonics 1 and 3 of 2 pi T. Checked here: its coefficients are exactly those that minimise the "
        "peak acceleration among such curves with V(0) = 0 (Am = 2 pi sqrt(2/3) = 5.1302); that rule "
        "defines gutman-f5. No published characteristic values found.",
        {},
        partial(_harmonic, coeffs=GUTMAN_F3),
    ),
    StandardCurve(
        5,
        "gutman-f5",
        "Gutman F-5",
        f"S = T - sum_k v_k sin(2 pi k T)/(2 pi k), k = 1, 3, 5; v1 = {GUTMAN_F5[1]:.10f}, "
        f"v3 = {GUTMAN_F5[3]:.10f}, v5 = {GUTMAN_F5[5]:.10f}",
        "derived here: harmonics 1, 3, 5 (Rothbart 2004 sec. 4: Gutman's fifth-order harmonic curve keeps the "
        "first three terms of the parabolic curve's Fourier series), coefficients by the rule that reproduces "
        "F-3 exactly: least peak acceleration subject to V(0) = 0",
        "low",
        "Derivation: A/(2 pi) = sum k v_k sin(k x), x = 2 pi T, with sum v_k = 1 (V(0) = 0; A(0) = 0 and "
        "S(1) = 1 hold for any v). Minimising max A equalises the peaks at T = 1/4 and where "
        "cos^2(2 pi T) = 3/5, giving Am = 2 pi * 9/(4 + 5 sqrt(5/2)) = 4.7497 (F-3 by the same rule: 5.1302). "
        "Gutman's own coefficients were not available to us.",
        {},
        partial(_harmonic, coeffs=GUTMAN_F5),
    ),
    StandardCurve(
        6,
        "modified-trapezoid",
        "Modified Trapezoid",
        "universal cam (1/8, 3/8, 1/2, 1/2, 5/8, 7/8)",
        "Makino's universal cam curve (1977); values from the same characteristic-value table "
        "(hikari-cam.co.jp, 'MT 2.000 4.888 61.43')",
        "high",
        "Quarter sine, constant, quarter cosine in each half of the acceleration.",
        {"Vm": 2.0, "Am": 4.888, "Jm": 61.43},
        breakpoints=UNIVERSAL_PRESETS["modified-trapezoid"],
    ),
    StandardCurve(
        7,
        "modified-sine",
        "Modified Sine",
        "universal cam (1/8, 1/8, 1/2, 1/2, 7/8, 7/8)",
        "Makino's universal cam curve (1977); Rothbart (2004) sec. 3; values from the characteristic-value "
        "table (hikari-cam.co.jp)",
        "high",
        "Jm = 69.47 is the positive jerk at the ends; the negative jerk is -23.16.",
        {"Vm": 1.7596, "Am": 5.528, "Jm": 69.47},
        breakpoints=UNIVERSAL_PRESETS["modified-sine"],
    ),
    StandardCurve(
        8,
        "modified-constant-velocity",
        "Modified Constant Velocity",
        "universal cam (1/16, 1/16, 1/4, 3/4, 15/16, 15/16)",
        "Makino's universal cam curve (1977); values from the characteristic-value table (hikari-cam.co.jp, MCV50)",
        "medium",
        "The MCV50 variant (constant velocity over the middle half); Table I does not say which "
        "constant-velocity fraction it means.",
        {"Vm": 1.2753, "Am": 8.0127, "Jm": 201.3},
        breakpoints=UNIVERSAL_PRESETS["modified-constant-velocity"],
    ),
    StandardCurve(
        9,
        "kubota-parabolic-sine",
        "Kubota Parabolic Sine",
        "S = 8T^3 - 8T^4 on [0, 1/2], S(T) = 1 - S(1 - T) on [1/2, 1] (A = 96 T (1/2 - T) on [0, 1/2])",
        "derived here: the cycloid's half-sine acceleration arches replaced by parabolic arches",
        "low",
        "Derivation: 'parabolic sine' read as a parabola in place of each sine half-wave of the cycloidal "
        "acceleration; the unsymmetrical construction with p = 1/2, a = b = 1 (" + _ARCH_RULE + ") "
        "Vm = 2, Am = 6, Jm = 48 (at the ends and at T = 1/2). Not expressible by the universal cam, as the "
        "paper says. Kubota's definition was not available to us.",
        {},
        partial(_two_phase_arch, peak=0.5, a=1, b=1),
    ),
    StandardCurve(
        10,
        "jimbo-exponential",
        "Jimbo Exponential",
        "S = 1/(1 + exp(1/T - 1/(1 - T))), S(0) = 0, S(1) = 1",
        "derived here: the standard C-infinity exponential transition exp(-1/T) / (exp(-1/T) + exp(-1/(1-T)))",
        "low",
        "Derivation: the exponential curve whose every derivative vanishes at both dwells (so eq 4 holds to "
        "all orders); symmetric, Vm = V(1/2) = 2. V, A, J are the exact chain-rule derivatives of the "
        "logistic in phi = 1/T - 1/(1-T). Jimbo's definition was not available to us.",
        {},
        _exponential,
    ),
    StandardCurve(
        11,
        "unsymmetrical-poly4",
        "Unsymmetrical 4th Power Polynomial",
        _arch_formula(_P, 1, 1),
        f"derived here: unsymmetrical arch construction, degree 4 (a = b = 1), velocity peak at T = {_P:g}",
        "low",
        "Derivation: " + _ARCH_RULE + " Degree 4 is the lowest for which a phase can leave a dwell and end "
        "with A = 0 (a parabolic arch; no single quartic meets eq 4). The jerk jumps at T = p.",
        {},
        partial(_two_phase_arch, peak=_P, a=1, b=1),
    ),
    StandardCurve(
        12,
        "unsymmetrical-poly6",
        "Unsymmetrical 6th Power Polynomial",
        _arch_formula(_P, 2, 2),
        f"derived here: unsymmetrical arch construction, degree 6 (a = b = 2), velocity peak at T = {_P:g}",
        "low",
        "Derivation: " + _ARCH_RULE + " a = b = 2 also makes J = 0 at both dwells and at T = p, so the jerk "
        "is continuous.",
        {},
        partial(_two_phase_arch, peak=_P, a=2, b=2),
    ),
    StandardCurve(
        13,
        "unsymmetrical-poly7",
        "Unsymmetrical 7th Power Polynomial",
        _arch_formula(_P, 3, 2),
        f"derived here: unsymmetrical arch construction, degree 7 (a = 3, b = 2), velocity peak at T = {_P:g}",
        "low",
        "Derivation: " + _ARCH_RULE + " The odd degree puts the extra zero of the arch at the dwells "
        "(J = dJ/dT = 0 there), which matter most for residual vibration; J is continuous (0 at T = p).",
        {},
        partial(_two_phase_arch, peak=_P, a=3, b=2),
    ),
    StandardCurve(
        14,
        "unsymmetrical-cycloidal",
        "Unsymmetrical Cycloidal",
        f"universal cam ({_P / 2:g}, {_P / 2:g}, {_P:g}, {_P:g}, {(1 + _P) / 2:g}, {(1 + _P) / 2:g}): "
        f"A = (pi/{_P:g}) sin(pi T/{_P:g}) on [0, {_P:g}], -(pi/{1 - _P:g}) sin(pi (1-T)/{1 - _P:g}) after",
        f"derived here: half-sine acceleration over [0, p] and [p, 1], p = {_P:g} (the paper: expressible by the "
        "universal cam)",
        "low",
        "Derivation: the cycloid with its velocity peak moved to T = p (the arch construction with sine "
        "arches); Vm = 2, Am = pi/p, Am- = pi/(1-p), Jm = (pi/p)^2. p is our choice.",
        {},
        breakpoints=(_P / 2, _P / 2, _P, _P, (1 + _P) / 2, (1 + _P) / 2),
    ),
    StandardCurve(
        15,
        "ferguson-iv",
        "Ferguson IV",
        "universal cam (1/6, 1/3, 1/2, 1/2, 2/3, 5/6)",
        "derived here: a modified trapezoid whose acceleration phases are split in equal thirds "
        "(quarter sine, constant, quarter cosine)",
        "low",
        "Derivation: the paper says No. 15 is a universal cam; Japanese cam software lists Ferguson's curve "
        "among the modified trapezoids (hikari-cam.co.jp: 'one-dwell modified trapezoid, Ferguson'), so we take "
        "a symmetric modified trapezoid distinct from No. 6 (1:2:1 split) with a 1:1:1 split. The meaning "
        "of 'IV' was not found.",
        {},
        breakpoints=(1 / 6, 1 / 3, 1 / 2, 1 / 2, 2 / 3, 5 / 6),
    ),
    StandardCurve(
        16,
        "makino-trapezoid",
        "Makino Trapezoid",
        "universal cam (1/8, 3/8, 1/2, 1/2, 3/4, 3/4)",
        "derived here: read as Makino's trapecloid, modified-trapezoid acceleration then cycloidal deceleration",
        "low",
        "Derivation: the first half is the modified trapezoid's (Amp = 4.888), the second the cycloid's "
        "(Amm = 2 pi); both reach V(1/2) = 2 and S(1/2) = 1/2, so the halves join with no rescaling. The jerk "
        "jumps at T = 1/2 (-61.43 to -39.48). Makino's own breakpoints were not available to us.",
        {},
        breakpoints=(1 / 8, 3 / 8, 1 / 2, 1 / 2, 3 / 4, 3 / 4),
    ),
)

STANDARD_CURVES: dict[str, StandardCurve] = {entry.name: entry for entry in _ENTRIES}
"""Table I, in order (No. 1-16), keyed by kebab-case name."""


def standard_curve(name: str, n_points: int = DEFAULT_POINTS) -> Curve:
    """The standard curve ``name`` on ``n_points`` grid points.

    Raises
    ------
    CurveError
        If ``name`` is not a key of ``STANDARD_CURVES``; the message lists them.
    """
    try:
        entry = STANDARD_CURVES[name]
    except KeyError:
        raise CurveError(f"unknown standard curve {name!r}; known: {', '.join(STANDARD_CURVES)}") from None
    return entry.curve(n_points)


def standard_curves(n_points: int = DEFAULT_POINTS) -> list[Curve]:
    """All 16 standard curves in Table I order."""
    return [entry.curve(n_points) for entry in STANDARD_CURVES.values()]
