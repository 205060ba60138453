"""The universal cam curve (paper eqs 5-10), with eq 9 corrected.

The acceleration is built from seven segments on the breakpoints
``0 <= T1 <= ... <= T6 <= 1``: a quarter sine rising to +Amp, a constant +Amp,
a quarter cosine falling to 0, a dwell at 0, and the mirror image with -Amm.
Every segment is integrated in closed form, so S, V, A, J are exact.

Amp and Amm follow from V(1) = 0 and S(1) = 1.  Both conditions are linear in
(Amp, Amm), so they are solved from the curve built with unit amplitudes
rather than from the printed eq 9, whose second line has ``+D1^2`` and
``+D5^2`` where integration gives ``-D1^2`` and ``-D5^2``.
"""

from __future__ import annotations

import numba
import numpy as np

from .curve import DEFAULT_POINTS, Curve, CurveError, grid

__all__ = [
    "universal_curve",
    "universal_samples",
    "universal_samples_batch",
    "validate_breakpoints",
    "UNIVERSAL_PRESETS",
]

UNIVERSAL_PRESETS = {
    "modified-sine": (1 / 8, 1 / 8, 1 / 2, 1 / 2, 7 / 8, 7 / 8),
    "modified-trapezoid": (1 / 8, 3 / 8, 1 / 2, 1 / 2, 5 / 8, 7 / 8),
    "cycloidal": (1 / 4, 1 / 4, 1 / 2, 1 / 2, 3 / 4, 3 / 4),
    "modified-constant-velocity": (1 / 16, 1 / 16, 1 / 4, 3 / 4, 15 / 16, 15 / 16),
}
"""Breakpoint vectors (T1..T6) of standard curves that the universal cam expresses."""

# Segment kinds: rising quarter sine, constant, falling quarter cosine.
_SINE, _CONST, _COSINE = 0, 1, 2
_KINDS = np.array([_SINE, _CONST, _COSINE, _CONST, _SINE, _CONST, _COSINE])


def validate_breakpoints(breakpoints) -> np.ndarray:
    """Return T1..T6 as an array, or raise CurveError naming what is wrong.

    Requires six finite values with 0 <= T1 <= ... <= T6 <= 1 (eq 5), a
    non-empty positive part (T3 > 0) and a non-empty negative part (T4 < 1).
    """
    try:
        b = np.asarray(breakpoints, dtype=float).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise CurveError(f"universal breakpoints must be 6 numbers: {exc}") from exc
    if b.size != 6:
        raise CurveError(f"universal breakpoints must be 6 numbers T1..T6, got {b.size}")
    if not np.all(np.isfinite(b)):
        raise CurveError("universal breakpoints T1..T6 must be finite")
    for i, v in enumerate(b, start=1):
        if not 0.0 <= v <= 1.0:
            raise CurveError(f"universal breakpoint T{i} = {v:g} is outside [0, 1]")
    for i in range(5):
        if b[i] > b[i + 1]:
            raise CurveError(f"universal breakpoints must be ordered: T{i + 1} = {b[i]:g} > T{i + 2} = {b[i + 1]:g}")
    if b[2] <= 0.0:
        raise CurveError("universal breakpoints give no positive acceleration: T3 must be > 0")
    if b[3] >= 1.0:
        raise CurveError("universal breakpoints give no negative acceleration: T4 must be < 1")
    return b


@numba.njit(cache=True)
def _segment(kind, tau, L, d, inside):
    """Unit-amplitude a, j, v = int a, s = int v at local time tau of a segment
    of length L and Delta d (eq 8).  Past it (``inside`` false) a = j = 0 and
    v, s continue from the end values (v(L) = d for every kind)."""
    if L <= 0.0:
        return 0.0, 0.0, 0.0, 0.0
    if not inside:
        s_end = d * (L - d) if kind == 0 else (0.5 * L * L if kind == 1 else d * d)
        return 0.0, 0.0, d, s_end + d * (tau - L)
    if kind == 0:
        u = tau / d
        return np.sin(u), np.cos(u) / d, d * (1.0 - np.cos(u)), d * (tau - d * np.sin(u))
    if kind == 1:
        return 1.0, 0.0, tau, 0.5 * tau * tau
    u = tau / d
    return np.cos(u), -np.sin(u) / d, d * np.sin(u), d * d * (1.0 - np.cos(u))


@numba.njit(cache=True)
def _fill(b, T, kinds, out):
    """Samples (4, len(T)) of the universal curve with breakpoints b (6,) into out;
    returns (Amp, Amm).

    Amp and Amm solve V(1) = 0 and S(1) = 1, which are linear in them: the
    unit-amplitude parts' end values give a 2x2 system (eq 9, corrected).
    """
    edges = np.empty(8)
    edges[0], edges[7] = 0.0, 1.0
    edges[1:7] = b
    end = np.zeros((2, 2))  # part, (S(1), V(1)) at unit amplitude
    for i in range(7):
        if i == 3:
            continue
        L = edges[i + 1] - edges[i]
        d = L if kinds[i] == 1 else 2.0 / np.pi * L
        part = 0 if i < 3 else 1
        _, _, v, s = _segment(kinds[i], 1.0 - edges[i], L, d, False)
        end[part, 0] += s
        end[part, 1] += v
    # amp * pos - amm * neg = (1, 0) for (S, V)
    det = -end[0, 0] * end[1, 1] + end[1, 0] * end[0, 1]
    amp = -end[1, 1] / det
    amm = -end[0, 1] / det
    for k in range(T.size):
        S = V = A = J = 0.0
        for i in range(7):
            if i == 3 or T[k] < edges[i]:
                continue
            L = edges[i + 1] - edges[i]
            d = L if kinds[i] == 1 else 2.0 / np.pi * L
            scale = amp if i < 3 else -amm
            tau = T[k] - edges[i]
            inside = tau < L or (edges[i + 1] >= 1.0 and T[k] >= 1.0)  # T = 1 belongs to the last segment
            a, j, v, s = _segment(kinds[i], tau, L, d, inside)
            S += scale * s
            V += scale * v
            A += scale * a
            J += scale * j
        out[0, k], out[1, k], out[2, k], out[3, k] = S, V, A, J
    return amp, amm


@numba.njit(cache=True, parallel=True)
def _fill_batch(b, T, kinds, out, amps):
    for m in numba.prange(b.shape[0]):
        amps[m, 0], amps[m, 1] = _fill(b[m], T, kinds, out[m])


def universal_samples_batch(breakpoints: np.ndarray, T: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """S, V, A, J of many universal cam curves at ``T``.

    ``breakpoints`` ``(m, 6)`` must each pass ``validate_breakpoints``.
    Returns samples ``(m, 4, len(T))`` and (Amp, Amm) ``(m, 2)``.
    """
    b = np.ascontiguousarray(np.asarray(breakpoints, float).reshape(-1, 6))
    T = np.ascontiguousarray(T, dtype=float)
    out = np.empty((b.shape[0], 4, T.size))
    amps = np.empty((b.shape[0], 2))
    _fill_batch(b, T, _KINDS, out, amps)
    return out, amps


def universal_samples(breakpoints, T: np.ndarray) -> tuple[np.ndarray, tuple[float, float]]:
    """S, V, A, J of the universal cam curve at ``T``; shape ``(4, len(T))``.

    Also returns (Amp, Amm), the peak magnitudes of the acceleration.
    """
    samples, amps = universal_samples_batch(validate_breakpoints(breakpoints)[None], np.atleast_1d(T))
    return samples[0], (float(amps[0, 0]), float(amps[0, 1]))


def universal_curve(breakpoints, n_points: int = DEFAULT_POINTS, name: str = "") -> Curve:
    """The universal cam curve for breakpoints T1..T6 on the uniform grid."""
    samples, (amp, amm) = universal_samples(breakpoints, grid(n_points))
    b = [float(v) for v in validate_breakpoints(breakpoints)]
    label = name or "universal:" + ",".join(f"{v:g}" for v in b)
    return Curve(samples, label, {"breakpoints": b, "Amp": amp, "Amm": amm})
