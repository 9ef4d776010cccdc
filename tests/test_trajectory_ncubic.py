"""(N+1)-cubic spline through N points (Lin, Chang & Luh 1983): conditions, extra knots, N = 4."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.polynomial import polynomial as npoly

from puma_upper.trajectory import (
    JointCountError,
    KnotError,
    Knots,
    NonFiniteError,
    PiecewisePolynomial,
    TimeOrderError,
    TrajectoryError,
    Waypoints,
    plan_5cubic,
    plan_ncubic,
)
from puma_upper.trajectory.cubic_spline import default_extra_knots
from puma_upper.trajectory.five_cubic import five_segment_times
from puma_upper.trajectory.polynomials import cubic_approach, cubic_departure, end_state
from trajectory_cases import TOL, FloatArray, random_knots, state


def random_points(rng: np.random.Generator, n_points: int, n_joints: int) -> Waypoints:
    times = float(rng.uniform(-2.0, 2.0)) + np.cumsum([0.0, *rng.uniform(0.2, 3.0, n_points - 1)])
    v0, a0, vf, af = rng.normal(size=(4, n_joints))
    return Waypoints.of(times, rng.normal(size=(n_points, n_joints)), initial_velocity=v0,
                        initial_acceleration=a0, final_velocity=vf, final_acceleration=af)


def closed_form_5cubic(knots: Knots, durations: FloatArray, start: float) -> PiecewisePolynomial:
    """The 5-cubic of thesis eq. 3.85–3.97 in closed form (k_2, k_3 with their divisors 3, 6):
    an independent reference for the spline solve."""
    t1, t2, t3, t4, tn = five_segment_times(durations)
    first = cubic_departure(knots.initial, knots.lift_off, knots.initial_velocity,
                            knots.initial_acceleration, t1)
    last = cubic_approach(knots.set_down, knots.final, knots.final_velocity,
                          knots.final_acceleration, tn)
    theta1, v1, a1 = end_state(first, t1)
    theta4, v4, a4 = knots.set_down, last[1] / tn, 2.0 * last[2] / tn**2
    u = t2 + t3 + t4
    k1 = theta4 - theta1 - v1 * u - 0.5 * a1 * u**2
    k2 = (v4 - v1 - a1 * u - 0.5 * (a4 - a1) * u) / 3.0
    k3 = (a4 - a1) / 6.0
    c = 3.0 * u**2 - 3.0 * u * t2 + t2**2
    d = 3.0 * t4**2 + 3.0 * t3 * t4 + t3**2
    denominator = u * (u - t2) * (u - t4)
    x = (
        k1 * (u - t2) + k2 * (t4**2 - d) - k3 * ((u - t4) * d + t4**2 * (t4 - t2)),
        -k1 * (u + t3) + k2 * (c - t4**2) + k3 * ((u - t4) * c + t4**2 * (u - t2)),
        k1 * (u - t4) + k2 * (d - c) + k3 * ((t4 - t2) * c - d * (u - t2)),
    )
    segments, current = [first], (theta1, v1, a1)
    for length, xj in zip((t2, t3, t4), x, strict=True):
        q, v, a = current
        segment = np.stack([q, v * length, 0.5 * a * length**2, length**2 * xj / denominator])
        segments.append(segment)
        current = end_state(segment, length)
    segments.append(last)
    return PiecewisePolynomial.from_normalised(start, (t1, t2, t3, t4, tn), segments)


# --- N = 4: the thesis's 5-cubic --------------------------------------------------------------


def test_four_points_with_the_thesis_extra_knots_are_the_closed_form_5cubic() -> None:
    # 300 random moves (1..6 joints, any boundary rates, 3 or 5 segment times): the spline with
    # the extra knots at the 5-cubic's places and plan_5cubic both equal eq. 3.91–3.97's
    # closed form, coefficients to 1e-12 of their size and the sampled table to 1e-11 rad.
    rng = np.random.default_rng(11)
    for case in range(300):
        n = int(rng.integers(1, 7))
        knots = random_knots(rng, n)
        durations = rng.uniform(0.2, 3.0, size=5 if case % 2 else 3)
        start = float(rng.uniform(-2.0, 2.0))
        reference = closed_form_5cubic(knots, durations, start)
        breaks = reference.breaks
        points = Waypoints(breaks[[0, 1, 4, 5]], knots.positions, knots.initial_velocity,
                           knots.initial_acceleration, knots.final_velocity,
                           knots.final_acceleration)
        spline = plan_ncubic(points, extra_knots=(breaks[2], breaks[3])).path
        five = plan_5cubic(knots, durations, start=start).path
        scale = max(1.0, float(np.abs(reference.coefficients).max()))
        for path in (spline, five):
            np.testing.assert_array_equal(path.breaks, breaks)
            np.testing.assert_allclose(path.coefficients, reference.coefficients, rtol=0,
                                       atol=1e-12 * scale, err_msg=f"case {case}")
            tau = np.linspace(breaks[0], breaks[-1], 400)
            np.testing.assert_allclose(path.evaluate(tau)[0], reference.evaluate(tau)[0],
                                       rtol=0, atol=1e-11, err_msg=f"case {case}")


def test_the_5cubic_end_segments_are_the_thesis_cubics() -> None:
    # eq. 3.86 / 3.87: the first and last segments follow from the end conditions alone
    knots = random_knots(np.random.default_rng(3), 3)
    path = plan_5cubic(knots, (0.7, 1.9, 1.2)).path
    first = PiecewisePolynomial.from_normalised(0.0, [0.7], [cubic_departure(
        knots.initial, knots.lift_off, knots.initial_velocity, knots.initial_acceleration, 0.7)])
    last = PiecewisePolynomial.from_normalised(0.0, [1.2], [cubic_approach(
        knots.set_down, knots.final, knots.final_velocity, knots.final_acceleration, 1.2)])
    np.testing.assert_allclose(path.coefficients[0], first.coefficients[0], atol=1e-12)
    np.testing.assert_allclose(path.coefficients[-1], last.coefficients[0], atol=1e-12)


# --- every N: conditions ------------------------------------------------------------------


@pytest.mark.parametrize("n_points", [2, 3, 4, 5, 10, 25])
def test_every_point_boundary_rate_and_continuity_condition_holds(n_points: int) -> None:
    # 4(N + 1) conditions for N + 1 cubics: each point's position at its time (N); q, q̇, q̈
    # continuity at the N interior knots, the two extra ones included (3N); v, a at both ends (4).
    rng = np.random.default_rng(n_points)
    for case in range(40):
        points = random_points(rng, n_points, int(rng.integers(1, 5)))
        trajectory = plan_ncubic(points)
        path = trajectory.path
        c, lengths = path.coefficients, path.durations
        assert c.shape[:2] == (n_points + 1, 4)  # N + 1 cubics
        given = [j for j, name in enumerate(trajectory.knot_names) if name.startswith("point")]
        np.testing.assert_array_equal(path.breaks[given], points.times)
        q_at_points, _, _ = path.evaluate(points.times)
        np.testing.assert_allclose(q_at_points, points.positions, rtol=0, atol=TOL,
                                   err_msg=f"case {case}: positions")
        np.testing.assert_allclose(
            state(c[0], 0.0)[1:], [points.initial_velocity, points.initial_acceleration],
            rtol=0, atol=TOL, err_msg=f"case {case}: initial rates")
        np.testing.assert_allclose(
            state(c[-1], lengths[-1])[1:], [points.final_velocity, points.final_acceleration],
            rtol=0, atol=TOL, err_msg=f"case {case}: final rates")
        for j in range(n_points):
            np.testing.assert_allclose(state(c[j], lengths[j]), state(c[j + 1], 0.0), rtol=0,
                                       atol=TOL, err_msg=f"case {case}: continuity at knot {j + 1}")


def test_a_cubic_motion_is_reproduced_exactly() -> None:
    # One cubic q(τ) meets every condition when the points and end rates come from it, wherever
    # the extra knots fall: the solution is unique, so the spline is that cubic.
    q = np.array([0.2, -0.3, 0.25, -0.04])
    times = np.array([0.0, 0.4, 1.1, 1.5, 2.6, 3.3, 4.0])
    at = [npoly.polyval(times, npoly.polyder(q, m)) for m in range(3)]
    points = Waypoints.of(times, at[0][:, None], initial_velocity=[at[1][0]],
                          initial_acceleration=[at[2][0]], final_velocity=[at[1][-1]],
                          final_acceleration=[at[2][-1]])
    tau = np.linspace(0.0, 4.0, 81)
    for extra in (None, (1.2, 1.3), (0.1, 3.9)):
        positions, velocities, _ = plan_ncubic(points, extra_knots=extra).path.evaluate(tau)
        np.testing.assert_allclose(positions[:, 0], npoly.polyval(tau, q), atol=1e-12)
        np.testing.assert_allclose(velocities[:, 0], npoly.polyval(tau, npoly.polyder(q)),
                                   atol=1e-12)


def test_many_points_are_solved_in_one_banded_system() -> None:
    # 5000 points (a dense system would be 5002² entries): every point met
    times = 0.01 * np.arange(5000)
    positions = np.sin(np.outer(times, [1.0, 0.5, 2.0]))
    path = plan_ncubic(Waypoints.of(times, positions)).path
    np.testing.assert_allclose(path.evaluate(times)[0], positions, rtol=0, atol=1e-12)


# --- extra knots, names, labels ---------------------------------------------------------------


def test_default_extra_knots_are_the_midpoints_of_the_first_and_last_intervals() -> None:
    assert default_extra_knots(np.array([0.0, 1.0, 3.0, 4.0, 6.0])) == (0.5, 5.0)
    assert default_extra_knots(np.array([0.0, 3.0])) == (1.0, 2.0)  # one interval: its thirds
    trajectory = plan_ncubic(Waypoints.of([0.0, 1.0, 2.0], [[0.0], [1.0], [0.0]]))
    assert trajectory.method == "ncubic"
    assert trajectory.label == "4-cubic"
    assert trajectory.knot_names == ("point 0", "extra-1", "point 1", "extra-2", "point 2")
    np.testing.assert_array_equal(trajectory.knot_times, [0.0, 0.5, 1.0, 1.5, 2.0])


def test_symmetric_rest_to_rest_points_give_a_symmetric_spline() -> None:
    # 0 → 1 → 0 rad at 0, 1, 2 s from rest to rest: q(τ) = q(2 − τ), so q̇(1 s) = 0 and the
    # peak 1 rad is reached exactly at the middle point.
    path = plan_ncubic(Waypoints.of([0.0, 1.0, 2.0], [[0.0], [1.0], [0.0]])).path
    tau = np.linspace(0.0, 2.0, 41)
    q, _, _ = path.evaluate(tau)
    np.testing.assert_allclose(q[:, 0], q[::-1, 0], atol=1e-12)
    high, when = path.extremes(0)[2:]
    assert high[0] == pytest.approx(1.0, abs=1e-12)
    assert when[0] == pytest.approx(1.0, abs=1e-9)


# --- refusals ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("times", "positions", "error", "sentence"),
    [
        pytest.param([0.0], [[0.0]], KnotError,
                     r"^A move through points needs at least 2 points, got times of shape "
                     r"\(1,\)$", id="one-point"),
        pytest.param([0.0, 1.0, 1.0], [[0.0], [1.0], [2.0]], TimeOrderError,
                     r"^Time between points 1 and 2 is not strictly increasing, it is "
                     r"1\.000000 s and 1\.000000 s respectively$", id="equal-times"),
        pytest.param([0.0, 2.0, 1.0], [[0.0], [1.0], [2.0]], TimeOrderError,
                     r"^Time between points 1 and 2 is not strictly increasing", id="backwards"),
        pytest.param([0.0, math.nan, 2.0], [[0.0], [1.0], [2.0]], NonFiniteError,
                     r"^Time of point 1 is not finite \(nan\)$", id="nan-time"),
        pytest.param([0.0, 1.0, 2.0], [[0.0, 0.0], [1.0, math.inf], [2.0, 0.0]], NonFiniteError,
                     r"^Point 1 position of joint 2 is not finite \(inf\)$", id="inf-position"),
        pytest.param([0.0, 1.0, 2.0], [[0.0], [1.0]], JointCountError,
                     r"^The positions must have shape \(3, n\)", id="rows-missing"),
    ],
)
def test_bad_points_are_refused_with_their_sentence(
    times: list[float], positions: list[list[float]], error: type[TrajectoryError], sentence: str
) -> None:
    with pytest.raises(error, match=sentence):
        plan_ncubic(Waypoints.of(times, positions))


def test_bad_boundary_rates_are_refused() -> None:
    with pytest.raises(JointCountError, match=r"^The final velocity has 1 values, expected 2 "):
        Waypoints.of([0.0, 1.0], [[0.0, 0.0], [1.0, 1.0]], final_velocity=[0.0])
    with pytest.raises(NonFiniteError, match=r"^The initial acceleration of joint 2 is not "
                       r"finite \(nan\)$"):
        Waypoints.of([0.0, 1.0], [[0.0, 0.0], [1.0, 1.0]], initial_acceleration=[0.0, math.nan])


@pytest.mark.parametrize(
    ("extra", "sentence"),
    [
        ((0.0, 1.5), r"^Extra knot 1 at t = 0\.000000 s must lie strictly inside the move "
                     r"\(0\.000000\.\.2\.000000 s\) and off its points' times$"),
        ((0.5, 1.0), r"^Extra knot 2 at t = 1\.000000 s must lie strictly inside"),
        ((0.5, math.nan), r"^Extra knot 2 at t = nan s must lie strictly inside"),
        ((0.5, 0.5), r"^The two extra knots coincide at t = 0\.500000 s$"),
        ((0.5,), r"^The \(N\+1\)-cubic spline has 2 extra knots, got 1$"),
    ],
)
def test_bad_extra_knots_are_refused(extra: tuple[float, ...], sentence: str) -> None:
    points = Waypoints.of([0.0, 1.0, 2.0], [[0.0], [1.0], [0.0]])
    with pytest.raises(KnotError, match=sentence):
        plan_ncubic(points, extra_knots=extra)
