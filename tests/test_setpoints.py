"""SetpointTable and sampling: vectorised samples equal the polynomials; hold; validation."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.polynomial import polynomial as npoly

from puma_upper.trajectory import (
    METHODS,
    KnotError,
    Knots,
    NonFiniteError,
    PiecewisePolynomial,
    SamplingError,
    SetpointTable,
    pick_and_place_durations,
    pick_and_place_knots,
    plan,
    sample,
)


@pytest.mark.parametrize("method", METHODS)
def test_samples_equal_the_analytic_polynomials(method: str) -> None:
    # Each row is compared with its own segment's polynomial evaluated by numpy.polynomial at
    # s = t − τ_j (segment found by a plain comparison, not by the sampler's search).
    rng = np.random.default_rng(11)
    for _ in range(40):
        n = int(rng.integers(1, 7))
        q0, q1, q2, qf = rng.normal(size=(4, n))
        knots = Knots.of(q0, q1, q2, qf, initial_velocity=rng.normal(size=n),
                         final_acceleration=rng.normal(size=n))
        trajectory = plan(method, knots, rng.uniform(0.2, 2.0, size=3), start=0.3)
        table = sample(trajectory, float(rng.uniform(0.001, 0.05)))
        path = trajectory.path
        for k in range(0, len(table), 7):
            t = table.t[k]
            j = min(int(np.sum(path.breaks[1:-1] <= t)), path.n_segments - 1)
            c = path.coefficients[j]
            s = t - path.breaks[j]
            for values, m in ((table.q, 0), (table.qd, 1), (table.qdd, 2)):
                np.testing.assert_allclose(values[k], npoly.polyval(s, npoly.polyder(c, m)),
                                           atol=1e-12, rtol=1e-12)


def test_the_table_is_continuous_across_every_knot() -> None:
    # Evaluated 0.1 µs either side of each interior knot, position, velocity and acceleration
    # differ by at most jerk · 0.2 µs (≲ 1e-6 here, jerk < 5 rad/s³); a jump would show.
    trajectory = plan("5cubic", pick_and_place_knots([0.0, 0.0], [1.0, -2.0]), (1.0, 2.0, 1.0))
    for knot in trajectory.knot_times[1:-1]:
        q, qd, qdd = trajectory.path.evaluate(np.array([knot - 1e-7, knot + 1e-7]))
        for values in (q, qd, qdd):
            np.testing.assert_allclose(values[0], values[1], atol=1e-5)


def test_samples_are_at_k_times_h_including_both_ends() -> None:
    # 4 s at 5 ms: t_k = 0.005·k for k = 0..800, so 801 rows and t[-1] = 4.0.
    trajectory = plan("434", pick_and_place_knots([0.0], [1.0]), pick_and_place_durations(4.0))
    table = sample(trajectory, 0.005)
    assert len(table) == 801
    np.testing.assert_array_equal(table.t, 0.005 * np.arange(801))
    np.testing.assert_allclose(table.q[-1], [1.0], atol=1e-12)


def test_past_the_last_knot_the_final_position_is_held_at_rest() -> None:
    # 4 s move then a 6 s run: rows 801..1200 hold q = 1 with q̇ = q̈ = 0.
    trajectory = plan("5cubic", pick_and_place_knots([0.0], [1.0]), pick_and_place_durations(4.0))
    table = sample(trajectory, 0.005, until=6.0)
    assert len(table) == 1201
    np.testing.assert_allclose(table.q[800:], 1.0, atol=1e-12)
    assert np.all(table.qd[801:] == 0.0)
    assert np.all(table.qdd[801:] == 0.0)
    np.testing.assert_allclose(table.qd[800], 0.0, atol=1e-12)  # the move itself ends at rest


def test_a_hold_after_a_moving_end_is_refused() -> None:
    knots = Knots.of([0.0], [0.1], [0.9], [1.0], final_velocity=[0.5])
    trajectory = plan("353", knots, (1.0, 2.0, 1.0))
    with pytest.raises(SamplingError, match=r"Cannot hold the final position after t = 4.000000"):
        sample(trajectory, 0.005, until=5.0)
    assert len(sample(trajectory, 0.005)) == 801  # without a hold it samples fine


def test_until_before_the_end_truncates_and_before_the_start_is_refused() -> None:
    trajectory = plan("434", pick_and_place_knots([0.0], [1.0]), (1.0, 2.0, 1.0))
    assert sample(trajectory, 0.01, until=2.0).t[-1] == pytest.approx(2.0)
    with pytest.raises(SamplingError, match=r"Cannot sample until t = -1\.0 s"):
        sample(trajectory, 0.01, until=-1.0)


@pytest.mark.parametrize("h", [0.0, -0.005, math.nan, math.inf])
def test_a_bad_step_is_refused(h: float) -> None:
    trajectory = plan("434", pick_and_place_knots([0.0], [1.0]), (1.0, 2.0, 1.0))
    with pytest.raises(SamplingError, match=f"The sampling step h is {h} s; it must be positive"):
        sample(trajectory, h)


def test_evaluation_outside_the_trajectory_is_refused() -> None:
    path = PiecewisePolynomial.constant(0.0, 1.0, [0.5])
    with pytest.raises(SamplingError, match="fall outside the trajectory's"):
        path.evaluate(np.array([0.5, 1.5]))


def test_evaluation_at_unsorted_times_matches_sorted() -> None:
    path = plan("5cubic", pick_and_place_knots([0.0, 1.0], [1.0, 0.0]), (1.0, 2.0, 1.0)).path
    t = np.random.default_rng(3).uniform(0.0, 4.0, size=50)
    unsorted = path.evaluate(t)
    order = np.argsort(t)
    for values, reference in zip(unsorted, path.evaluate(t[order]), strict=True):
        np.testing.assert_array_equal(values[order], reference)


def test_the_table_is_read_only_and_does_not_alias_its_inputs() -> None:
    t = np.arange(5, dtype=np.float64) * 0.01
    q = np.zeros((5, 2))
    table = SetpointTable(t, q, q, q, 0.01)
    q[0, 0] = 9.0
    assert table.q[0, 0] == 0.0
    with pytest.raises(ValueError, match="read-only"):
        table.qd[0, 0] = 1.0
    assert table.n_joints == 2


def test_the_table_refuses_mismatched_shapes_uneven_times_and_non_finite_values() -> None:
    t = np.arange(4, dtype=np.float64) * 0.01
    good = np.zeros((4, 3))
    with pytest.raises(KnotError, match=r"qd must have shape \(4, 3\) like q, got \(4, 2\)"):
        SetpointTable(t, good, np.zeros((4, 2)), good, 0.01)
    with pytest.raises(KnotError, match=r"q must have shape \(K, n\) with K = 4"):
        SetpointTable(t, np.zeros((3, 3)), good, good, 0.01)
    with pytest.raises(SamplingError, match=r"Sample 2 is at t = 0.025000000 s"):
        SetpointTable(np.array([0.0, 0.01, 0.025, 0.03]), good, good, good, 0.01)
    bad = good.copy()
    bad[2, 1] = math.nan
    with pytest.raises(NonFiniteError, match=r"qdd at t = 0.020000 s is not finite"):
        SetpointTable(t, good, good, bad, 0.01)
    with pytest.raises(SamplingError, match=r"The sampling step h is 0\.0 s"):
        SetpointTable(t, good, good, good, 0.0)


@pytest.mark.parametrize("method", METHODS)
def test_exact_extremes_bracket_a_dense_sampling(method: str) -> None:
    # The analytic max/min of q, q̇, q̈ can't be beaten by any sample. A ~15 µs grid that also
    # holds the knots (where q̈ has corners) gets within ½·max|next derivative|·(8 µs)² ≲ 1e-6
    # of an interior extremum (derivatives here are < 1e4).
    rng = np.random.default_rng(17)
    for _ in range(10):
        knots = Knots.of(*rng.normal(size=(4, 3)), initial_velocity=rng.normal(size=3))
        path = plan(method, knots, rng.uniform(0.3, 2.0, size=3)).path
        grid = np.union1d(np.linspace(path.start, path.end, 200_001), path.breaks)
        dense = path.evaluate(grid)
        for order, values in enumerate(dense):
            low, t_low, high, t_high = path.extremes(order)
            assert np.all(values.min(axis=0) >= low - 1e-12)
            assert np.all(values.max(axis=0) <= high + 1e-12)
            np.testing.assert_allclose(values.min(axis=0), low, atol=1e-6)
            np.testing.assert_allclose(values.max(axis=0), high, atol=1e-6)
            for when, value in ((t_low, low), (t_high, high)):
                at = [path.evaluate(np.array([t]))[order][0, i] for i, t in enumerate(when)]
                np.testing.assert_allclose(at, value, atol=1e-12)  # the times are right too


def test_a_rounding_size_top_coefficient_does_not_hide_an_extremum() -> None:
    # q(s) = −0.3 s + 0.5 s² + 1e-17 s³ on [0, 1] s: q̇ = 0 at s ≈ 0.3, where q = −0.045. A naive
    # root finder on (−0.3, 1, 3e-17) returns 0 and 1e17 and would miss the minimum.
    path = PiecewisePolynomial(np.array([0.0, 1.0]), np.array([[[0.0], [-0.3], [0.5], [1e-17]]]))
    low, t_low, _, _ = path.extremes(0)
    assert low[0] == pytest.approx(-0.045, abs=1e-12)
    assert t_low[0] == pytest.approx(0.3, abs=1e-9)
