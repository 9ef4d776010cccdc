"""Goals → setpoint tables (puma_upper.goals): the library behind the upper node, no ROS node."""

from __future__ import annotations

import importlib
import math
from typing import Any

import numpy as np
import numpy.typing as npt
import pytest

from puma_msgs_py.codecs.messages import TrajectoryArrays, trajectory_from_msg, trajectory_to_msg
from puma_upper.goals import (
    GoalOptions,
    PoseGoal,
    joint_goal_knots,
    joint_goal_move,
    joint_goal_points,
    plan_table,
    pose_from_quaternion,
    pose_goal_from_msg,
    pose_goal_knots,
    pose_goal_move,
    pose_goal_to_msg,
    quaternion_of,
    scenario_move,
    start_time_ns,
)
from puma_upper.kinematics import (
    ConfigurationError,
    UnreachableError,
    forward,
    pick_place_knots,
    pose_xyz_rpy,
)
from puma_upper.kinematics import JointRangeError as PoseRangeError
from puma_upper.trajectory import (
    PUMA560_JOINT_RANGES,
    JointCountError,
    JointNameError,
    JointRangeError,
    KnotError,
    Knots,
    LimitError,
    NonFiniteError,
    SamplingError,
    TimeOrderError,
    TimingError,
    TrajectoryError,
    Waypoints,
    durations_for_limits,
    pick_and_place_durations,
    plan,
    plan_ncubic,
    sample,
    scenario,
)

NAMES = ("joint1", "joint2", "joint3")
Q0, Q1, Q2, QF = (0.0, 0.0, 0.0), (0.1, -0.1, 0.1), (0.9, -0.9, 0.9), (1.0, -1.0, 1.0)
NS = 1_000_000_000


def arrays(
    t: list[float],
    q: list[Any],
    *,
    names: tuple[str, ...] = NAMES,
    qd: list[Any] | None = None,
    qdd: list[Any] | None = None,
    start_ns: int = 0,
) -> TrajectoryArrays:
    """A decoded joint goal built by hand (no codec checks: the library must check)."""

    def rows(values: list[Any] | None) -> npt.NDArray[np.float64] | None:
        return None if values is None else np.array(values, dtype=np.float64)

    q_rows = rows(q)
    assert q_rows is not None
    return TrajectoryArrays(
        start_ns, names, np.rint(np.array(t) * NS).astype(np.int64), q_rows, rows(qd), rows(qdd)
    )


def four_knots(**kwargs: Any) -> TrajectoryArrays:
    return arrays([0.0, 1.0, 3.0, 4.0], [Q0, Q1, Q2, QF], **kwargs)


def path_times(count: int) -> list[float]:
    """0 s, then steps of 0.8, 0.9, 1.0, 0.8 … s (each the double nearest its decimal, as the
    goal's whole nanoseconds decode)."""
    tenths = np.cumsum([0, *(8 + p % 3 for p in range(count - 1))])
    return [int(v) / 10 for v in tenths]


def path_positions(count: int) -> list[list[float]]:
    """A wavy path well inside the joint ranges, rad."""
    return [[0.6 * math.sin(0.9 * p), -0.5 + 0.4 * math.cos(0.7 * p), 0.1 * p]
            for p in range(count)]


def path_goal(count: int, **kwargs: Any) -> TrajectoryArrays:
    return arrays(path_times(count), path_positions(count), **kwargs)


def down_pose(x: float, y: float, z: float, yaw: float = 0.0) -> npt.NDArray[np.float64]:
    """A hand pointing straight down (approach a = -z0), turned by yaw about z0."""
    return pose_xyz_rpy([x, y, z], [math.pi, 0.0, yaw])


T_PICK = down_pose(0.5, 0.2, 0.1, yaw=0.3)
T_PLACE = down_pose(0.2, 0.55, 0.05, yaw=-0.4)


def pose_goal(**kwargs: Any) -> PoseGoal:
    fields: dict[str, Any] = {
        "initial": T_PICK, "final": T_PLACE, "departure": 0.05, "approach": 0.08,
        "duration": 3.0,
    }
    fields.update(kwargs)
    return PoseGoal(**fields)


# --- valid joint goals: exactly the library's table ----------------------------------------


def test_two_point_goal_is_the_standard_scenario() -> None:
    # 2 knots, final at 4 s: lift-off/set-down at 10 %/90 % reached at 1 s/3 s, hold 2 s — the
    # standard scenario's own definition, through the same plan + sample calls, so bit-equal.
    goal = arrays([0.0, 4.0], [Q0, QF])
    move = joint_goal_move(goal, GoalOptions(), now_ns=0)
    expected = scenario("standard").setpoints()
    for name in ("t", "q", "qd", "qdd"):
        np.testing.assert_array_equal(getattr(move.table, name), getattr(expected, name))
    assert move.start_ns == 0
    assert move.end_ns == 6 * NS  # 4 s move + 2 s hold
    assert move.source == "joint goal"


@pytest.mark.parametrize("method", ["434", "353", "5cubic"])
def test_four_point_goal_equals_plan_then_sample(method: str) -> None:
    options = GoalOptions(method=method, hold_time=1.5)
    move = joint_goal_move(four_knots(), options, now_ns=0)
    # segment times = differences of the knot times: (1 - 0, 3 - 1, 4 - 3) s
    trajectory = plan(method, Knots.of(Q0, Q1, Q2, QF), (1.0, 2.0, 1.0))
    table = sample(trajectory, 0.005, until=4.0 + 1.5)
    assert len(move.table) == len(table) == 1101  # 5.5 s / 5 ms + 1
    for name in ("t", "q", "qd", "qdd"):
        np.testing.assert_array_equal(getattr(move.table, name), getattr(table, name))


@pytest.mark.parametrize("count", [3, 5, 10])
def test_goal_of_3_or_5_or_more_points_is_the_spline_through_every_point(count: int) -> None:
    # the library's own call path: plan_ncubic(points), sample every 5 ms until hold_time after
    # the last point; the node's method plays no part
    times, positions = path_times(count), path_positions(count)
    move = joint_goal_move(path_goal(count), GoalOptions(method="434", hold_time=1.5), now_ns=0)
    trajectory = plan_ncubic(Waypoints.of(times, positions))
    table = sample(trajectory, 0.005, until=times[-1] + 1.5)
    for name in ("t", "q", "qd", "qdd"):
        np.testing.assert_array_equal(getattr(move.table, name), getattr(table, name))
    assert move.trajectory.method == "ncubic"
    assert move.trajectory.label == f"{count + 1}-cubic"  # N points: N + 1 cubics
    # every point is met at its time (the times are whole multiples of h = 5 ms)
    rows = np.rint(np.array(times) / 0.005).astype(int)
    np.testing.assert_allclose(move.table.q[rows], positions, rtol=0, atol=1e-12)


def test_a_point_goal_keeps_its_boundary_rates_and_joint_order() -> None:
    order = [1, 2, 0]  # message columns: joint2, joint3, joint1
    qd = [[0.2, -0.1, 0.05], *([[0.0] * 3] * 4)]
    shuffled = arrays(
        path_times(5), [[q[i] for i in order] for q in path_positions(5)],
        names=tuple(NAMES[i] for i in order), qd=[[row[i] for i in order] for row in qd],
    )
    points = joint_goal_points(shuffled)
    np.testing.assert_array_equal(points.positions, path_positions(5))
    np.testing.assert_array_equal(points.initial_velocity, qd[0])
    a = joint_goal_move(shuffled, GoalOptions(), now_ns=0).table
    b = joint_goal_move(path_goal(5, qd=qd), GoalOptions(), now_ns=0).table
    np.testing.assert_array_equal(a.q, b.q)
    np.testing.assert_allclose(a.qd[0], qd[0], rtol=0, atol=1e-12)
    with pytest.raises(KnotError, match=r"^A joint goal of 5 points is planned through every "
                       r"point; only 2 \(initial, final\) or 4 \(initial, lift-off, set-down, "
                       r"final\) make knots$"):
        joint_goal_knots(shuffled)


def test_joint_names_in_any_order_are_put_in_contract_order() -> None:
    order = [2, 0, 1]  # message columns: joint3, joint1, joint2
    shuffled = arrays(
        [0.0, 1.0, 3.0, 4.0], [[q[i] for i in order] for q in (Q0, Q1, Q2, QF)],
        names=tuple(NAMES[i] for i in order),
    )
    a = joint_goal_move(shuffled, GoalOptions(), now_ns=0).table
    b = joint_goal_move(four_knots(), GoalOptions(), now_ns=0).table
    np.testing.assert_array_equal(a.q, b.q)


def test_first_and_last_point_rates_are_the_boundary_rates() -> None:
    qd = [[0.2, 0.0, -0.1], [0.0] * 3, [0.0] * 3, [0.0] * 3]
    goal = four_knots(qd=qd, qdd=[[0.0] * 3] * 4)
    knots, durations = joint_goal_knots(goal)
    np.testing.assert_array_equal(knots.initial_velocity, qd[0])
    assert durations == (1.0, 2.0, 1.0)
    table = joint_goal_move(goal, GoalOptions(), now_ns=0).table
    np.testing.assert_allclose(table.qd[0], qd[0], atol=1e-12)


def test_start_is_now_plus_delay_or_the_requested_stamp() -> None:
    assert start_time_ns(0, 7 * NS, 0.25) == 7 * NS + 250_000_000
    assert start_time_ns(9 * NS, 7 * NS, 0.25) == 9 * NS  # an explicit stamp ignores the delay
    move = joint_goal_move(four_knots(start_ns=0), GoalOptions(start_delay=0.5), now_ns=2 * NS)
    assert move.start_ns == 2 * NS + 500_000_000
    with pytest.raises(TimeOrderError, match=r"^The goal's start time 1\.000000 s is in the past "
                       r"\(now 2\.000000 s\)$"):
        joint_goal_move(four_knots(start_ns=NS), GoalOptions(), now_ns=2 * NS)


def test_a_codec_round_trip_gives_the_same_table() -> None:
    msg = trajectory_to_msg(0, NAMES, [0.0, 1.0, 3.0, 4.0], [Q0, Q1, Q2, QF])
    a = joint_goal_move(trajectory_from_msg(msg), GoalOptions(), now_ns=0).table
    b = joint_goal_move(four_knots(), GoalOptions(), now_ns=0).table
    np.testing.assert_array_equal(a.q, b.q)


# --- rejected joint goals: one sentence each -----------------------------------------------

OVER = PUMA560_JOINT_RANGES[1, 1] + 0.1  # 0.1 rad past joint 2's upper limit (45°)


@pytest.mark.parametrize(
    ("goal", "error", "sentence"),
    [
        pytest.param(
            four_knots(names=("joint1", "joint2", "joint4")), JointNameError,
            r"^Incoming joint joint4 doesn't match the controller's joints$", id="unknown-name",
        ),
        pytest.param(
            arrays([0.0, 4.0], [[0.0, 0.0], [1.0, -1.0]], names=("joint1", "joint2")),
            JointNameError, r"^Incoming trajectory has no values for joint joint3$",
            id="two-joints",
        ),
        pytest.param(
            arrays([0.0, 4.0], [[0.0] * 4, [1.0] * 4], names=(*NAMES, "joint4")),
            JointNameError, r"^Incoming joint joint4 doesn't match the controller's joints$",
            id="four-joints",
        ),
        pytest.param(
            arrays([0.0, 4.0], [[0.0, 0.0], [1.0, -1.0]]), JointCountError,
            r"^Point 0 has 2 positions, expected 3 \(one per joint\)$", id="short-points",
        ),
        pytest.param(
            arrays([0.0, 1.0, 1.0, 4.0], [Q0, Q1, Q2, QF]), TimeOrderError,
            r"^Time between points 1 and 2 is not strictly increasing, it is 1\.000000 s and "
            r"1\.000000 s respectively$", id="equal-times",
        ),
        pytest.param(
            arrays([0.0, 3.0, 1.0, 4.0], [Q0, Q1, Q2, QF]), TimeOrderError,
            r"^Time between points 1 and 2 is not strictly increasing", id="decreasing-times",
        ),
        pytest.param(
            arrays([0.5, 4.0], [Q0, QF]), TimeOrderError,
            r"^Time of point 0 is 0\.500000 s; the initial knot must be at time_from_start 0$",
            id="late-first-point",
        ),
        pytest.param(
            arrays([0.0, 4.0], [Q0, [1.0, math.nan, 1.0]]), NonFiniteError,
            r"^Point 1 position of joint 2 is not finite \(nan\)$", id="nan-position",
        ),
        pytest.param(
            four_knots(qd=[[0.0] * 3, [0.0] * 3, [0.0, math.inf, 0.0], [0.0] * 3]),
            NonFiniteError, r"^Point 2 velocity of joint 2 is not finite \(inf\)$",
            id="inf-velocity",
        ),
        pytest.param(
            arrays([0.0], [Q0]), KnotError,
            r"^A joint goal has at least 2 points \(initial, final\), got 1$", id="one-point",
        ),
        pytest.param(
            arrays([0.0, 4.0], [Q0, [1.0, OVER, 1.0]]), JointRangeError,
            r"^Point 1 puts joint 2 at 0\.885398 rad, outside its range \[-3\.926991, "
            r"0\.785398\] rad$", id="knot-outside-range",
        ),
        pytest.param(
            four_knots(qd=[[0.0] * 3, [0.3, 0.0, 0.0], [0.0] * 3, [0.0] * 3]), KnotError,
            r"^Point 1 gives a non-zero velocity; the planner sets the rates at the "
            r"intermediate points, so give zeros there$", id="intermediate-velocity",
        ),
        pytest.param(
            path_goal(5, qdd=[[0.0] * 3, [0.0] * 3, [0.0] * 3, [0.0, 0.0, -0.2], [0.0] * 3]),
            KnotError, r"^Point 3 gives a non-zero acceleration; the planner sets the rates at "
            r"the intermediate points, so give zeros there$", id="points-intermediate-accel",
        ),
        pytest.param(
            arrays([0.0, 1.0, 2.0, 2.0, 3.0], path_positions(5)), TimeOrderError,
            r"^Time between points 2 and 3 is not strictly increasing, it is 2\.000000 s and "
            r"2\.000000 s respectively$", id="points-equal-times",
        ),
        pytest.param(
            arrays([0.0, 1.0, 0.5], path_positions(3)), TimeOrderError,
            r"^Time between points 1 and 2 is not strictly increasing", id="points-backwards",
        ),
        pytest.param(
            arrays(path_times(6), [*path_positions(5), [0.0, OVER, 0.0]]), JointRangeError,
            r"^Point 5 puts joint 2 at 0\.885398 rad, outside its range \[-3\.926991, "
            r"0\.785398\] rad$", id="point-outside-range",
        ),
        pytest.param(
            arrays(path_times(3), [Q0, [0.5, -0.5, math.inf], QF]), NonFiniteError,
            r"^Point 1 position of joint 3 is not finite \(inf\)$", id="points-inf-position",
        ),
        pytest.param(
            four_knots(qd=[[0.0] * 3, [0.0] * 3, [0.0] * 3, [0.5, 0.0, 0.0]]), SamplingError,
            r"^Cannot hold the final position after t = 4\.000000 s: the trajectory does not "
            r"end at rest", id="moving-end-with-hold",
        ),
    ],
)
def test_bad_joint_goal_is_refused_with_its_sentence(
    goal: TrajectoryArrays, error: type[TrajectoryError], sentence: str
) -> None:
    with pytest.raises(error, match=sentence):
        joint_goal_move(goal, GoalOptions(), now_ns=0)


def test_trajectory_overshooting_a_range_between_knots_is_refused() -> None:
    # knots inside the ranges (joint 2 ends at its 45° limit), but the 4-3-4 polynomial of the
    # last segment overshoots it by 0.028 rad (exact extremum of the quartic, not a sample)
    top = float(PUMA560_JOINT_RANGES[1, 1])
    goal = arrays(
        [0.0, 1.0, 2.0, 3.0],
        [[0.0, -0.5, 0.0], [0.0, 0.0, 0.0], [0.0, top, 0.0], [0.0, top, 0.0]],
    )
    with pytest.raises(JointRangeError, match=r"^The 4-3-4 trajectory takes joint 2 to "
                       r"0\.81363\d rad at t = 2\.\d+ s, outside its range"):
        joint_goal_move(goal, GoalOptions(method="434"), now_ns=0)
    joint_goal_move(goal, GoalOptions(method="5cubic"), now_ns=0)  # no overshoot: accepted


def test_spline_overshooting_a_range_between_points_is_refused() -> None:
    # every point inside the ranges, joint 2 at its 45° limit at points 1 and 2, but the spline
    # between them bulges over it (exact extremum of the cubic, not a sample)
    top = float(PUMA560_JOINT_RANGES[1, 1])
    goal = arrays([0.0, 1.0, 2.0], [[0.0, -0.5, 0.0], [0.0, top, 0.0], [0.0, top, 0.0]])
    with pytest.raises(JointRangeError, match=r"^The 4-cubic trajectory takes joint 2 to "
                       r"0\.9\d+ rad at t = 1\.\d+ s, outside its range \[-3\.926991, "
                       r"0\.785398\] rad$"):
        joint_goal_move(goal, GoalOptions(), now_ns=0)


def test_point_goal_exceeding_a_limit_or_the_table_size_is_refused() -> None:
    with pytest.raises(LimitError, match=r"^Joint 1 velocity reaches 1\.\d+ rad/s at "
                       r"t = \d\.\d+ s, above its limit 0\.100000 rad/s$"):
        joint_goal_move(path_goal(5), GoalOptions(v_max=np.array([0.1, 5.0, 5.0])), now_ns=0)
    # 5 points over 1000 s + 2 s hold at 5 ms: 200 401 rows > 120 001 (10 min)
    slow = arrays([0.0, 250.0, 500.0, 750.0, 1000.0], path_positions(5))
    with pytest.raises(SamplingError, match=r"^The table would last 1002\.000 s, 200401 "
                       r"setpoints at h = 0\.005 s, more than the 120001 one download may hold$"):
        joint_goal_move(slow, GoalOptions(), now_ns=0)


@pytest.mark.parametrize(
    ("limits", "sentence"),
    [
        ({"v_max": np.array([0.3, 1.0, 1.0])},
         r"^Joint 1 velocity reaches 0\.\d+ rad/s at t = \d\.\d+ s, above its limit "
         r"0\.300000 rad/s$"),
        ({"a_max": np.array([1.0, 0.2, 1.0])},
         r"^Joint 2 acceleration reaches 0\.\d+ rad/s² at t = \d\.\d+ s, above its limit "
         r"0\.200000 rad/s²$"),
    ],
)
def test_goal_exceeding_a_limit_is_refused(limits: dict[str, Any], sentence: str) -> None:
    with pytest.raises(LimitError, match=sentence):
        joint_goal_move(four_knots(), GoalOptions(**limits), now_ns=0)
    # the same move within generous limits is accepted, its times unchanged
    roomy = GoalOptions(v_max=np.full(3, 10.0), a_max=np.full(3, 10.0))
    assert joint_goal_move(four_knots(), roomy, now_ns=0).trajectory.duration == pytest.approx(4.0)


# --- options --------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("fields", "sentence"),
    [
        ({"method": "cubic"}, r"^Unknown trajectory method 'cubic'; expected one of 434, 353, "
                              r"5cubic$"),
        ({"h": 0.0}, r"^The sampling step h is 0\.0 s; it must be positive$"),
        ({"h": math.nan}, r"^The sampling step h is nan s; it must be positive$"),
        ({"h": 0.0050000001}, r"^The sampling step h is 0\.0050000001 s; it must be a whole "
                              r"number of ns$"),
        ({"start_delay": -1.0}, r"^The start delay is -1\.0 s; it must be >= 0$"),
        ({"hold_time": math.inf}, r"^The hold time is inf s; it must be >= 0$"),
        ({"v_max": np.array([1.0, 1.0])},
         r"^The velocity limit has 2 values, expected 3 \(one per joint\)$"),
        ({"a_max": np.array([1.0, 0.0, 1.0])},
         r"^The acceleration limit of joint 2 is 0\.0 rad/s²; it must be > 0$"),
    ],
)
def test_bad_options_are_refused_with_their_sentence(fields: dict[str, Any], sentence: str) -> None:
    with pytest.raises(TrajectoryError, match=sentence):
        GoalOptions(**fields)


# --- pose goals -----------------------------------------------------------------------------


def test_pose_goal_knots_are_pick_place_knots_of_joints_1_to_3() -> None:
    knots, durations = pose_goal_knots(pose_goal())
    reference = pick_place_knots(T_PICK, T_PLACE, 0.05, 0.08, config="lun")
    np.testing.assert_array_equal(knots.positions, reference.q[:, :3])
    assert durations == pick_and_place_durations(3.0) == (0.75, 1.5, 0.75)
    move = pose_goal_move(pose_goal(), GoalOptions(), now_ns=0)
    table = sample(plan("5cubic", knots, durations), 0.005, until=3.0 + 2.0)
    np.testing.assert_array_equal(move.table.q, table.q)
    assert move.source == "pose goal"


def test_pose_goal_through_its_message_gives_the_same_knots() -> None:
    msg = pose_goal_to_msg(pose_goal(config="lun", start_ns=3 * NS))
    assert list(msg.joint_names) == ["hand", "retreat"]
    assert msg.header.frame_id == "lun"
    assert msg.points[0].transforms[1].translation.z == -0.05  # departure, back along a
    decoded = pose_goal_from_msg(msg)
    assert (decoded.departure, decoded.approach, decoded.duration) == (0.05, 0.08, 3.0)
    assert decoded.start_ns == 3 * NS
    knots, _ = pose_goal_knots(decoded)
    reference = pick_place_knots(T_PICK, T_PLACE, 0.05, 0.08, config="lun")
    # the poses travel as translation + quaternion: equal to rounding
    np.testing.assert_allclose(knots.positions, reference.q[:, :3], rtol=0, atol=1e-12)


def test_quaternion_round_trip() -> None:
    rng = np.random.default_rng(5)
    for _ in range(200):
        T = forward(rng.uniform(-3.0, 3.0, 6))
        back = pose_from_quaternion(T[:3, 3], quaternion_of(T))
        np.testing.assert_allclose(back, T, rtol=0, atol=1e-14)


def test_pose_goal_timed_from_the_limits() -> None:
    # move time 0 = as fast as the limits allow: the slowest joint touches its limit
    v_max, a_max = np.array([1.0, 1.0, 1.0]), np.array([2.0, 2.0, 2.0])
    options = GoalOptions(v_max=v_max, a_max=a_max)
    knots, durations = pose_goal_knots(pose_goal(duration=0.0), options)
    assert durations == durations_for_limits(
        "5cubic", knots, v_max, a_max, proportions=pick_and_place_durations(1.0)
    )
    trajectory, _ = plan_table(knots, durations, options)
    v_peak, _ = trajectory.path.peak_abs(1)
    a_peak, _ = trajectory.path.peak_abs(2)
    assert max(np.max(v_peak / v_max), np.max(a_peak / a_max)) == pytest.approx(1.0, rel=1e-9)
    with pytest.raises(TimingError, match=r"^The pose goal gives no move time \(point 1 at "
                       r"time_from_start 0\) and the velocity and acceleration limits are not "
                       r"both set"):
        pose_goal_knots(pose_goal(duration=0.0), GoalOptions(v_max=v_max))


@pytest.mark.parametrize(
    ("goal", "sentence"),
    [
        pytest.param(
            pose_goal(initial=down_pose(1.5, 0.2, 0.1)),
            r"^The initial pose is out of reach: its wrist centre \(1\.5000, 0\.2000, 0\.1562\) "
            r"m is 1\.\d{4} m from the shoulder, beyond the reach 0\.8653 m$", id="initial",
        ),
        pytest.param(
            # the set-down pose is the final pose backed 1 m up along -a: out of reach
            pose_goal(approach=1.0),
            r"^The set-down pose is out of reach: its wrist centre", id="set-down",
        ),
    ],
)
def test_unreachable_pose_is_refused_naming_the_pose(goal: PoseGoal, sentence: str) -> None:
    with pytest.raises(UnreachableError, match=sentence):
        pose_goal_move(goal, GoalOptions(), now_ns=0)


def test_pose_outside_the_joint_ranges_is_refused() -> None:
    # flipping the wrist (f) puts joint 5 at -160.7°, outside -100..100°
    with pytest.raises(PoseRangeError, match=r"^Initial knot \(config rdf\): joint 5 at "
                       r"-160\.7° is outside -100\.\.100°$"):
        pose_goal_move(pose_goal(config="rdf"), GoalOptions(), now_ns=0)


def test_bad_configuration_word_is_refused() -> None:
    with pytest.raises(ConfigurationError, match=r"^The pose goal's header\.frame_id holds a bad "
                       r"configuration 'base_link': expected three letters"):
        pose_goal_move(pose_goal(config="base_link"), GoalOptions(), now_ns=0)


def _pose_msg(**kwargs: Any) -> Any:
    return pose_goal_to_msg(pose_goal(**kwargs))


def _edit(msg: Any, change: str) -> Any:
    """Break one field of a pose-goal message."""
    if change == "names":
        msg.joint_names = ["tool0"]
    elif change == "points":
        msg.points = [msg.points[0]]
    elif change == "transforms":
        msg.points[1].transforms = [msg.points[1].transforms[0]]
    elif change == "nan":
        msg.points[0].transforms[0].translation.y = math.nan
    elif change == "quaternion":
        msg.points[1].transforms[0].rotation.x *= 2.0
    elif change == "retreat":
        msg.points[0].transforms[1].translation.x = 0.01
    elif change == "velocities":
        twist = importlib.import_module("geometry_msgs.msg").Twist()  # untyped package
        msg.points[0].velocities = [twist, twist]
    elif change == "time":
        msg.points[0].time_from_start.nanosec = 1000
    return msg


@pytest.mark.parametrize(
    ("change", "error", "sentence"),
    [
        ("names", JointNameError,
         r"^A pose goal's joint_names must be \['hand', 'retreat'\], got \['tool0'\]$"),
        ("points", KnotError, r"^A pose goal has 2 points \(initial and final pose\), got 1$"),
        ("transforms", KnotError, r"^Point 1 has 1 transforms, expected 2 \(hand, retreat\)$"),
        ("nan", NonFiniteError, r"^Point 0 hand transform is not finite$"),
        ("quaternion", KnotError,
         r"^Point 1 hand transform rotation is not a unit quaternion \(norm \d\.\d+\)$"),
        ("retreat", KnotError,
         r"^Point 0 retreat transform must be a translation \(0, 0, -d\) with d >= 0 m and no "
         r"rotation, got \(0\.01, 0, -0\.05\) m$"),
        ("velocities", KnotError,
         r"^Point 0 gives velocities; a pose goal is rest to rest, leave them empty$"),
        ("time", TimeOrderError,
         r"^Time of point 0 is 0\.000001 s; the initial pose must be at time_from_start 0$"),
    ],
)
def test_malformed_pose_goal_message_is_refused(
    change: str, error: type[TrajectoryError], sentence: str
) -> None:
    with pytest.raises(error, match=sentence):
        pose_goal_from_msg(_edit(_pose_msg(), change))


# --- scenarios ------------------------------------------------------------------------------


def test_scenario_move_is_the_scenario_table_from_now_plus_delay() -> None:
    move = scenario_move("standard-434", GoalOptions(start_delay=1.0), now_ns=NS)
    expected = scenario("standard-434").setpoints()
    np.testing.assert_array_equal(move.table.q, expected.q)
    assert move.start_ns == 2 * NS
    assert move.end_ns == 8 * NS  # run length 6 s
    with pytest.raises(LimitError, match=r"^Joint 1 velocity reaches"):
        scenario_move("standard", GoalOptions(v_max=np.full(3, 0.1)), now_ns=0)


def test_a_table_too_long_for_one_download_is_refused() -> None:
    # 4 knots over 1000 s + 2 s hold at 5 ms: 200 401 rows > 120 001 (10 min)
    goal = arrays([0.0, 250.0, 750.0, 1000.0], [Q0, Q1, Q2, QF])
    with pytest.raises(SamplingError, match=r"^The table would last 1002\.000 s, 200401 "
                       r"setpoints at h = 0\.005 s, more than the 120001 one download may hold$"):
        joint_goal_move(goal, GoalOptions(), now_ns=0)
