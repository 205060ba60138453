"""The speed-up search: against a closed form and against a brute-force scan on the surrogate."""

import math

import numpy as np
import pytest
from sloshopt.curves.standard import standard_curve
from sloshopt.evaluators import SurrogateEvaluator
from sloshopt.evaluators.base import Result, Status
from sloshopt.physics.motion import MotionParams
from sloshopt.physics.pendulum import PendulumParams
from sloshopt.study.speedup import SpeedupSearch, find_speedup, shifted_motion

MOTION = MotionParams()  # t_f 0.45 s, t_c 1.5 s
T_R = 0.6


def test_shifted_motion_keeps_the_dwell_and_the_residual_delay():
    m, t_r = shifted_motion(MOTION, T_R, 0.36)
    assert m.t_f == 0.36 and m.t_c == pytest.approx(1.5 - 0.09) and t_r == pytest.approx(0.51)
    assert m.t_c - m.t_f == pytest.approx(MOTION.t_c - MOTION.t_f)


def test_levels_falling_as_one_over_t_squared_give_the_closed_form_index_time():
    """H = k / t_f² (a quasi-static tilt): the curve with k = 0.8 meets the reference (k = 1 at 0.45 s) down
    to t_f = 0.45 sqrt(0.8)."""

    def evaluate(curve, motion, t_r):
        k = 1.0 if curve.name == "modified-sine" else 0.8
        return Result(Status.OK, k / motion.t_f**2, 0.5 * k / motion.t_f**2, "m")

    found = find_speedup(
        evaluate, standard_curve("cycloidal"), standard_curve("modified-sine"), SpeedupSearch(MOTION, T_R, rel_tol=1e-3)
    )
    exact = 0.45 * math.sqrt(0.8)
    assert found.status == "found"
    assert exact <= found.t_f_s <= exact + 1e-3 * 0.45
    assert found.index_time_reduction == pytest.approx(1 - exact / 0.45, abs=1e-3)
    assert found.throughput_gain == pytest.approx(1.5 / (exact + 1.05) - 1, abs=1e-3)
    assert found.evaluations == 1 + len(found.probes)


def test_a_curve_worse_at_the_design_point_is_searched_upwards():
    def evaluate(curve, motion, t_r):
        k = 1.0 if curve.name == "modified-sine" else 1.21
        return Result(Status.OK, k / motion.t_f**2, k / motion.t_f**2, "m")

    found = find_speedup(
        evaluate, standard_curve("cycloidal"), standard_curve("modified-sine"), SpeedupSearch(MOTION, T_R, rel_tol=1e-3)
    )
    assert found.t_f_s == pytest.approx(0.45 * 1.1, abs=1e-3 * 0.45) and found.t_f_s >= 0.45 * 1.1
    assert found.throughput_gain < 0


def test_a_failed_reference_or_no_answer_is_said():
    def failing(curve, motion, t_r):
        return Result(Status.DIVERGED, math.nan, math.nan, "m", message="blew up")

    assert (
        find_speedup(
            failing, standard_curve("cycloidal"), standard_curve("modified-sine"), SpeedupSearch(MOTION, T_R)
        ).status
        == "failed"
    )

    def never(curve, motion, t_r):
        return Result(Status.OK, 1.0 if curve.name == "modified-sine" else 9.0, 1.0, "m")

    found = find_speedup(
        never, standard_curve("cycloidal"), standard_curve("modified-sine"), SpeedupSearch(MOTION, T_R)
    )
    assert found.status == "none" and found.t_f_s is None


def test_a_probe_that_says_nothing_of_the_sloshing_ends_the_search():
    """A failed or timed-out run is no evidence of sloshing: the search stops and says which run, where a
    too-violent run (diverged, liquid at the mouth) counts as not meeting the reference."""

    def falling(curve, motion, t_r, status_at_slow=Status.FAILED):
        if curve.name == "modified-sine":
            return Result(Status.OK, 1.0, 1.0, "m")
        if motion.t_f > 0.46:  # the first probe above the design point
            return Result(status_at_slow, math.nan, math.nan, "m", message="no monitors")
        return Result(Status.OK, 2.0, 2.0, "m")  # worse at the design point: searched upwards

    for status in (Status.FAILED, Status.TIMEOUT):
        found = find_speedup(
            lambda c, m, t, status=status: falling(c, m, t, status),
            standard_curve("cycloidal"),
            standard_curve("modified-sine"),
            SpeedupSearch(MOTION, T_R),
        )
        assert found.status == "failed" and f"{status}" in found.message and "t_f = 0.5 s" in found.message
        assert [p.status for p in found.probes] == ["ok", str(status)] and found.evaluations == 3
    found = find_speedup(
        lambda c, m, t: falling(c, m, t, Status.DIVERGED),
        standard_curve("cycloidal"),
        standard_curve("modified-sine"),
        SpeedupSearch(MOTION, T_R),
    )
    assert found.status == "none" and all(not p.meets for p in found.probes) and len(found.probes) > 2


def test_the_search_on_the_surrogate_agrees_with_a_brute_force_scan():
    """The answer is the lower end of the interval around the design t_f in which the curve meets the reference,
    read from a scan every 0.5 ms."""
    pend = PendulumParams()

    def evaluate(curve, motion, t_r):
        return SurrogateEvaluator(motion, pend, t_r).evaluate([curve], with_series=False)[0]

    curve, ref = standard_curve("cycloidal"), standard_curve("modified-sine")
    target = evaluate(ref, MOTION, T_R)
    found = find_speedup(evaluate, curve, ref, SpeedupSearch(MOTION, T_R, rel_tol=0.002))
    assert found.status == "found"
    grid = np.arange(0.45, 0.2, -0.0005)
    meets = []
    for t in grid:
        r = evaluate(curve, *shifted_motion(MOTION, T_R, t))
        meets.append(r.H1 <= target.H1 and r.H2 <= target.H2)
    meets = np.array(meets)
    if meets[0]:
        last = grid[np.argmin(meets)] if not meets.all() else grid[-1]  # first failing t below the design point
        scan = grid[np.argmin(meets) - 1] if not meets.all() else grid[-1]
        assert last - 0.0005 <= found.t_f_s <= scan + 0.002 * 0.45
    else:
        pytest.fail("the cycloidal should meet the modified sine at the design point on the surrogate")
