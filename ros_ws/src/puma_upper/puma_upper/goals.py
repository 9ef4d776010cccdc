"""Goals of the upper level → setpoint tables: what the PC does before a download (thesis §3.2).

Plain library (no rclpy, no message import at module level). The upper node decodes a goal
message, calls one function here and publishes the :class:`Move` it returns; every fault is a
:class:`~puma_upper.trajectory.TrajectoryError` or a
:class:`~puma_upper.kinematics.KinematicsError` (both ``ValueError``) whose message is one
sentence naming it, which the node reports as the goal's rejection.

Joint goal (``/upper/goal``, ``trajectory_msgs/JointTrajectory``, decoded by
:func:`puma_msgs_py.codecs.messages.trajectory_from_msg` into ``TrajectoryArrays``):

- ``header.stamp``: requested start on the upper node's clock; 0 = now + ``start_delay``.
  A non-zero stamp before now is refused (the table would start in the past).
- ``joint_names``: ``joint1``, ``joint2``, ``joint3`` in any order, each once.
- ``points``: N ≥ 2 points; ``positions`` rad, ``time_from_start`` s: point 0 at 0, strictly
  increasing. What the count means:

  - 2 points (initial, final): the final time T is the move time and the lift-off / set-down
    knots are the standard scenario's (10 % and 90 % of each joint's displacement, at T/4 and
    3T/4: :func:`pick_and_place_knots`, :func:`pick_and_place_durations`), planned with the
    node's method;
  - 4 points (initial, lift-off, set-down, final), planned with the node's method, the segment
    times the differences of the knot times;
  - 3 or ≥ 5 points: the (N+1)-cubic spline through every point at its time
    (:func:`~puma_upper.trajectory.plan_ncubic`, the 5-cubic's generalisation; the node's
    method does not apply).

  ``velocities`` / ``accelerations`` (rad/s, rad/s²) are optional (every point or none): the
  first and last points' values are the boundary rates v0, a0, vf, af; the intermediate
  points' must be zero (the planner sets them).

Pose goal (``/upper/goal_pose``, ``trajectory_msgs/MultiDOFJointTrajectory``,
:func:`pose_goal_from_msg`):

- ``header.stamp``: as for a joint goal.
- ``header.frame_id``: the configuration word, three letters ARM ``l``/``r``, ELBOW ``u``/``d``,
  WRIST ``n``/``f`` (``"lun"`` …, see :mod:`puma_upper.kinematics.configuration`); empty =
  ``"lun"``. The poses are always in the arm's base frame 0.
- ``joint_names``: exactly ``["hand", "retreat"]``, naming the two transforms of each point.
- ``points``: exactly 2, the initial and the final hand pose. ``transforms[0]`` ("hand") is the
  hand pose T6 in frame 0 (translation m, rotation a unit quaternion). ``transforms[1]``
  ("retreat") is the lift-off pose (point 0) / set-down pose (point 1) relative to that hand
  pose: a pure translation (0, 0, −d) along the hand's approach axis, d ≥ 0 m the departure
  (point 0) or approach (point 1) distance, identity rotation. ``time_from_start``: point 0 at
  0; point 1 at the move time T (s), timed as a 2-point joint goal, or 0 = the shortest time the
  ``max_velocity`` and ``max_acceleration`` limits allow (:func:`durations_for_limits`, same
  1/4, 1/2, 1/4 proportions). ``velocities`` / ``accelerations`` must be empty (rest to rest).
  The knots are :func:`~puma_upper.kinematics.pick_place_knots` in that configuration; the
  emulated arm moves joints 1–3, so the wrist angles are checked against their ranges and then
  dropped.

Either goal is then checked like joint_trajectory_controller would (knots inside the joint
ranges, the planned polynomials' exact extrema inside the ranges and within the limits), planned
with ``plan(method, knots, durations)`` (a joint goal of 3 or ≥ 5 points: ``plan_ncubic(points)``)
and sampled with ``sample(trajectory, h, until=end + hold_time)`` — the library's own call path,
so a goal gives exactly the library's table.

Timing from limits is used only where the goal leaves the time open (pose goal, T = 0); a goal
that gives its times keeps them and is refused if it exceeds a limit.
"""

from __future__ import annotations

import importlib
import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Final

import numpy as np
import numpy.typing as npt

from puma_msgs_py.codecs.stamps import NS_PER_S, seconds_to_ns, stamp_to_ns
from puma_msgs_py.limits import MAX_SETPOINTS
from puma_msgs_py.topics import GOAL_POSE, JOINT_NAMES, topic_spec
from puma_upper.kinematics import (
    ConfigurationError,
    UnreachableError,
    inverse,
    parse_configuration,
    pick_place_knots,
    retreat_pose,
)
from puma_upper.kinematics import JointRangeError as PoseRangeError
from puma_upper.trajectory import (
    KNOT_NAMES,
    METHODS,
    PUMA560_JOINT_RANGES,
    JointNameError,
    KnotError,
    Knots,
    NonFiniteError,
    SamplingError,
    Scenario,
    SetpointTable,
    TimeOrderError,
    TimingError,
    Trajectory,
    TrajectoryError,
    Waypoints,
    durations_for_limits,
    pick_and_place_durations,
    pick_and_place_knots,
    plan,
    plan_ncubic,
    resolve_scenario,
    sample,
    validate_joint_names,
    validate_joint_ranges,
    validate_knots,
    validate_points,
    validate_trajectory,
)
from puma_upper.trajectory.polynomials import FloatArray
from puma_upper.trajectory.timing import positive_per_joint

if TYPE_CHECKING:  # the codec imports the message classes; this module needs none of them
    from puma_msgs_py.codecs.messages import TrajectoryArrays

#: The pose-goal topic of the contract.
GOAL_POSE_SPEC: Final = topic_spec(GOAL_POSE)
#: ``joint_names`` of a pose goal: the hand pose, then the retreat to lift-off / set-down.
POSE_FRAMES: Final = ("hand", "retreat")
DEFAULT_CONFIG: Final = "lun"
DEFAULT_HOLD_TIME: Final = 2.0
_UNIT_TOLERANCE = 1e-6  # |quaternion| - 1
_RETREAT_TOLERANCE = 1e-9  # m off the approach axis, and quaternion components off identity


@dataclass(frozen=True, eq=False)
class GoalOptions:
    """How goals are planned; validated on construction (one sentence per fault).

    Attributes
    ----------
    method: ``"434"``, ``"353"`` or ``"5cubic"`` (scenarios bring their own planner).
    h: sampling step, s; > 0 and a whole number of nanoseconds (5 ms in the thesis).
    start_delay: s ≥ 0 from now to the start of a goal whose stamp is 0.
    hold_time: s ≥ 0 the table holds the final knot after the move (scenarios: run length).
    v_max: per-joint velocity limits, rad/s, shape (n,), or None for no check.
    a_max: per-joint acceleration limits, rad/s², shape (n,), or None for no check.
    joint_ranges: (n, 2) rad, rows (lower, upper).
    max_setpoints: most rows of one table (the download is one message).
    """

    method: str = "5cubic"
    h: float = 0.005
    start_delay: float = 0.0
    hold_time: float = DEFAULT_HOLD_TIME
    v_max: FloatArray | None = None
    a_max: FloatArray | None = None
    joint_ranges: FloatArray = field(default_factory=lambda: PUMA560_JOINT_RANGES)
    max_setpoints: int = MAX_SETPOINTS

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise TrajectoryError(
                f"Unknown trajectory method {self.method!r}; expected one of {', '.join(METHODS)}"
            )
        h = float(self.h)
        if not (math.isfinite(h) and h > 0.0):
            raise SamplingError(f"The sampling step h is {h} s; it must be positive")
        if abs(h * NS_PER_S - round(h * NS_PER_S)) > 1e-3:
            raise SamplingError(f"The sampling step h is {h} s; it must be a whole number of ns")
        for name in ("start_delay", "hold_time"):
            value = float(getattr(self, name))
            if not (math.isfinite(value) and value >= 0.0):
                raise SamplingError(f"The {name.replace('_', ' ')} is {value} s; it must be >= 0")
        if self.max_setpoints < 1:
            raise SamplingError(f"max_setpoints is {self.max_setpoints}; it must be >= 1")
        n = int(np.asarray(self.joint_ranges).shape[0])
        for name, label, unit in (("v_max", "velocity limit", "rad/s"),
                                  ("a_max", "acceleration limit", "rad/s²")):
            value = getattr(self, name)
            if value is not None:
                object.__setattr__(self, name, positive_per_joint(value, n, label, unit))


@dataclass(frozen=True, eq=False)
class Move:
    """A planned move, ready for download.

    Attributes
    ----------
    start_ns: the download's ``header.stamp``: time of setpoint 0 on the node's clock, ns.
    table: the setpoints, t from 0 (``time_from_start`` = k·h).
    trajectory: the planned reference the table samples.
    source: what asked for it (``"joint goal"``, ``"pose goal"``, ``"scenario standard"``).
    """

    start_ns: int
    table: SetpointTable
    trajectory: Trajectory
    source: str

    @property
    def end_ns(self) -> int:
        """Time of the table's last setpoint on the node's clock, ns."""
        return self.start_ns + seconds_to_ns(float(self.table.t[-1]))


@dataclass(frozen=True, eq=False)
class PoseGoal:
    """A decoded pose goal (see the module docstring for the message).

    ``initial``, ``final``: 4×4 hand poses in frame 0 (m); ``departure``, ``approach``: m ≥ 0
    along −a; ``config``: configuration word; ``duration``: move time, s (0 = from the limits);
    ``start_ns``: requested start, ns (0 = now + start_delay).
    """

    initial: FloatArray
    final: FloatArray
    departure: float
    approach: float
    config: str = DEFAULT_CONFIG
    duration: float = 0.0
    start_ns: int = 0


# --- start time --------------------------------------------------------------------------


def start_time_ns(requested_ns: int, now_ns: int, start_delay: float) -> int:
    """The move's start: ``now + start_delay`` for a stamp of 0, else the stamp (not before now).

    All times in ns on the node's clock (0 in simulated time before the clock starts) except
    ``start_delay`` (s).
    """
    if requested_ns == 0:
        return now_ns + seconds_to_ns(start_delay)
    if requested_ns < now_ns:
        raise TimeOrderError(
            f"The goal's start time {_seconds(requested_ns)} s is in the past "
            f"(now {_seconds(now_ns)} s)"
        )
    return requested_ns


def _seconds(ns: int) -> str:
    return f"{ns / NS_PER_S:.6f}"


# --- joint goals -------------------------------------------------------------------------


def joint_goal_points(
    goal: TrajectoryArrays, options: GoalOptions | None = None
) -> Waypoints:
    """The points of a joint goal in joint1..3 order (s, rad; boundary rates rad/s, rad/s²),
    checked.

    Checks, in order: joint names (the controller's joints, each once), points (positions and
    rates finite with one value per joint, times strictly increasing), at least 2 points, point
    0 at time 0, zero rates at intermediate points, every point inside the joint ranges.
    """
    opts = options or GoalOptions()
    validate_joint_names(goal.joint_names, JOINT_NAMES)
    order = [goal.joint_names.index(name) for name in JOINT_NAMES]
    q = _in_contract_order(goal.q, order)
    qd = None if goal.qd is None else _in_contract_order(goal.qd, order)
    qdd = None if goal.qdd is None else _in_contract_order(goal.qdd, order)
    t, q = validate_points(
        np.asarray(goal.t_ns, dtype=np.int64) / NS_PER_S, q, n_joints=len(JOINT_NAMES),
        velocities=qd, accelerations=qdd,
    )
    qd = None if qd is None or qd.size == 0 else qd
    qdd = None if qdd is None or qdd.size == 0 else qdd
    if t.size < 2:
        raise KnotError(f"A joint goal has at least 2 points (initial, final), got {t.size}")
    if t[0] != 0.0:
        raise TimeOrderError(
            f"Time of point 0 is {t[0]:.6f} s; the initial knot must be at time_from_start 0"
        )
    for quantity, rates in (("velocity", qd), ("acceleration", qdd)):
        if rates is not None and np.any(rates[1:-1]):
            p = 1 + int(np.argmax(np.any(rates[1:-1] != 0.0, axis=1)))
            raise KnotError(
                f"Point {p} gives a non-zero {quantity}; the planner sets the rates at the "
                "intermediate points, so give zeros there"
            )
    validate_joint_ranges(q, opts.joint_ranges)
    return Waypoints.of(
        t, q,
        initial_velocity=None if qd is None else qd[0],
        initial_acceleration=None if qdd is None else qdd[0],
        final_velocity=None if qd is None else qd[-1],
        final_acceleration=None if qdd is None else qdd[-1],
    )


def joint_goal_knots(
    goal: TrajectoryArrays, options: GoalOptions | None = None
) -> tuple[Knots, tuple[float, ...]]:
    """The knots and segment times (t_1, t_mid, t_n) (s) of a joint goal of 2 or 4 points, checked
    as :func:`joint_goal_points` does; any other count is planned through its points instead and
    has no knots here (:class:`KnotError`)."""
    points = joint_goal_points(goal, options)
    return _knots_of(points)


def _knots_of(points: Waypoints) -> tuple[Knots, tuple[float, ...]]:
    t, q = points.times, points.positions
    if points.n_points == 2:
        positions = pick_and_place_knots(q[0], q[1]).positions
        durations = pick_and_place_durations(float(t[1]))
    elif points.n_points == 4:
        positions = q
        durations = (float(t[1] - t[0]), float(t[2] - t[1]), float(t[3] - t[2]))
    else:
        raise KnotError(
            f"A joint goal of {points.n_points} points is planned through every point; only 2 "
            "(initial, final) or 4 (initial, lift-off, set-down, final) make knots"
        )
    knots = Knots.of(
        positions[0], positions[1], positions[2], positions[3],
        initial_velocity=points.initial_velocity,
        initial_acceleration=points.initial_acceleration,
        final_velocity=points.final_velocity,
        final_acceleration=points.final_acceleration,
    )
    return knots, durations


def _in_contract_order(values: npt.ArrayLike, order: list[int]) -> FloatArray:
    """Columns of a (points, joints) array in joint1..3 order (left as is if malformed, for
    :func:`validate_points` to name the fault)."""
    array = np.asarray(values, dtype=np.float64)
    if array.ndim == 2 and array.shape[1] == len(order):
        return array[:, order]
    return array


def joint_goal_move(goal: TrajectoryArrays, options: GoalOptions, *, now_ns: int) -> Move:
    """Plan and sample a decoded joint goal; ``now_ns`` is the node clock's now (ns)."""
    start_ns = start_time_ns(goal.start_ns, now_ns, options.start_delay)
    trajectory = plan_points(joint_goal_points(goal, options), options.method)
    return Move(start_ns, checked_table(trajectory, options), trajectory, "joint goal")


def plan_points(points: Waypoints, method: str) -> Trajectory:
    """Plan a joint goal's points (see the module docstring): 2 or 4 with ``method``'s planner
    through their knots (:func:`joint_goal_knots`), any other count with the (N+1)-cubic spline
    through every point (:func:`~puma_upper.trajectory.plan_ncubic`)."""
    if points.n_points in (2, 4):
        knots, durations = _knots_of(points)
        return plan(method, knots, durations)
    return plan_ncubic(points)


# --- pose goals --------------------------------------------------------------------------


def pose_goal_knots(
    goal: PoseGoal, options: GoalOptions | None = None
) -> tuple[Knots, tuple[float, ...]]:
    """The joint knots (joints 1–3, rad) and segment times (s) of a pose goal.

    Inverse kinematics by :func:`~puma_upper.kinematics.pick_place_knots` (all six joints
    inside their ranges, one configuration); the times from ``goal.duration`` or, when it is 0,
    from the limits in ``options``.
    """
    opts = options or GoalOptions()
    config = _configuration(goal.config)
    try:
        solved = pick_place_knots(
            goal.initial, goal.final, goal.departure, goal.approach, config=config
        )
    except UnreachableError as error:
        name = _unreachable_knot(goal, config)
        raise UnreachableError(
            f"The {name} pose is out of reach: its {error}", error.distance, error.reach
        ) from error
    except PoseRangeError as error:
        raise PoseRangeError(_capitalised(str(error))) from error
    q = solved.q[:, : len(JOINT_NAMES)]  # the emulated arm moves joints 1-3
    knots = Knots.of(q[0], q[1], q[2], q[3])
    validate_knots(knots, opts.joint_ranges)
    if not (math.isfinite(goal.duration) and goal.duration >= 0.0):
        raise TimingError(f"The move time is {goal.duration} s; it must be >= 0 (0 = from limits)")
    if goal.duration > 0.0:
        return knots, pick_and_place_durations(goal.duration)
    if opts.v_max is None or opts.a_max is None:
        raise TimingError(
            "The pose goal gives no move time (point 1 at time_from_start 0) and the velocity "
            "and acceleration limits are not both set, so its segment times are unknown"
        )
    durations = durations_for_limits(
        opts.method, knots, opts.v_max, opts.a_max, proportions=pick_and_place_durations(1.0)
    )
    return knots, durations


def pose_goal_move(goal: PoseGoal, options: GoalOptions, *, now_ns: int) -> Move:
    """Plan and sample a decoded pose goal; ``now_ns`` is the node clock's now (ns)."""
    start_ns = start_time_ns(goal.start_ns, now_ns, options.start_delay)
    knots, durations = pose_goal_knots(goal, options)
    trajectory, table = plan_table(knots, durations, options)
    return Move(start_ns, table, trajectory, "pose goal")


def _configuration(text: str) -> str:
    try:
        return parse_configuration(text or DEFAULT_CONFIG)
    except ConfigurationError as error:
        raise ConfigurationError(f"The pose goal's header.frame_id holds a {error}") from error


def _unreachable_knot(goal: PoseGoal, config: str) -> str:
    """Which of the four poses is out of reach (the first, in knot order)."""
    poses = (
        goal.initial, retreat_pose(goal.initial, goal.departure),
        retreat_pose(goal.final, goal.approach), goal.final,
    )
    for name, pose in zip(KNOT_NAMES, poses, strict=True):
        try:
            inverse(pose, config)
        except UnreachableError:
            return name
    return "requested"  # pragma: no cover - pick_place_knots solved the same four poses


def _capitalised(text: str) -> str:
    return text[:1].upper() + text[1:]


# --- scenarios and the shared plan/sample path -------------------------------------------


def scenario_move(
    chosen: str | Scenario, options: GoalOptions, *, now_ns: int, run_length: float | None = None
) -> Move:
    """The scenario's table (its own planner and run length), starting now + start_delay.

    ``chosen``: a :class:`Scenario`, or a built-in name or a scenario file's path
    (:func:`~puma_upper.trajectory.resolve_scenario`). The limits and ranges in ``options``
    apply as to any goal; ``method`` and ``hold_time`` do not (the scenario fixes them).
    ``run_length`` (s) overrides the scenario's.
    """
    if isinstance(chosen, str):
        chosen = resolve_scenario(chosen)
    validate_trajectory(
        chosen.trajectory, joint_ranges=options.joint_ranges, v_max=options.v_max,
        a_max=options.a_max,
    )
    length = chosen.run_length if run_length is None else run_length
    _check_size(length, options)
    table = chosen.setpoints(options.h, run_length=length)
    return Move(now_ns + seconds_to_ns(options.start_delay), table, chosen.trajectory,
                f"scenario {chosen.origin or chosen.name}")


def plan_table(
    knots: Knots, durations: tuple[float, ...], options: GoalOptions
) -> tuple[Trajectory, SetpointTable]:
    """``plan`` then ``sample`` until ``hold_time`` after the last knot, with the checks between.

    The knots must lie inside the joint ranges; the trajectory's exact extrema inside the ranges
    and within the limits (thesis §3.2, Paul's item 6).
    """
    validate_knots(knots, options.joint_ranges)
    trajectory = plan(options.method, knots, durations)
    return trajectory, checked_table(trajectory, options)


def checked_table(trajectory: Trajectory, options: GoalOptions) -> SetpointTable:
    """``sample`` ``trajectory`` until ``hold_time`` after its end, once its exact extrema are
    inside the joint ranges and within the limits and the table fits one download."""
    validate_trajectory(
        trajectory, joint_ranges=options.joint_ranges, v_max=options.v_max, a_max=options.a_max
    )
    until = trajectory.path.end + options.hold_time
    _check_size(until - trajectory.path.start, options)
    return sample(trajectory, options.h, until=until)


def _check_size(length: float, options: GoalOptions) -> None:
    """Refuse a table of ``length`` s (move and hold) with more rows than a download holds."""
    rows = math.floor(length / options.h + 1e-9) + 1  # as sample() counts them
    if rows > options.max_setpoints:
        raise SamplingError(
            f"The table would last {length:.3f} s, {rows} setpoints at h = {options.h:g} s, "
            f"more than the {options.max_setpoints} one download may hold"
        )


# --- the pose-goal message (duck-typed decode; encode imports the message classes) -------


def pose_goal_from_msg(msg: Any) -> PoseGoal:
    """Decode a ``trajectory_msgs/MultiDOFJointTrajectory`` pose goal (layout checked)."""
    names = tuple(msg.joint_names)
    if names != POSE_FRAMES:
        raise JointNameError(
            f"A pose goal's joint_names must be {list(POSE_FRAMES)}, got {list(names)}"
        )
    points = list(msg.points)
    if len(points) != 2:
        raise KnotError(f"A pose goal has 2 points (initial and final pose), got {len(points)}")
    poses: list[FloatArray] = []
    retreats: list[float] = []
    for p, point in enumerate(points):
        if len(point.transforms) != len(POSE_FRAMES):
            raise KnotError(
                f"Point {p} has {len(point.transforms)} transforms, expected 2 (hand, retreat)"
            )
        for field_name in ("velocities", "accelerations"):
            if len(getattr(point, field_name)):
                raise KnotError(
                    f"Point {p} gives {field_name}; a pose goal is rest to rest, leave them empty"
                )
        poses.append(_pose_matrix(point.transforms[0], f"Point {p} hand transform"))
        retreats.append(_retreat_distance(point.transforms[1], p))
    t0, t1 = (stamp_to_ns(point.time_from_start) for point in points)
    if t0 != 0:
        raise TimeOrderError(
            f"Time of point 0 is {_seconds(t0)} s; the initial pose must be at time_from_start 0"
        )
    return PoseGoal(
        initial=poses[0], final=poses[1], departure=retreats[0], approach=retreats[1],
        config=str(msg.header.frame_id), duration=t1 / NS_PER_S,
        start_ns=stamp_to_ns(msg.header.stamp),
    )


def _transform_values(transform: Any, label: str) -> tuple[FloatArray, FloatArray]:
    p = transform.translation
    r = transform.rotation
    translation = np.array([p.x, p.y, p.z], dtype=np.float64)
    quaternion = np.array([r.x, r.y, r.z, r.w], dtype=np.float64)
    if not (np.all(np.isfinite(translation)) and np.all(np.isfinite(quaternion))):
        raise NonFiniteError(f"{label} is not finite")
    norm = float(np.linalg.norm(quaternion))
    if abs(norm - 1.0) > _UNIT_TOLERANCE:
        raise KnotError(f"{label} rotation is not a unit quaternion (norm {norm:.6g})")
    return translation, quaternion


def _pose_matrix(transform: Any, label: str) -> FloatArray:
    translation, quaternion = _transform_values(transform, label)
    return pose_from_quaternion(translation, quaternion)


def _retreat_distance(transform: Any, p: int) -> float:
    label = f"Point {p} retreat transform"
    (x, y, z), quaternion = _transform_values(transform, label)
    off_identity = float(np.max(np.abs(np.abs(quaternion) - np.array([0.0, 0.0, 0.0, 1.0]))))
    if max(abs(x), abs(y), z, off_identity) > _RETREAT_TOLERANCE:
        raise KnotError(
            f"{label} must be a translation (0, 0, -d) with d >= 0 m and no rotation, got "
            f"({x:.6g}, {y:.6g}, {z:.6g}) m"
        )
    return max(0.0, float(-z))


def _rotation() -> Any:
    """scipy's ``Rotation`` (imported on first use: scipy.spatial is slow to import, and only
    pose goals need it)."""
    from scipy.spatial.transform import Rotation  # noqa: PLC0415 - see the docstring

    return Rotation


def pose_from_quaternion(translation: npt.ArrayLike, quaternion: npt.ArrayLike) -> FloatArray:
    """The 4×4 pose of a translation (m) and a unit quaternion (x, y, z, w), scalar last as in
    ``geometry_msgs/Quaternion``."""
    T = np.eye(4)
    q = np.asarray(quaternion, dtype=np.float64)
    T[:3, :3] = _rotation().from_quat(q, scalar_first=False).as_matrix()
    T[:3, 3] = np.asarray(translation, dtype=np.float64)
    return T


def quaternion_of(T: npt.ArrayLike) -> FloatArray:
    """The unit quaternion (x, y, z, w), w ≥ 0, of the rotation part of the 4×4 pose ``T``."""
    R = np.asarray(T, dtype=np.float64)[:3, :3]
    quaternion: FloatArray = _rotation().from_matrix(R).as_quat(canonical=True, scalar_first=False)
    return quaternion


def pose_goal_to_msg(goal: PoseGoal) -> Any:
    """The ``MultiDOFJointTrajectory`` of ``goal`` (the inverse of :func:`pose_goal_from_msg`)."""
    from puma_msgs_py.codecs.messages import make_duration, make_header  # noqa: PLC0415

    geometry = importlib.import_module("geometry_msgs.msg")
    trajectory = importlib.import_module("trajectory_msgs.msg")
    msg = trajectory.MultiDOFJointTrajectory()
    msg.header = make_header(goal.start_ns, goal.config)
    msg.joint_names = list(POSE_FRAMES)
    points = []
    for pose, distance, t_ns in ((goal.initial, goal.departure, 0),
                                 (goal.final, goal.approach, seconds_to_ns(goal.duration))):
        hand = geometry.Transform()
        (hand.translation.x, hand.translation.y, hand.translation.z) = (
            float(v) for v in np.asarray(pose, dtype=np.float64)[:3, 3]
        )
        (hand.rotation.x, hand.rotation.y, hand.rotation.z, hand.rotation.w) = (
            float(v) for v in quaternion_of(pose)
        )
        retreat = geometry.Transform()
        retreat.translation.z = -float(distance)
        point = trajectory.MultiDOFJointTrajectoryPoint()
        point.transforms = [hand, retreat]
        point.time_from_start = make_duration(t_ns)
        points.append(point)
    msg.points = points
    return msg


__all__ = [
    "DEFAULT_CONFIG",
    "DEFAULT_HOLD_TIME",
    "GOAL_POSE",
    "GOAL_POSE_SPEC",
    "POSE_FRAMES",
    "GoalOptions",
    "Move",
    "PoseGoal",
    "checked_table",
    "joint_goal_knots",
    "joint_goal_move",
    "joint_goal_points",
    "plan_points",
    "plan_table",
    "pose_from_quaternion",
    "pose_goal_from_msg",
    "pose_goal_knots",
    "pose_goal_move",
    "pose_goal_to_msg",
    "quaternion_of",
    "scenario_move",
    "start_time_ns",
]
