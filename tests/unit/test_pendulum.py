"""The surrogate against a tight-tolerance reference solve computed here."""

import numpy as np
import pytest
from conftest import random_breakpoints
from scipy.integrate import solve_ivp
from sloshopt.curves.curve import DEFAULT_POINTS
from sloshopt.curves.universal import UNIVERSAL_PRESETS, universal_curve, universal_samples
from sloshopt.evaluators import SurrogateEvaluator
from sloshopt.physics.motion import MotionParams, wheel_kinematics
from sloshopt.physics.pendulum import PendulumParams, simulate


def reference_objectives(breakpoints, motion: MotionParams, pend: PendulumParams, t_r: float):
    """(H1, H2) from DOP853 (rtol 1e-11) on the closed-form universal curve, lag as a state."""
    R = motion.R_w * (motion.t_f**2 if pend.reading == "paper" else 1.0)

    def rhs(t, y):
        th, px, wx, py, wy = y
        if t < motion.t_f:
            s = universal_samples(breakpoints, np.array([t / motion.t_f]))[0][:, 0]
            ref, dref = motion.theta_f * s[0], motion.theta_f / motion.t_f * s[1]
        else:
            ref, dref = motion.theta_f, 0.0
        w = (ref - th) / motion.tau
        a = (dref - w) / motion.tau
        return [
            w,
            wx,
            -R / pend.l * a * np.cos(px) - pend.g / pend.l * np.sin(px) - pend.c_m * wx,
            wy,
            -R / pend.l * w * w * np.cos(py) - pend.g / pend.l * np.sin(py) - pend.c_m * wy,
        ]

    sol = solve_ivp(
        rhs, (0, motion.t_c), [0.0] * 5, method="DOP853", rtol=1e-11, atol=1e-13, dense_output=True, max_step=2e-3
    )
    t = np.linspace(0, motion.t_c, 150001)
    y = sol.sol(t)
    phi = np.arctan(np.hypot(np.tan(y[1]), np.tan(y[3])))
    return phi.max(), phi[t >= t_r].max()


CASES = [
    (UNIVERSAL_PRESETS["modified-sine"], "physical"),
    (UNIVERSAL_PRESETS["modified-sine"], "paper"),
    (UNIVERSAL_PRESETS["modified-trapezoid"], "physical"),
    (UNIVERSAL_PRESETS["cycloidal"], "paper"),
]


@pytest.mark.parametrize("breakpoints, reading", CASES)
def test_standard_curves_match_reference_to_1e5(breakpoints, reading):
    motion, pend = MotionParams(), PendulumParams(reading=reading)
    H = simulate(universal_curve(breakpoints).samples, motion, pend, 0.6).H[0]
    np.testing.assert_allclose(H, reference_objectives(breakpoints, motion, pend, 0.6), atol=1e-5)


def test_random_universal_curves_match_reference_to_1e5():
    rng = np.random.default_rng(5)
    vectors = random_breakpoints(rng, 4)
    motion = MotionParams()
    for reading, b in zip(("physical", "paper", "physical", "paper"), vectors):
        pend = PendulumParams(reading=reading)
        H = simulate(universal_curve(b).samples, motion, pend, 0.6).H[0]
        np.testing.assert_allclose(H, reference_objectives(b, motion, pend, 0.6), atol=1e-5)


def test_grid_doubling_moves_result_below_1e6():
    motion, pend = MotionParams(), PendulumParams()
    b = UNIVERSAL_PRESETS["modified-sine"]
    coarse = simulate(universal_curve(b, DEFAULT_POINTS).samples, motion, pend, 0.6).H
    fine = simulate(universal_curve(b, 2 * DEFAULT_POINTS - 1).samples, motion, pend, 0.6).H
    assert np.max(np.abs(coarse - fine)) < 1e-6


def test_paper_reading_is_physical_model_with_radius_times_tf_squared():
    b = UNIVERSAL_PRESETS["modified-sine"]
    base = MotionParams()
    scaled = MotionParams(R_w=base.R_w * base.t_f**2)
    samples = universal_curve(b).samples
    paper = simulate(samples, base, PendulumParams(reading="paper"), 0.6).H
    physical_scaled = simulate(samples, scaled, PendulumParams(reading="physical"), 0.6).H
    np.testing.assert_allclose(paper, physical_scaled, rtol=1e-14)


def test_small_forcing_is_linear_pendulum_with_known_frequency():
    """With a tiny radius the pendulum is linear: free residual oscillation at sqrt(g/l)."""
    motion = MotionParams(R_w=1e-6)
    pend = PendulumParams(c_m=0.0, step=1e-3)
    sim = simulate(universal_curve(UNIVERSAL_PRESETS["cycloidal"]).samples, motion, pend, 0.6)
    phi = sim.phi[0]
    late = sim.t > 0.8
    peaks = np.flatnonzero((phi[1:-1] > phi[:-2]) & (phi[1:-1] >= phi[2:]))
    peaks = peaks[late[1:-1][peaks]]
    # phi = |phi_x| (phi_y is second order in R_w here): its peaks come every half period.
    period = 2 * np.mean(np.diff(sim.t[peaks + 1]))
    assert period == pytest.approx(2 * np.pi * np.sqrt(pend.l / pend.g), rel=2e-3)
    # Undamped: the residual amplitude stays constant.
    assert np.ptp(phi[peaks + 1]) < 1e-3 * phi[peaks + 1].max()


def test_lag_kinematics_are_consistent():
    motion = MotionParams()
    kin = wheel_kinematics(universal_curve(UNIVERSAL_PRESETS["modified-sine"]).samples, motion, 1.5, 15000)
    t = kin.t
    np.testing.assert_allclose(np.gradient(kin.theta[0], t)[2:-2], kin.omega[0, 2:-2], atol=1e-4)
    np.testing.assert_allclose(np.gradient(kin.omega[0], t)[2:-2], kin.alpha[0, 2:-2], atol=5e-2)
    # Rest to rest: the wheel ends at theta_f, at rest.
    assert kin.theta[0, -1] == pytest.approx(motion.theta_f, abs=1e-9)
    assert abs(kin.omega[0, -1]) < 1e-8


def test_surrogate_result_is_reproducible_and_labelled():
    c = universal_curve(UNIVERSAL_PRESETS["modified-sine"])
    a, b = SurrogateEvaluator().evaluate([c, c])
    assert a.status == "ok" and a.units == "rad"
    assert a.H1 == b.H1 and a.H2 == b.H2
    assert a.H2 <= a.H1
    assert a.series.shape == a.t.shape and a.series.max() <= a.H1 + 1e-12


@pytest.mark.parametrize(
    "field, kwargs", [("reading", {"reading": "nope"}), ("l", {"l": -1.0}), ("c_m", {"c_m": -0.1})]
)
def test_bad_pendulum_parameters_name_the_field(field, kwargs):
    with pytest.raises(ValueError, match=field):
        PendulumParams(**kwargs)


@pytest.mark.parametrize("field, kwargs", [("t_c", {"t_c": 0.1}), ("tau", {"tau": -1.0}), ("R_w", {"R_w": 0.0})])
def test_bad_motion_parameters_name_the_field(field, kwargs):
    with pytest.raises(ValueError, match=field):
        MotionParams(**kwargs)
