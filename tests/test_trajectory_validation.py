"""Validation for the upper-level node: each bad case rejected with its sentence."""

from __future__ import annotations

import math

import pytest

from puma_upper.trajectory import (
    PUMA560_JOINT_RANGES,
    JointCountError,
    JointNameError,
    JointRangeError,
    KnotError,
    Knots,
    LimitError,
    NonFiniteError,
    TimeOrderError,
    TrajectoryError,
    errors,
    pick_and_place_knots,
    plan,
    sample,
    standard_move,
    validate_joint_names,
    validate_joint_ranges,
    validate_knots,
    validate_points,
    validate_table,
    validate_trajectory,
)

GOOD_TIMES = [0.0, 1.0, 2.0]
GOOD_POINTS = [[0.0, 0.0, 0.0], [0.1, -0.1, 0.1], [0.2, -0.2, 0.2]]


def test_good_points_pass_and_come_back_as_arrays() -> None:
    t, q = validate_points(GOOD_TIMES, GOOD_POINTS, n_joints=3)
    assert t.shape == (3,)
    assert q.shape == (3, 3)


def test_times_that_do_not_increase_are_named_like_joint_trajectory_controller() -> None:
    with pytest.raises(TimeOrderError,
                       match=r"^Time between points 3 and 4 is not strictly increasing, it is "
                             r"3\.000000 s and 3\.000000 s respectively$"):
        validate_points([0.0, 1.0, 2.0, 3.0, 3.0], [[0.0]] * 5, n_joints=1)


def test_a_negative_first_time_is_refused() -> None:
    with pytest.raises(TimeOrderError, match=r"^Time of point 0 is -0\.500000 s"):
        validate_points([-0.5, 1.0], [[0.0], [1.0]], n_joints=1)


def test_a_point_with_the_wrong_number_of_joints_is_refused() -> None:
    points = [[0.0, 0.0, 0.0], [0.1, -0.1], [0.2, -0.2, 0.2]]
    with pytest.raises(JointCountError,
                       match=r"^Point 1 has 2 positions, expected 3 \(one per joint\)$"):
        validate_points(GOOD_TIMES, points, n_joints=3)


def test_velocities_with_the_wrong_number_of_joints_are_refused() -> None:
    with pytest.raises(JointCountError, match=r"^Point 2 has 1 velocity values, expected 3"):
        validate_points(GOOD_TIMES, GOOD_POINTS, n_joints=3, velocities=[[], [], [0.0]])


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_positions_accelerations_and_times_are_refused(bad: float) -> None:
    points = [row[:] for row in GOOD_POINTS]
    points[1][2] = bad
    with pytest.raises(NonFiniteError,
                       match=rf"^Point 1 position of joint 3 is not finite \({bad}\)$"):
        validate_points(GOOD_TIMES, points, n_joints=3)
    accelerations = [[0.0, 0.0, 0.0], [0.0, bad, 0.0], []]
    with pytest.raises(NonFiniteError, match=r"^Point 1 acceleration of joint 2 is not finite"):
        validate_points(GOOD_TIMES, GOOD_POINTS, n_joints=3, accelerations=accelerations)
    with pytest.raises(NonFiniteError, match=rf"^Time of point 2 is not finite \({bad}\)$"):
        validate_points([0.0, 1.0, bad], GOOD_POINTS, n_joints=3)


def test_an_empty_trajectory_and_mismatched_lengths_are_refused() -> None:
    with pytest.raises(KnotError, match="Empty trajectory"):
        validate_points([], [], n_joints=3)
    with pytest.raises(KnotError, match="3 points have positions but 2 have times"):
        validate_points([0.0, 1.0], GOOD_POINTS, n_joints=3)


def test_a_point_outside_a_joint_range_is_named_with_the_range() -> None:
    # Joint 2's range is −225..45° = −3.926991..0.785398 rad (thesis Fig. 3.1); 1 rad is outside.
    with pytest.raises(JointRangeError,
                       match=r"^Point 1 puts joint 2 at 1\.000000 rad, outside its range "
                             r"\[-3\.926991, 0\.785398\] rad$"):
        validate_joint_ranges([[0.0, 0.0, 0.0], [0.0, 1.0, 0.0]], PUMA560_JOINT_RANGES)


def test_a_knot_outside_a_joint_range_is_named_by_its_role() -> None:
    # Joint 3's range is −45..225°, so −1 rad (−57.3°) at set-down is outside.
    knots = Knots.of([0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 0.0, 0.0])
    with pytest.raises(JointRangeError,
                       match=r"^The set-down knot puts joint 3 at -1\.000000 rad, outside its "
                             r"range \[-0\.785398, 3\.926991\] rad$"):
        validate_knots(knots, PUMA560_JOINT_RANGES)
    validate_knots(pick_and_place_knots([0.0, 0.0, 0.0], [1.0, -1.0, 1.0]), PUMA560_JOINT_RANGES)


def test_ranges_for_the_wrong_number_of_joints_are_refused() -> None:
    with pytest.raises(JointCountError, match=r"^3 joint ranges given, expected 2"):
        validate_joint_ranges([[0.0, 0.0]], PUMA560_JOINT_RANGES)


def test_a_trajectory_overshooting_its_range_between_knots_is_refused() -> None:
    # Knots all inside [−1, 1], but arriving at 0.95 rad moving down at 3 rad/s the last segment
    # must come from above 1 rad shortly before the end; the knots alone would pass.
    knots = Knots.of([0.0], [0.3], [0.6], [0.95], final_velocity=[-3.0])
    trajectory = plan("434", knots, (1.0, 1.0, 1.0))
    validate_knots(knots, [[-1.0, 1.0]])
    high = trajectory.path.extremes(0)[2][0]
    assert high > 1.0
    with pytest.raises(JointRangeError,
                       match=rf"^The 4-3-4 trajectory takes joint 1 to {high:.6f} rad at t = "):
        validate_trajectory(trajectory, joint_ranges=[[-1.0, 1.0]])


def test_exceeding_a_velocity_limit_is_named_with_the_peak_and_its_time() -> None:
    # The standard 5-cubic peaks at 15/34 = 0.441176 rad/s at t = 1 + 8/17 = 1.470588 s (see
    # test_trajectory_5cubic); a 0.4 rad/s limit on joint 1 is exceeded there.
    trajectory = standard_move("5cubic")
    with pytest.raises(LimitError,
                       match=r"^Joint 1 velocity reaches 0\.441176 rad/s at t = "
                             r"(1\.470588|2\.529412) s, above its limit 0\.400000 rad/s$"):
        validate_trajectory(trajectory, v_max=[0.4, 1.0, 1.0])
    validate_trajectory(trajectory, v_max=[15 / 34] * 3, a_max=[0.6] * 3)  # touching passes


def test_exceeding_an_acceleration_limit_is_named() -> None:
    # Peak |q̈| of the standard 5-cubic is 0.6 rad/s² (at lift-off and set-down).
    with pytest.raises(LimitError, match=r"^Joint 2 acceleration reaches 0\.600000 rad/s² at t = "):
        validate_trajectory(standard_move("5cubic"), a_max=[1.0, 0.5, 1.0])


def test_a_table_is_checked_on_its_samples() -> None:
    table = sample(standard_move("434"), 0.005)
    validate_table(table, joint_ranges=PUMA560_JOINT_RANGES, v_max=[1.0] * 3, a_max=[1.0] * 3)
    # 4-3-4 standard: peak q̇ = 0.466667 rad/s at t = 2 s (a sample); 0.4 rad/s is exceeded.
    with pytest.raises(LimitError, match=r"^Joint 3 velocity reaches 0\.466667 rad/s at "
                                         r"t = 2\.000000 s, above its limit 0\.400000 rad/s$"):
        validate_table(table, v_max=[1.0, 1.0, 0.4])
    with pytest.raises(JointRangeError, match=r"^The setpoint at t = .* puts joint 2 at"):
        validate_table(table, joint_ranges=[[-3.0, 3.0], [-0.5, 0.5], [-3.0, 3.0]])


def test_joint_names_must_be_the_controller_s() -> None:
    expected = ["joint_1", "joint_2", "joint_3"]
    validate_joint_names(["joint_3", "joint_1", "joint_2"], expected)
    with pytest.raises(JointNameError,
                       match=r"^Incoming joint elbow doesn't match the controller's joints$"):
        validate_joint_names(["joint_1", "elbow", "joint_3"], expected)
    with pytest.raises(JointNameError, match=r"^Incoming joint joint_1 appears more than once$"):
        validate_joint_names(["joint_1", "joint_1", "joint_3"], expected)
    with pytest.raises(JointNameError, match=r"has no values for joint joint_2$"):
        validate_joint_names(["joint_1", "joint_3"], expected)


def test_knots_refuse_wrong_joint_counts_and_non_finite_values_on_construction() -> None:
    with pytest.raises(JointCountError, match=r"^The set-down knot has 2 values, expected 3"):
        Knots.of([0.0] * 3, [0.0] * 3, [0.0] * 2, [0.0] * 3)
    with pytest.raises(NonFiniteError, match=r"^The final velocity of joint 2 is not finite"):
        Knots.of([0.0] * 3, [0.0] * 3, [0.0] * 3, [0.0] * 3, final_velocity=[0.0, math.inf, 0.0])


def test_every_error_is_a_trajectory_error_and_a_value_error() -> None:
    classes = [getattr(errors, name) for name in dir(errors) if name.endswith("Error")]
    assert len(classes) >= 12
    for cls in classes:
        assert issubclass(cls, TrajectoryError)
        assert issubclass(cls, ValueError)
