"""Segment times from velocity/acceleration limits (Paul's time considerations, thesis §3.2)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from puma_upper.trajectory import (
    METHODS,
    JointCountError,
    Knots,
    NonFiniteError,
    TimingError,
    durations_for_limits,
    pick_and_place_knots,
    plan,
)


@pytest.mark.parametrize("method", METHODS)
def test_the_slowest_joint_reaches_a_limit_and_no_joint_exceeds_one(method: str) -> None:
    # Random rest-to-rest moves and limits: with the derived times the largest of
    # |q̇|/v_max and |q̈|/a_max over all joints is exactly 1.
    rng = np.random.default_rng(7)
    for _ in range(60):
        n = int(rng.integers(1, 7))
        knots = Knots.of(*rng.normal(size=(4, n)))
        v_max = rng.uniform(0.2, 3.0, size=n)
        a_max = rng.uniform(0.2, 3.0, size=n)
        durations = durations_for_limits(method, knots, v_max, a_max)
        np.testing.assert_allclose(np.array(durations) / durations[0], [1.0, 2.0, 1.0])
        path = plan(method, knots, durations).path
        v_ratio = path.peak_abs(1)[0] / v_max
        a_ratio = path.peak_abs(2)[0] / a_max
        assert max(v_ratio.max(), a_ratio.max()) == pytest.approx(1.0, rel=1e-9)


@pytest.mark.parametrize("method", METHODS)
def test_the_joint_with_the_longest_move_for_its_limits_sets_the_time(method: str) -> None:
    # Joint 2 moves 3 rad, joint 1 only 1 rad, same limits: joint 2 needs the longer time (3× if
    # velocity-bound, √3× if acceleration-bound), so the pair must get exactly the times that
    # joint 2 planned alone gets.
    both = pick_and_place_knots([0.0, 0.0], [1.0, 3.0])
    alone = pick_and_place_knots([0.0], [3.0])
    v_max, a_max = [0.5, 0.5], [0.8, 0.8]
    np.testing.assert_allclose(
        durations_for_limits(method, both, v_max, a_max),
        durations_for_limits(method, alone, v_max[:1], a_max[:1]),
        rtol=1e-12,
    )


def test_the_standard_move_s_own_peaks_as_limits_give_back_its_four_seconds() -> None:
    # The standard 5-cubic (1, 2, 1 s) peaks at 15/34 rad/s and 0.6 rad/s² (test_trajectory_5cubic).
    # Velocity scales as 1/λ and acceleration as 1/λ², so each limit alone recovers λ = 4.
    knots = pick_and_place_knots([0.0, 0.0, 0.0], [1.0, -1.0, 1.0])
    big = [1e6] * 3
    np.testing.assert_allclose(durations_for_limits("5cubic", knots, [15 / 34] * 3, big),
                               [1.0, 2.0, 1.0], rtol=1e-9)
    np.testing.assert_allclose(durations_for_limits("5cubic", knots, big, [0.6] * 3),
                               [1.0, 2.0, 1.0], rtol=1e-9)


def test_other_proportions_are_kept() -> None:
    knots = pick_and_place_knots([0.0], [1.0])
    durations = durations_for_limits("434", knots, [1.0], [1.0], proportions=(1.0, 3.0, 1.0))
    assert durations[1] == pytest.approx(3.0 * durations[0])
    assert durations[2] == pytest.approx(durations[0])


def test_a_move_that_does_not_start_at_rest_is_refused() -> None:
    knots = Knots.of([0.0], [0.1], [0.9], [1.0], initial_velocity=[0.2])
    with pytest.raises(TimingError, match="only for a move that starts and ends at rest"):
        durations_for_limits("5cubic", knots, [1.0], [1.0])


def test_a_move_where_no_joint_moves_is_refused() -> None:
    knots = Knots.of([0.5, 0.5], [0.5, 0.5], [0.5, 0.5], [0.5, 0.5])
    with pytest.raises(TimingError, match="No joint moves"):
        durations_for_limits("353", knots, [1.0, 1.0], [1.0, 1.0])


def test_bad_limits_are_refused_with_the_joint_named() -> None:
    knots = pick_and_place_knots([0.0, 0.0], [1.0, 1.0])
    with pytest.raises(JointCountError, match=r"^The velocity limit has 3 values, expected 2"):
        durations_for_limits("434", knots, [1.0, 1.0, 1.0], [1.0, 1.0])
    with pytest.raises(TimingError,
                       match=r"^The acceleration limit of joint 2 is -1.0 rad/s²; it must be > 0$"):
        durations_for_limits("434", knots, [1.0, 1.0], [1.0, -1.0])
    with pytest.raises(NonFiniteError, match=r"^The velocity limit of joint 1 is not finite"):
        durations_for_limits("434", knots, [math.nan, 1.0], [1.0, 1.0])
