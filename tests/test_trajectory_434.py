"""4-3-4 planner (thesis §3.2.1, eq. 3.31–3.81): boundary and continuity conditions, system 3.77."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.polynomial import polynomial as npoly

from puma_upper.trajectory import Knots, SegmentTimeError, TrajectoryError, plan_434
from puma_upper.trajectory.four_three_four import right_hand_side, system_matrix
from trajectory_cases import TOL, random_knots, state


def test_every_boundary_and_continuity_condition_holds_for_random_knots_and_times() -> None:
    # The 14 conditions of §3.2.1 (initial q, v, a; lift-off q and q/v/a continuity; set-down
    # the same; final q, v, a), for 400 random moves of 1–6 joints and random positive times.
    rng = np.random.default_rng(434)
    for case in range(400):
        n = int(rng.integers(1, 7))
        knots = random_knots(rng, n)
        durations = rng.uniform(0.2, 3.0, size=3)
        start = float(rng.uniform(-2.0, 2.0))
        path = plan_434(knots, durations, start=start).path
        c = path.coefficients
        np.testing.assert_allclose(path.breaks, start + np.cumsum([0.0, *durations]), atol=TOL)
        t1, t2, tn = durations
        initial, final = state(c[0], 0.0), state(c[2], tn)
        checks = {
            "initial": (initial, [knots.initial, knots.initial_velocity,
                                  knots.initial_acceleration]),
            "final": (final, [knots.final, knots.final_velocity, knots.final_acceleration]),
            "lift-off (left)": (state(c[0], t1)[0], knots.lift_off),
            "lift-off (right)": (state(c[1], 0.0)[0], knots.lift_off),
            "set-down (left)": (state(c[1], t2)[0], knots.set_down),
            "set-down (right)": (state(c[2], 0.0)[0], knots.set_down),
            "continuity at lift-off": (state(c[0], t1), state(c[1], 0.0)),
            "continuity at set-down": (state(c[1], t2), state(c[2], 0.0)),
        }
        for name, (actual, expected) in checks.items():
            np.testing.assert_allclose(actual, np.asarray(expected), atol=TOL, rtol=0,
                                       err_msg=f"case {case}: {name}")
        # Degrees 4, 3, 4: no s^5 term anywhere, no s^4 term in the middle cubic.
        assert c.shape[1] == 5
        assert np.all(c[1, 4] == 0.0)


def test_a_cubic_motion_is_reproduced_exactly() -> None:
    # q(τ) = 0.3 + 0.5τ − 0.2τ² + 0.05τ³ fits every segment (degrees 4, 3, 4 ≥ 3), so taking the
    # knots and boundary rates from it, the unique solution of the 14 conditions is q itself.
    q = np.array([0.3, 0.5, -0.2, 0.05])
    times = np.array([0.0, 0.7, 2.2, 3.0])
    at = [npoly.polyval(times, npoly.polyder(q, m)) for m in range(3)]
    knots = Knots.of(*at[0][:, None], initial_velocity=[at[1][0]],
                     initial_acceleration=[at[2][0]], final_velocity=[at[1][-1]],
                     final_acceleration=[at[2][-1]])
    trajectory = plan_434(knots, np.diff(times))
    tau = np.linspace(0.0, 3.0, 61)
    positions, velocities, accelerations = trajectory.path.evaluate(tau)
    np.testing.assert_allclose(positions[:, 0], npoly.polyval(tau, q), atol=1e-12)
    np.testing.assert_allclose(velocities[:, 0], npoly.polyval(tau, npoly.polyder(q)), atol=1e-12)
    np.testing.assert_allclose(accelerations[:, 0], npoly.polyval(tau, npoly.polyder(q, 2)),
                               atol=1e-12)


def test_the_system_is_solved_for_any_positive_times_over_four_decades() -> None:
    # det C = 12 (3t2² + 2t2(t1 + tn) + t1 tn) / (t1² t2⁴ tn²) > 0 for positive times, so C x = y
    # has a unique solution; check the formula against numpy and the residual of the solve.
    rng = np.random.default_rng(377)
    for _ in range(300):
        t1, t2, tn = np.exp(rng.uniform(math.log(1e-2), math.log(1e2), size=3))
        c = system_matrix(t1, t2, tn)
        expected = 12.0 * (3 * t2**2 + 2 * t2 * (t1 + tn) + t1 * tn) / (t1**2 * t2**4 * tn**2)
        assert np.linalg.det(c) == pytest.approx(expected, rel=1e-8)
        knots = random_knots(rng, 3)
        y = right_hand_side(knots, t1, tn)
        x = np.linalg.solve(c, y)
        np.testing.assert_allclose(c @ x, y, atol=1e-9 * max(1.0, float(np.abs(y).max())))


def test_the_system_is_singular_for_some_non_positive_times() -> None:
    # With t1 = tn = 1 and t2 = −1: 3·1 + 2·(−1)·2 + 1 = 0, so det C = 0 — why such times are
    # refused rather than solved.
    assert np.linalg.matrix_rank(system_matrix(1.0, -1.0, 1.0)) < 7


@pytest.mark.parametrize("segment", [1, 2, 3])
@pytest.mark.parametrize("bad", [0.0, -0.5, math.nan, math.inf])
def test_non_positive_or_non_finite_segment_times_are_refused(segment: int, bad: float) -> None:
    durations = [1.0, 2.0, 1.0]
    durations[segment - 1] = bad
    knots = Knots.of([0.0], [0.1], [0.9], [1.0])
    with pytest.raises(SegmentTimeError,
                       match=rf"^Segment {segment} time is {bad} s; the 4-3-4 planner needs "
                             "positive finite segment times$"):
        plan_434(knots, durations)


def test_the_wrong_number_of_segment_times_is_refused() -> None:
    knots = Knots.of([0.0], [0.1], [0.9], [1.0])
    with pytest.raises(SegmentTimeError, match="needs 3 segment times, got 2"):
        plan_434(knots, [1.0, 2.0])


def test_segment_time_errors_are_value_errors() -> None:
    assert issubclass(SegmentTimeError, TrajectoryError)
    assert issubclass(SegmentTimeError, ValueError)
