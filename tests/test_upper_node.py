"""The upper node in a live (per-test) DDS graph: goals in, latched setpoint tables out.

Each test gets a fresh rclpy context; one SingleThreadedExecutor spins the UpperNode and a
probe node that sends goals and records what the upper node publishes. Simulated time
(``use_sim_time``) with no ``/clock`` until a test publishes one, so now = 0 and every stamp is
deterministic. Every wait is a bounded ``spin_once`` loop.
"""

from __future__ import annotations

import math
import re
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock

from puma_msgs_py import topics
from puma_msgs_py.codecs.diagnostics import ERROR, OK, Status, diagnostics_to_msg, status_from_msg
from puma_msgs_py.codecs.messages import (
    TrajectoryArrays,
    joint_states_to_cdr,
    make_time,
    trajectory_from_msg,
    trajectory_to_msg,
)
from puma_msgs_py.faults import Fault, FaultKind, fault_status
from puma_msgs_py.qos import QosSpec
from puma_runtime.node import publisher, subscription
from puma_upper.goals import (
    GOAL_POSE,
    GOAL_POSE_SPEC,
    GoalOptions,
    PoseGoal,
    joint_goal_move,
    pose_goal_from_msg,
    pose_goal_move,
    pose_goal_to_msg,
)
from puma_upper.kinematics import pose_xyz_rpy
from puma_upper.nodes.upper import GOAL_ERRORS, PARAMETERS, UpperNode
from puma_upper.trajectory import (
    Knots,
    ScenarioFileError,
    TrajectoryError,
    Waypoints,
    builtin_scenario_text,
    load_scenario_file,
    plan,
    plan_ncubic,
    sample,
    scenario,
)

pytestmark = pytest.mark.ros

NAMES = topics.JOINT_NAMES
NS = 1_000_000_000
CONFIG = Path(__file__).parents[1] / "ros_ws/src/puma_upper/config/upper.yaml"
KNOT_TIMES = [0.0, 1.0, 3.0, 4.0]
KNOTS = [[0.0, 0.0, 0.0], [0.1, -0.1, 0.1], [0.9, -0.9, 0.9], [1.0, -1.0, 1.0]]


def joint_goal(t: list[float] | None = None, q: list[list[float]] | None = None,
               names: tuple[str, ...] = NAMES, stamp_ns: int = 0) -> Any:
    """A /upper/goal message (knots with times; no codec checks for the bad ones)."""
    return trajectory_to_msg(stamp_ns, names, KNOT_TIMES if t is None else t,
                             KNOTS if q is None else q)


def raw_goal(t: list[float], q: list[list[float]]) -> Any:
    """A goal the codec's encoder would refuse (equal times, NaN): built field by field."""
    msg = joint_goal()
    for point, time_s, row in zip(msg.points, t, q, strict=True):
        point.time_from_start.sec, point.time_from_start.nanosec = divmod(round(time_s * NS), NS)
        point.positions = row
    return msg


def down_pose(x: float, y: float, z: float, yaw: float = 0.0) -> Any:
    return pose_xyz_rpy([x, y, z], [math.pi, 0.0, yaw])


def pose_goal(**kwargs: Any) -> PoseGoal:
    fields: dict[str, Any] = {
        "initial": down_pose(0.5, 0.2, 0.1, 0.3), "final": down_pose(0.2, 0.55, 0.05, -0.4),
        "departure": 0.05, "approach": 0.08, "duration": 3.0,
    }
    fields.update(kwargs)
    return PoseGoal(**fields)


def param(name: str, value: Any, type_: Parameter.Type | None = None) -> Parameter:
    """rclpy's Parameter (its constructor is unannotated)."""
    return Parameter(name, type_, value)  # type: ignore[no-untyped-call]


def sim_time(**parameters: Any) -> list[Parameter]:
    """parameter_overrides: simulated time, the upper level alone, the given parameters.

    With ``roles = ["upper"]`` the download expects no DSP or recorder subscriptions, so the
    brakes are released as soon as it is published. No plant publishes ``/joint_states``, so
    the start check is off (``start_tolerance`` 0) unless a test sets it.
    """
    overrides = [param("use_sim_time", True), param("roles", ["upper"])]
    if "start_tolerance" not in parameters:
        overrides.append(param("start_tolerance", 0.0))
    overrides += [param(name, value) for name, value in parameters.items()]
    return overrides


class Probe(Node):
    """Sends goals, clock and diagnostics; records setpoints, status and the brake line."""

    def __init__(self, context: Context, name: str = "probe") -> None:
        super().__init__(name, context=context)
        self.goal_pub = publisher(self, topics.GOAL)
        self.pose_pub = self.create_publisher(
            GOAL_POSE_SPEC.msg_class(), GOAL_POSE, GOAL_POSE_SPEC.qos.to_rclpy()
        )
        self.clock_pub = publisher(self, topics.CLOCK)
        self.diag_pub = publisher(self, topics.DIAGNOSTICS)
        self.state_pub = publisher(self, topics.JOINT_STATES)
        self.triggers = {
            name: self.create_client(spec.srv_class(), name)
            for name, spec in topics.SERVICES.items()
        }
        self.setpoints: list[TrajectoryArrays] = []
        self.stamps: list[int] = []
        self.statuses: list[Status] = []
        self.brakes: list[bool] = []
        self.stops = 0  #: empty trajectories received
        # deeper than the contract's depth 1, so that no table or status hides behind a later one
        deep = QosSpec(reliability="reliable", durability="transient_local", depth=10).to_rclpy()
        self.create_subscription(
            topics.topic_spec(topics.SETPOINTS).msg_class(), topics.SETPOINTS,
            self._on_setpoints, deep,
        )
        every_outcome = QosSpec(reliability="reliable", durability="transient_local",
                                depth=1000).to_rclpy()
        self.create_subscription(
            topics.topic_spec(topics.STATUS).msg_class(), topics.STATUS,
            lambda msg: self.statuses.append(status_from_msg(msg)), every_outcome,
        )
        subscription(self, topics.BOARD_BRAKE_RELEASE, lambda msg: self.brakes.append(msg.data))

    def _on_setpoints(self, msg: Any) -> None:
        if not msg.points:  # "stop and hold"
            self.stops += 1
            return
        self.setpoints.append(trajectory_from_msg(msg))

    def last(self) -> Status:
        return self.statuses[-1]

    def outcomes(self, goal: int) -> list[str]:
        """The outcomes goal ``goal`` got, in order."""
        return [s.values["outcome"] for s in self.statuses
                if s.values["goal"] == str(goal) and s.values["outcome"]]

    def at(self, q: list[float]) -> None:
        """Publish the arm's position (as the plant would on /joint_states)."""
        self.state_pub.publish(joint_states_to_cdr(0, q, [0.0] * 3, [0.0] * 3))

    def has(self, state: str, move: str | None = None) -> bool:
        return any(s.values["state"] == state and (move is None or s.values["move"] == move)
                   for s in self.statuses)


class Graph:
    """One context, one executor, the nodes added to it."""

    def __init__(self, context: Context) -> None:
        self.context = context
        self.executor = SingleThreadedExecutor(context=context)
        self.nodes: list[Node] = []

    def add(self, node: Node) -> None:
        self.nodes.append(node)
        self.executor.add_node(node)

    def upper(self, **parameters: Any) -> UpperNode:
        node = UpperNode(context=self.context, parameter_overrides=sim_time(**parameters))
        self.add(node)
        return node

    def probe(self, name: str = "probe") -> Probe:
        node = Probe(self.context, name)
        self.add(node)
        return node

    def spin_until(self, done: Callable[[], bool], timeout: float = 10.0) -> bool:
        """Spin until ``done()`` or ``timeout`` s of wall time; return ``done()``."""
        deadline = time.monotonic() + timeout
        while not done() and time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.05)
        return done()

    def spin_for(self, seconds: float) -> None:
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.05)

    def call(self, probe: Probe, name: str) -> Any:
        """Call the Trigger service ``name`` and return its response (None on a timeout)."""
        client = probe.triggers[name]
        if not self.spin_until(client.service_is_ready):
            return None
        future = client.call_async(client.srv_type.Request())  # type: ignore[attr-defined]
        return future.result() if self.spin_until(future.done) else None  # type: ignore[no-untyped-call]

    def connected(self, probe: Probe) -> bool:
        """Wait until the probe's goal publishers have matched the upper node."""
        return self.spin_until(
            lambda: probe.goal_pub.get_subscription_count() >= 1
            and probe.pose_pub.get_subscription_count() >= 1
        )


@pytest.fixture
def graph() -> Iterator[Graph]:
    context = Context()
    rclpy.init(context=context)
    g = Graph(context)
    try:
        yield g
    finally:
        for node in g.nodes:
            g.executor.remove_node(node)
            node.destroy_node()  # type: ignore[no-untyped-call]
        g.executor.shutdown()
        rclpy.shutdown(context=context)


def assert_table_equal(got: TrajectoryArrays, t: Any, q: Any, qd: Any, qdd: Any) -> None:
    assert got.joint_names == NAMES
    np.testing.assert_allclose(got.t, t, rtol=0, atol=1e-12)
    for name, expected in (("q", q), ("qd", qd), ("qdd", qdd)):
        np.testing.assert_allclose(getattr(got, name), expected, rtol=0, atol=1e-12)


# --- a valid goal ---------------------------------------------------------------------------


def test_valid_joint_goal_downloads_the_library_table(graph: Graph) -> None:
    graph.upper(start_delay=0.5)
    probe = graph.probe()
    assert graph.connected(probe)
    probe.goal_pub.publish(joint_goal())
    assert graph.spin_until(lambda: bool(probe.setpoints) and probe.has("downloaded", "1"))
    # the library's own call path: plan("5cubic", knots, (1, 2, 1) s), sample every 5 ms
    # until 2 s (hold_time) after the last knot
    table = sample(plan("5cubic", Knots.of(*KNOTS), (1.0, 2.0, 1.0)), 0.005, until=6.0)
    got = probe.setpoints[0]
    assert_table_equal(got, table.t, table.q, table.qd, table.qdd)
    np.testing.assert_array_equal(got.t_ns, np.arange(1201) * 5_000_000)  # k·h exactly
    assert got.start_ns == 500_000_000  # now (0: no /clock yet) + start_delay 0.5 s
    status = probe.last()
    assert status.level == OK
    assert status.values == {
        "state": "downloaded", "goal": "1", "outcome": "accepted", "move": "1",
        "source": "joint goal",
        "start": "0.500000000", "end": "6.500000000", "progress": "0.000",
    }
    assert status.message == (
        "Move 1 (joint goal, 1201 setpoints, h = 0.005 s) downloaded to start in 0.500 s"
    )
    assert graph.spin_until(lambda: probe.brakes == [True])


def test_a_goal_of_five_points_downloads_the_spline_through_them(graph: Graph) -> None:
    graph.upper()
    probe = graph.probe()
    assert graph.connected(probe)
    times = [0.0, 1.0, 2.0, 3.0, 4.0]
    points = [[0.0, 0.0, 0.0], [0.3, -0.2, 0.1], [0.5, -0.6, 0.4], [0.8, -0.9, 0.8],
              [1.0, -1.0, 1.0]]
    probe.goal_pub.publish(joint_goal(t=times, q=points))
    assert graph.spin_until(lambda: bool(probe.setpoints) and probe.has("downloaded", "1"))
    # the library's call path: the 6-cubic spline through the 5 points, then hold 2 s
    table = sample(plan_ncubic(Waypoints.of(times, points)), 0.005, until=6.0)
    assert_table_equal(probe.setpoints[0], table.t, table.q, table.qd, table.qdd)


def test_valid_pose_goal_downloads_the_library_table(graph: Graph) -> None:
    graph.upper()
    probe = graph.probe()
    assert graph.connected(probe)
    msg = pose_goal_to_msg(pose_goal())
    probe.pose_pub.publish(msg)
    assert graph.spin_until(lambda: bool(probe.setpoints))
    expected = pose_goal_move(pose_goal_from_msg(msg), GoalOptions(), now_ns=0).table
    assert_table_equal(probe.setpoints[0], expected.t, expected.q, expected.qd, expected.qdd)
    assert graph.spin_until(lambda: probe.has("downloaded", "1"))
    assert probe.last().values["source"] == "pose goal"


# --- bad goals: rejected with their sentence, nothing sent ----------------------------------

NAN_GOAL = raw_goal(KNOT_TIMES, [KNOTS[0], [0.1, math.nan, 0.1], KNOTS[2], KNOTS[3]])


@pytest.mark.parametrize(
    ("topic", "goal", "parameters", "sentence"),
    [
        pytest.param("joint", joint_goal(names=("joint1", "joint2", "jointX")), {},
                     r"^Incoming joint jointX doesn't match the controller's joints$",
                     id="joint-names"),
        pytest.param("joint", joint_goal(q=[k[:2] for k in KNOTS], names=NAMES[:2]), {},
                     r"^Incoming trajectory has no values for joint joint3$",
                     id="joint-count"),
        pytest.param("joint", raw_goal([0.0, 1.0, 1.0, 4.0], KNOTS), {},
                     r"^Time between points 1 and 2 is not strictly increasing", id="times"),
        pytest.param("joint", NAN_GOAL, {}, r"^position of joint2 at point 1 is nan, not finite$",
                     id="non-finite"),
        pytest.param("joint", joint_goal(q=[KNOTS[0], KNOTS[1], KNOTS[2], [1.0, 1.0, 1.0]]), {},
                     r"^Point 3 puts joint 2 at 1\.000000 rad, outside its range", id="range"),
        pytest.param("joint", joint_goal(), {"max_velocity": [0.3, 1.0, 1.0]},
                     r"^Joint 1 velocity reaches 0\.\d+ rad/s at t = \d\.\d+ s, above its limit "
                     r"0\.300000 rad/s$", id="velocity-limit"),
        pytest.param("joint", joint_goal(), {"max_acceleration": [1.0, 1.0, 0.2]},
                     r"^Joint 3 acceleration reaches 0\.\d+ rad/s² at t = \d\.\d+ s, above its "
                     r"limit 0\.200000 rad/s²$", id="acceleration-limit"),
        pytest.param("joint", joint_goal(t=[0.0], q=KNOTS[:1]), {},
                     r"^A joint goal has at least 2 points \(initial, final\), got 1$",
                     id="knot-count"),
        pytest.param("pose", pose_goal_to_msg(pose_goal(final=down_pose(0.2, 1.2, 0.05))), {},
                     r"^The set-down pose is out of reach: its wrist centre", id="unreachable"),
        pytest.param("pose", pose_goal_to_msg(pose_goal(config="rdf")), {},
                     r"^Initial knot \(config rdf\): joint 5 at -160\.7° is outside -100\.\.100°$",
                     id="pose-range"),
    ],
)
def test_bad_goal_is_rejected_with_its_sentence_and_sends_nothing(
    graph: Graph, topic: str, goal: Any, parameters: dict[str, Any], sentence: str
) -> None:
    graph.upper(**parameters)
    probe = graph.probe()
    assert graph.connected(probe)
    # move 1, valid and within any limit of this case (slow: 40 s)
    slow = joint_goal(t=[0.0, 10.0, 30.0, 40.0])
    probe.goal_pub.publish(slow)
    assert graph.spin_until(lambda: probe.has("downloaded", "1") and len(probe.setpoints) == 1)

    (probe.goal_pub if topic == "joint" else probe.pose_pub).publish(goal)
    assert graph.spin_until(lambda: probe.has("rejected"))
    rejected = next(s for s in probe.statuses if s.values["state"] == "rejected")
    # the sentence is the library's, word for word
    with pytest.raises(GOAL_ERRORS) as raised:
        expected_rejection(topic, goal, parameters)
    assert rejected.message == str(raised.value)
    assert re.match(sentence, rejected.message), rejected.message
    assert rejected.level == ERROR
    # the previous move is untouched: still move 1, same start and end
    assert rejected.values["move"] == "1"
    assert rejected.values["end"] == "42.000000000"

    # a sentinel goal after the bad one: its table is the second and last one received, so
    # the bad goal published nothing (one writer, reliable, in order, depth-10 reader)
    probe.goal_pub.publish(joint_goal(t=[0.0, 10.0, 30.0, 50.0]))
    assert graph.spin_until(lambda: probe.has("downloaded", "2") and len(probe.setpoints) == 2)
    graph.spin_for(0.2)
    assert len(probe.setpoints) == 2
    assert probe.setpoints[1].t[-1] == pytest.approx(52.0)


def expected_rejection(topic: str, goal: Any, parameters: dict[str, Any]) -> None:
    """Run the library on ``goal`` as the node does (raises the rejection)."""
    options = GoalOptions(
        v_max=None if "max_velocity" not in parameters else np.array(parameters["max_velocity"]),
        a_max=None if "max_acceleration" not in parameters
        else np.array(parameters["max_acceleration"]),
    )
    if topic == "joint":
        joint_goal_move(trajectory_from_msg(goal), options, now_ns=0)
    else:
        pose_goal_move(pose_goal_from_msg(goal), options, now_ns=0)


def test_a_new_goal_preempts_the_move_before_it(graph: Graph) -> None:
    graph.upper()
    probe = graph.probe()
    assert graph.connected(probe)
    probe.goal_pub.publish(joint_goal())
    assert graph.spin_until(lambda: probe.has("downloaded", "1"))
    probe.goal_pub.publish(joint_goal(t=[0.0, 2.0, 6.0, 8.0]))
    assert graph.spin_until(lambda: probe.has("downloaded", "2") and len(probe.setpoints) == 2)
    status = probe.last()
    assert status.level == 1  # WARN: the move it replaced had not finished
    assert status.message.endswith(", preempting move 1")
    assert probe.setpoints[1].t[-1] == pytest.approx(10.0)  # 8 s + 2 s hold
    assert graph.spin_until(lambda: probe.brakes == [True])  # released once, at move 1
    graph.spin_for(0.2)
    assert probe.brakes == [True]


# --- latching and startup -------------------------------------------------------------------


def test_a_late_subscriber_still_receives_the_table(graph: Graph) -> None:
    graph.upper()
    probe = graph.probe()
    assert graph.connected(probe)
    probe.goal_pub.publish(joint_goal())
    assert graph.spin_until(lambda: bool(probe.setpoints))
    late: list[Any] = []
    listener = Node("late_dsp", context=graph.context)
    graph.add(listener)
    subscription(listener, topics.SETPOINTS, late.append)  # the contract's QoS: depth 1
    assert graph.spin_until(lambda: bool(late))
    got = trajectory_from_msg(late[0])
    first = probe.setpoints[0]
    assert_table_equal(got, first.t, first.q, first.qd, first.qdd)


def test_standard_scenario_is_downloaded_at_startup_and_releases_the_brakes(
    graph: Graph,
) -> None:
    graph.upper(scenario="standard")
    probe = graph.probe()  # joins after the download: latched table, status and brake line
    assert graph.spin_until(
        lambda: bool(probe.setpoints) and bool(probe.brakes) and bool(probe.statuses)
    )
    expected = scenario("standard").setpoints()
    assert_table_equal(probe.setpoints[0], expected.t, expected.q, expected.qd, expected.qdd)
    assert probe.setpoints[0].start_ns == 0
    assert probe.brakes == [True]
    assert probe.last().values["state"] == "downloaded"
    assert probe.last().values["source"] == "scenario standard"


def test_a_scenario_file_is_read_at_startup_and_its_table_downloaded(
    graph: Graph, tmp_path: Path
) -> None:
    path = tmp_path / "short.yaml"
    path.write_text(builtin_scenario_text("standard-434").replace("qf: [1.0, -1.0, 1.0]",
                                                                  "qf: [0.5, -0.25, 0.75]"))
    graph.upper(scenario=str(path))
    probe = graph.probe()
    assert graph.spin_until(lambda: bool(probe.setpoints) and probe.has("downloaded"))
    expected = load_scenario_file(path).setpoints()
    assert_table_equal(probe.setpoints[0], expected.t, expected.q, expected.qd, expected.qdd)
    np.testing.assert_allclose(probe.setpoints[0].q[-1], [0.5, -0.25, 0.75], atol=1e-12)
    assert probe.last().values["source"] == f"scenario {path}"


def test_a_bad_scenario_file_refuses_to_start_naming_the_key_and_the_file(
    graph: Graph, tmp_path: Path
) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(builtin_scenario_text("standard").replace("duration: 4.0", "duration: -4.0"))
    with pytest.raises(ScenarioFileError, match=re.escape(f"duration in {path} is -4.0; it must")):
        UpperNode(context=graph.context, parameter_overrides=sim_time(scenario=str(path)))


def test_a_recorded_run_releases_the_brakes_only_once_the_recorder_is_ready(
    graph: Graph,
) -> None:
    # With the recorder among the roles, the brake release (which starts a lockstep run)
    # waits for its ready status: a "not ready" one holds it, a ready one lets it go.
    graph.upper(scenario="standard", roles=["upper", "recorder"])
    probe = graph.probe("recorder")  # stands in for the recorder: its name is the role's
    assert graph.spin_until(lambda: bool(probe.setpoints)
                            and probe.diag_pub.get_subscription_count() >= 1)

    def recorder(ready: bool) -> None:
        values = {"ready": str(ready)}
        probe.diag_pub.publish(diagnostics_to_msg(0, [Status("recorder", OK, "", values)]))

    recorder(ready=False)
    graph.spin_for(0.3)
    assert probe.brakes == []
    recorder(ready=True)
    assert graph.spin_until(lambda: probe.brakes == [True])


def test_no_brake_release_when_disabled(graph: Graph) -> None:
    graph.upper(scenario="standard", release_brakes=False)
    probe = graph.probe()
    assert graph.spin_until(lambda: bool(probe.setpoints))
    graph.spin_for(0.3)
    assert probe.brakes == []


def test_ready_until_a_goal(graph: Graph) -> None:
    graph.upper()
    probe = graph.probe()
    assert graph.spin_until(lambda: bool(probe.statuses))
    assert probe.last().values["state"] == "ready"
    assert probe.last().message == "Ready: waiting for a goal on /upper/goal or /upper/goal_pose"


# --- the move's life on the node's clock ----------------------------------------------------


def clock_until(graph: Graph, probe: Probe, seconds: float, state: str) -> bool:
    """Publish /clock = ``seconds`` until the status reaches ``state`` (/clock is best effort
    for rclpy's reader, so one message may be lost)."""

    def reached() -> bool:
        probe.clock_pub.publish(Clock(clock=make_time(round(seconds * NS))))
        return probe.has(state)

    return graph.spin_until(reached)


def test_clock_moves_the_status_to_running_then_done(graph: Graph) -> None:
    upper = graph.upper(scenario="standard")
    probe = graph.probe()
    # The scenario is downloaded once its subscribers matched, at t = 0 (no clock yet).
    assert graph.spin_until(
        lambda: probe.clock_pub.get_subscription_count() >= 1 and probe.has("downloaded")
    )
    # 1.5 s of the 6 s table: running, progress 1.5 / 6 = 0.25
    assert clock_until(graph, probe, 1.5, "running")
    running = next(s for s in probe.statuses if s.values["state"] == "running")
    assert running.values["progress"] == "0.250"
    assert running.message == "Move 1 running, 25% done"
    assert upper.get_clock().now().nanoseconds == 1_500_000_000
    assert clock_until(graph, probe, 6.0, "done")  # now = end: the last setpoint's time
    assert probe.last().message == "Move 1 done, 6.000 s after its start"
    assert probe.last().values["progress"] == "1.000"


def test_lower_level_error_aborts_the_move(graph: Graph) -> None:
    graph.upper(scenario="standard")
    probe = graph.probe()
    assert graph.spin_until(
        lambda: probe.has("downloaded") and probe.diag_pub.get_subscription_count() >= 1
    )
    # an OK DSP status and an ERROR from an unknown node change nothing
    probe.diag_pub.publish(diagnostics_to_msg(0, [
        Status("dsp1", OK, "running pid", {}), Status("camera", ERROR, "lens cap on", {}),
    ]))
    graph.spin_for(0.3)
    assert not probe.has("aborted")
    probe.diag_pub.publish(diagnostics_to_msg(0, [Status("dsp2", ERROR, "encoder fault", {})]))
    assert graph.spin_until(lambda: probe.has("aborted"))
    status = probe.last()
    assert status.level == ERROR
    assert status.message == "Move 1 aborted: dsp2 reports an error: encoder fault"
    assert status.values["move"] == "1"


def tolerance_fault(t_s: float = 1.2) -> Any:
    """dsp2's event: joint 2 left its path tolerance (as DspNode publishes it)."""
    fault = Fault(round(t_s * NS), FaultKind.TOLERANCE, "error +0.31 rad outside the path "
                  "tolerance 0.2 rad at t = 1.200 s; move aborted, holding position", "dsp2")
    return diagnostics_to_msg(0, [fault_status(fault, "joint2")])


@pytest.mark.parametrize("action", ["hold", "brake"])
def test_a_tolerance_fault_aborts_the_move_naming_the_joint_and_reacts(
    graph: Graph, action: str
) -> None:
    graph.upper(scenario="standard", abort_action=action)
    probe = graph.probe()
    assert graph.spin_until(
        lambda: probe.has("downloaded") and probe.diag_pub.get_subscription_count() >= 1
        and probe.brakes == [True]
    )
    probe.diag_pub.publish(tolerance_fault())
    assert graph.spin_until(lambda: probe.has("aborted"))
    assert probe.last().message == (
        "Move 1 aborted: dsp2 (joint2) tolerance: error +0.31 rad outside the path tolerance "
        "0.2 rad at t = 1.200 s; move aborted, holding position"
    )
    if action == "hold":  # every DSP is told to stop and hold; the brakes stay released
        assert graph.spin_until(lambda: probe.stops == 1)
        assert probe.brakes == [True]
    else:  # the brakes go on; no stop is sent
        assert graph.spin_until(lambda: probe.brakes == [True, False])
        assert probe.stops == 0


def test_a_warning_fault_does_not_abort_the_move(graph: Graph) -> None:
    graph.upper(scenario="standard")
    probe = graph.probe()
    assert graph.spin_until(
        lambda: probe.has("downloaded") and probe.diag_pub.get_subscription_count() >= 1
    )
    saturated = Fault(0, FaultKind.SATURATION, "command on the +40 V rail for 0.5 s", "dsp1")
    probe.diag_pub.publish(diagnostics_to_msg(0, [fault_status(saturated)]))
    graph.spin_for(0.3)
    assert not probe.has("aborted")
    assert probe.stops == 0


def test_a_goal_is_refused_while_a_dsp_of_the_run_is_not_listening(graph: Graph) -> None:
    # The run expects dsp1 and dsp3 on /upper/setpoints; only a stand-in "dsp1" listens.
    graph.upper(roles=["upper", "dsp1", "dsp3"])
    graph.probe("dsp1")
    probe = graph.probe()
    assert graph.connected(probe)
    probe.goal_pub.publish(joint_goal())
    assert graph.spin_until(lambda: probe.has("rejected"))
    assert probe.last().message == (
        "goal refused: dsp3 not listening on /upper/setpoints; no move starts without every DSP"
    )
    assert probe.setpoints == []


# --- goals only where the arm can follow them -----------------------------------------------

GOAL_FROM_ZERO = joint_goal(t=[0.0, 2.0], q=[[0.0, 0.0, 0.0], [0.5, -0.5, 0.5]])


def heard(graph: Graph, probe: Probe, upper: UpperNode, q: list[float]) -> bool:
    """Publish the arm's position until the upper node has it."""

    def known() -> bool:
        probe.at(q)
        return upper._position is not None and list(upper._position) == q

    return graph.spin_until(known)


def test_a_goal_off_the_arms_position_is_rejected_naming_the_joint_and_the_distance(
    graph: Graph,
) -> None:
    upper = graph.upper(start_tolerance=0.05)
    probe = graph.probe()
    assert graph.connected(probe)
    probe.goal_pub.publish(GOAL_FROM_ZERO)  # the arm's position is not known yet
    assert graph.spin_until(lambda: probe.outcomes(1) == ["rejected"])
    assert probe.last().message == (
        "goal refused: the arm's position is not known yet (nothing heard on /joint_states)"
    )
    assert heard(graph, probe, upper, [0.0, 0.0, 0.3])  # 0.3 rad from the goal's start
    probe.goal_pub.publish(GOAL_FROM_ZERO)
    assert graph.spin_until(lambda: probe.outcomes(2) == ["rejected"])
    assert probe.last().message == (
        "Point 0 puts joint 3 at 0.000000 rad, 0.300000 rad from the arm's position 0.300000 "
        "rad (start tolerance 0.05 rad); start the goal where the arm is"
    )
    assert probe.setpoints == []
    assert heard(graph, probe, upper, [0.0, 0.0, 0.04])  # within the tolerance: accepted
    probe.goal_pub.publish(GOAL_FROM_ZERO)
    assert graph.spin_until(lambda: probe.outcomes(3) == ["accepted"])
    assert len(probe.setpoints) == 1


def test_brake_refuses_goals_until_release_and_hold_preempts_the_move(graph: Graph) -> None:
    graph.upper()
    probe = graph.probe()
    assert graph.connected(probe)
    assert graph.spin_until(lambda: probe.brakes == [True])  # released once ready
    probe.goal_pub.publish(GOAL_FROM_ZERO)
    assert graph.spin_until(lambda: probe.outcomes(1) == ["accepted"])

    held = graph.call(probe, topics.HOLD)
    assert (held.success, held.message) == (True, "Every joint holds where it is; move 1 "
                                            "preempted")
    assert graph.spin_until(lambda: probe.outcomes(1) == ["accepted", "preempted"])
    assert graph.spin_until(lambda: probe.stops == 1)
    assert probe.brakes == [True]

    braked = graph.call(probe, topics.BRAKE)
    assert (braked.success, braked.message) == (True, "The brakes are applied")
    assert graph.spin_until(lambda: probe.brakes == [True, False] and probe.stops == 2)
    probe.goal_pub.publish(GOAL_FROM_ZERO)
    assert graph.spin_until(lambda: probe.outcomes(2) == ["rejected"])
    assert probe.last().message == (
        "goal refused: the brakes are applied (applied by /upper/brake); call /upper/release"
    )

    released = graph.call(probe, topics.RELEASE)
    assert (released.success, released.message) == (
        True, "The brakes are released (applied by /upper/brake before); every joint holds "
        "where it is",
    )
    assert graph.spin_until(lambda: probe.brakes == [True, False, True])
    probe.goal_pub.publish(GOAL_FROM_ZERO)
    assert graph.spin_until(lambda: probe.outcomes(3) == ["accepted"])
    assert len(probe.setpoints) == 2  # goals 1 and 3; the refused one sent nothing


def test_a_braking_fault_refuses_goals_until_release(graph: Graph) -> None:
    graph.upper()
    probe = graph.probe()
    assert graph.connected(probe)
    assert graph.spin_until(lambda: probe.brakes == [True])
    trip = Fault(0, FaultKind.WATCHDOG, "joint 1 missed 3 consecutive command periods", "board")
    probe.diag_pub.publish(diagnostics_to_msg(0, [fault_status(trip)]))
    assert graph.spin_until(lambda: probe.brakes == [True, False])  # no move: still braked
    probe.goal_pub.publish(GOAL_FROM_ZERO)
    assert graph.spin_until(lambda: probe.outcomes(1) == ["rejected"])
    assert probe.last().message == (
        "goal refused: the brakes are applied (applied after board watchdog); call "
        "/upper/release"
    )
    assert graph.call(probe, topics.RELEASE).success
    probe.goal_pub.publish(GOAL_FROM_ZERO)
    assert graph.spin_until(lambda: probe.outcomes(2) == ["accepted"])


def test_a_goal_is_refused_while_a_dsp_homes(graph: Graph) -> None:
    graph.upper()
    probe = graph.probe()
    assert graph.connected(probe)

    def dsp2(homed: bool) -> None:
        status = Status("dsp2", OK, "running pid", {"homed": str(homed)})
        probe.diag_pub.publish(diagnostics_to_msg(0, [status]))

    dsp2(homed=False)
    graph.spin_for(0.2)
    probe.goal_pub.publish(GOAL_FROM_ZERO)
    assert graph.spin_until(lambda: probe.outcomes(1) == ["rejected"])
    assert probe.last().message == "goal refused: dsp2 homing; wait until every joint is homed"
    dsp2(homed=True)
    graph.spin_for(0.2)
    probe.goal_pub.publish(GOAL_FROM_ZERO)
    assert graph.spin_until(lambda: probe.outcomes(2) == ["accepted"])


def test_a_hundred_goals_in_a_second_each_get_one_outcome(graph: Graph) -> None:
    # Goals 1..100 in one burst: each is accepted and preempted by the next, and the last one
    # runs to its end. Every goal has exactly one final outcome; none is lost.
    graph.upper()
    probe = graph.probe()
    assert graph.connected(probe)
    for n in range(1, 101):
        probe.goal_pub.publish(joint_goal(t=[0.0, 1.0], q=[[0.0] * 3, [n / 200.0] * 3]))
    assert graph.spin_until(lambda: probe.outcomes(100) == ["accepted"], timeout=60.0)
    assert clock_until(graph, probe, 3.0 + 0.05, "done")  # 1 s move, 2 s hold
    for n in range(1, 100):
        assert probe.outcomes(n) == ["accepted", "preempted"], n
    assert probe.outcomes(100) == ["accepted", "done"]
    assert probe.setpoints[-1].q[-1] == pytest.approx([0.5] * 3)


# --- parameters -----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("name", "value", "reason"),
    [
        ("h", -0.005, r"^Parameter h out of range Min: 0\.0001, Max: 0\.1, value: -0\.005$"),
        ("method", "quintic", r"^Unknown trajectory method 'quintic'; expected one of 434, 353, "
                              r"5cubic$"),
        ("start_delay", -1.0, r"^Parameter start_delay out of range .* value: -1\.0$"),
        ("hold_time", math.nan, r"^Parameter hold_time out of range .* value: nan$"),
        ("start_tolerance", -0.1, r"^Parameter start_tolerance out of range .* value: -0\.1$"),
        ("max_velocity", [1.0, 2.0],
         r"^The velocity limit has 2 values, expected 3 \(one per joint\)$"),
        ("max_acceleration", [1.0, -2.0, 1.0],
         r"^The acceleration limit of joint 2 is -2\.0 rad/s²; it must be > 0$"),
        ("scenario", "standard", r"read-only"),
        ("h", "fast", r"(?i)type"),
        ("abort_action", "panic", r"^abort_action 'panic' is not one of hold, brake$"),
    ],
)
def test_bad_parameter_value_is_refused_with_a_reason(
    graph: Graph, name: str, value: Any, reason: str
) -> None:
    upper = graph.upper()
    before = upper.get_parameter_or(name).value
    (result,) = upper.set_parameters([param(name, value)])
    assert not result.successful
    assert re.search(reason, result.reason), result.reason
    assert upper.get_parameter_or(name).value == before


def test_bad_parameter_override_refuses_to_start(graph: Graph) -> None:
    with pytest.raises(TrajectoryError, match=r"^Unknown scenario 'standrad'; expected one of"):
        UpperNode(context=graph.context, parameter_overrides=sim_time(scenario="standrad"))


def test_a_good_parameter_change_applies_to_the_next_goal(graph: Graph) -> None:
    upper = graph.upper()
    probe = graph.probe()
    assert graph.connected(probe)
    results = upper.set_parameters([param("method", "434"), param("hold_time", 0.5)])
    assert all(result.successful for result in results)
    probe.goal_pub.publish(joint_goal())
    assert graph.spin_until(lambda: bool(probe.setpoints))
    table = sample(plan("434", Knots.of(*KNOTS), (1.0, 2.0, 1.0)), 0.005, until=4.5)
    got = probe.setpoints[0]
    assert_table_equal(got, table.t, table.q, table.qd, table.qdd)
    # emptied limits mean "no check" again
    (result,) = upper.set_parameters(
        [param("max_velocity", [], Parameter.Type.DOUBLE_ARRAY)]
    )
    assert result.successful


def test_the_config_file_holds_the_defaults(graph: Graph) -> None:
    upper = UpperNode(context=graph.context,
                      cli_args=["--ros-args", "--params-file", str(CONFIG)])
    graph.add(upper)
    for name, spec in PARAMETERS.items():
        value = upper.get_parameter_or(name).value
        if isinstance(spec.default, Parameter.Type):
            assert value is None  # [] in the file: unset, no limit check
        else:
            assert value == spec.default, name
    described = upper.describe_parameter("h")
    assert "s (" in described.description

