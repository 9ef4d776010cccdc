"""A graph run's recording opens in readers nobody here wrote (rosbag2's MCAP layout), and
holds the transforms and hand paths a 3D view draws the arm from (/tf, /tf_static,
/hand_path, /robot_description), equal to the kinematics of what it recorded."""

from __future__ import annotations

import itertools
import math
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import pytest
import yaml
from mcap.reader import make_reader
from mcap_ros2.reader import read_ros2_messages
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from puma_bringup.graph import describe_graph
from puma_bringup.launcher import Outcome, run_composed
from puma_bringup.options import RunOptions, plan_run
from puma_description.urdf import puma560_urdf
from puma_msgs_py import topics
from puma_upper.kinematics import forward

pytestmark = pytest.mark.ros

# The standard run: 6 s at h = 5 ms, steps 0 … 1200 → 1201 messages on each loop topic
# (≈ 200 per second) and /clock on every 4th step (50 Hz: steps 0, 4, …, 1200 → 301), one
# latched setpoint table, one brake release request, the plant's URDF. (The board's line,
# /plant/brake_release, reads "applied" first if the board is ready before the request
# arrives: one or two messages, the last one "released".)
LOOP_COUNTS = {
    topics.CLOCK: 301,
    topics.JOINT_STATES: 1201,
    topics.MOTOR_VOLTS: 1201,
    **{topics.sensors_topic(j): 1201 for j in topics.JOINTS},
    **{topics.command_topic(j): 1201 for j in topics.JOINTS},
    topics.SETPOINTS: 1,
    topics.BOARD_BRAKE_RELEASE: 1,
    topics.ROBOT_DESCRIPTION: 1,
    # Derived by the recorder: /tf at 20 Hz of the states' stamps (steps 0, 10, …, 1200),
    # /tf_static once with the first state.
    topics.TF: 121,
    topics.TF_STATIC: 1,
}
RECORDED = {**topics.TOPICS, **topics.DERIVED_TOPICS}
TF_TYPE = "tf2_msgs/msg/TFMessage"
LINKS = ["base_link", *(f"link{i}" for i in range(1, 7))]


@pytest.fixture(scope="module")
def recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("rec") / "standard-pid.mcap"
    result = run_composed(
        describe_graph(plan_run(RunOptions(law="pid")), path), timeout_s=90.0, sim=True
    )
    assert result.outcome is Outcome.OK, result.reason
    return path


def test_mcap_ros2_decodes_every_message_with_one_channel_per_topic(recording: Path) -> None:
    counts: Counter[str] = Counter()
    channels: dict[str, set[int]] = {}
    lines: list[bool] = []
    for item in read_ros2_messages(str(recording)):
        counts[item.channel.topic] += 1
        if item.channel.topic == topics.PLANT_BRAKE_RELEASE:
            lines.append(bool(item.ros_msg.data))
        channels.setdefault(item.channel.topic, set()).add(item.channel.id)
        assert item.schema is not None
        assert item.schema.name == RECORDED[item.channel.topic].type_name
    assert {t: counts[t] for t in LOOP_COUNTS} == LOOP_COUNTS
    assert counts[topics.PLANT_BRAKE_RELEASE] in (1, 2)
    assert lines[-1] is True
    assert all(len(ids) == 1 for ids in channels.values())


def test_rosbags_reads_every_topic_of_the_graph_with_the_contract_types(recording: Path) -> None:
    with AnyReader([recording]) as reader:
        connections = {c.topic: c for c in reader.connections}
        # The recorder opens a channel for every topic of the contract, messages or not, and
        # for each it derives.
        assert {t: c.msgtype for t, c in connections.items()} == {
            name: spec.type_name for name, spec in RECORDED.items()
        }
        assert {t: connections[t].msgcount for t in LOOP_COUNTS} == LOOP_COUNTS
        decoded = 0
        for connection, _, raw in reader.messages():
            reader.deserialize(raw, connection.msgtype)
            decoded += 1
    assert decoded == sum(c.msgcount for c in connections.values())


def test_every_nodes_diagnostics_are_stamped_in_the_runs_simulated_time(recording: Path) -> None:
    # Lockstep: the plant owns simulated time (k·h), the board answers its states, the
    # recorder follows /clock; none stamps wall time (1.8e9 s) beside the others' 0 … 6 s.
    stamps: dict[str, list[float]] = {}
    for item in read_ros2_messages(str(recording), topics=[topics.DIAGNOSTICS]):
        stamp = item.ros_msg.header.stamp.sec + item.ros_msg.header.stamp.nanosec * 1e-9
        for status in item.ros_msg.status:
            stamps.setdefault(status.name, []).append(stamp)
    # (the board reports on a 1-s wall timer: a 6-s lockstep run may end before it fires)
    assert {"plant", "recorder", "upper", "dsp1", "dsp2", "dsp3"} <= set(stamps)
    assert {name: all(0.0 <= s <= 6.0 for s in found) for name, found in stamps.items()} == {
        name: True for name in stamps}


# -- transforms and hand paths ----------------------------------------------------------------


def _matrix(transform: Any) -> npt.NDArray[np.float64]:
    """parent_T_child of a decoded geometry_msgs/Transform (quaternion x, y, z, w)."""
    q, t = transform.rotation, transform.translation
    x, y, z, w = q.x, q.y, q.z, q.w
    assert math.isclose(x * x + y * y + z * z + w * w, 1.0, abs_tol=1e-12)
    out = np.eye(4)
    out[:3, :3] = [
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ]
    out[:3, 3] = [t.x, t.y, t.z]
    return out


def _stamp(header: Any) -> int:
    return int(header.stamp.sec) * 1_000_000_000 + int(header.stamp.nanosec)


def _hand(q3: Any) -> npt.NDArray[np.float64]:
    """puma fk's hand position for the primary joints q3, the wrist at 0."""
    return forward([*q3, 0.0, 0.0, 0.0])[:3, 3]


def test_tf_has_rosidls_type_and_decodes_alike_in_mcap_ros2_and_rosbags(recording: Path) -> None:
    store = get_typestore(Stores.ROS2_JAZZY)
    expected_hash = store.hash_rihs01(TF_TYPE)
    with recording.open("rb") as stream:
        summary = make_reader(stream).get_summary()
    assert summary is not None
    channels = {c.topic: c for c in summary.channels.values()}
    for name in (topics.TF, topics.TF_STATIC):
        channel = channels[name]
        schema = summary.schemas[channel.schema_id]
        assert (schema.name, schema.encoding, channel.message_encoding) == (
            TF_TYPE, "ros2msg", "cdr")
        # The type hash rosidl generates (= the bundled description's) is the one rosbags
        # computes for Jazzy's tf2_msgs, and the schema text describes that very type: its
        # definitions, registered on their own, hash to it again.
        assert channel.metadata["topic_type_hash"] == expected_hash
        alone = get_typestore(Stores.EMPTY)
        alone.register(get_types_from_msg(schema.data.decode(), TF_TYPE))
        assert alone.hash_rihs01(TF_TYPE) == expected_hash
    static_qos = yaml.safe_load(channels[topics.TF_STATIC].metadata["offered_qos_profiles"])
    assert static_qos[0]["durability"] == "transient_local"

    by_mcap = [
        (item.log_time_ns, [(t.header.frame_id, t.child_frame_id, _stamp(t.header),
                             _matrix(t.transform).tolist()) for t in item.ros_msg.transforms])
        for item in read_ros2_messages(str(recording), topics=[topics.TF])
    ]
    with AnyReader([recording]) as reader:
        def decoded(topic: str) -> list[tuple[int, Any]]:
            connections = [c for c in reader.connections if c.topic == topic]
            return [(log, reader.deserialize(raw, TF_TYPE))
                    for _, log, raw in reader.messages(connections=connections)]

        by_rosbags = [
            (log, [(t.header.frame_id, t.child_frame_id, _stamp(t.header),
                    _matrix(t.transform).tolist()) for t in message.transforms])
            for log, message in decoded(topics.TF)
        ]
        statics = [message for _, message in decoded(topics.TF_STATIC)]
    assert by_mcap == by_rosbags
    assert len(by_mcap) == LOOP_COUNTS[topics.TF]
    # The arm's URDF has no fixed joint: one empty latched message, as robot_state_publisher.
    assert [len(m.transforms) for m in statics] == [0]


def test_tf_holds_each_link_from_the_recorded_joints_and_its_hand_is_puma_fk(
    recording: Path,
) -> None:
    states = {
        item.log_time_ns: (_stamp(item.ros_msg.header), list(item.ros_msg.position))
        for item in read_ros2_messages(str(recording), topics=[topics.JOINT_STATES])
    }
    worst = 0.0
    for item in read_ros2_messages(str(recording), topics=[topics.TF]):
        stamp, q = states[item.log_time_ns]  # written at the state's log time ...
        transforms = item.ros_msg.transforms
        # ... one transform per joint, parent link → child link, stamped with the state's stamp
        assert [(t.header.frame_id, t.child_frame_id) for t in transforms] == list(
            itertools.pairwise(LINKS))
        assert {_stamp(t.header) for t in transforms} == {stamp}
        pose = np.eye(4)
        for t in transforms:  # base_link → link6
            pose = pose @ _matrix(t.transform)
        # link6 is the hand frame: its pose is the arm matrix T = forward(q) (wrist at 0).
        worst = max(worst, float(np.abs(pose - forward([*q, 0.0, 0.0, 0.0])).max()))
    assert worst < 1e-9
    stamps = sorted(_stamp(i.ros_msg.transforms[0].header)
                    for i in read_ros2_messages(str(recording), topics=[topics.TF]))
    assert np.all(np.diff(stamps) == 50_000_000)  # 20 Hz of simulated time


def test_the_recording_holds_the_urdf_on_robot_description(recording: Path) -> None:
    texts = [item.ros_msg.data for item in
             read_ros2_messages(str(recording), topics=[topics.ROBOT_DESCRIPTION])]
    assert texts == [puma560_urdf()]


def _thinned(path: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """What a strip keeps of ``path``: its first point, each next one 1 mm or more from the one
    kept before it, and its last point."""
    kept = [path[0]]
    for point in path[1:]:
        if np.linalg.norm(point - kept[-1]) >= 1e-3:
            kept.append(point)
    if not np.array_equal(kept[-1], path[-1]):
        kept.append(path[-1])
    return np.array(kept)


def test_hand_path_draws_fk_of_the_setpoints_and_of_the_measured_joints(recording: Path) -> None:
    (table,) = [item.ros_msg for item in
                read_ros2_messages(str(recording), topics=[topics.SETPOINTS])]
    planned = np.array([_hand(point.positions) for point in table.points])
    measured = np.array([_hand(item.ros_msg.position) for item in
                         read_ros2_messages(str(recording), topics=[topics.JOINT_STATES])])
    arrays = list(read_ros2_messages(str(recording), topics=[topics.HAND_PATH]))
    # Republished every 0.2 s of simulated time through the 6-s run.
    assert 25 <= len(arrays) <= 31
    last = {m.ns: m for m in arrays[-1].ros_msg.markers}
    assert set(last) == {"planned", "actual"}
    for marker in last.values():
        assert (marker.header.frame_id, marker.type, marker.action) == ("base_link", 4, 0)
    points = {ns: np.array([(p.x, p.y, p.z) for p in m.points]) for ns, m in last.items()}
    # The planned strip is fk of the setpoint table: its points 1 mm apart or more.
    expected = _thinned(planned)
    assert points["planned"].shape == expected.shape and len(expected) > 100
    assert np.abs(points["planned"] - expected).max() < 1e-9
    # The actual strip is fk of recorded states, from the first one to the latest it had.
    trace = points["actual"]
    assert np.allclose(trace[0], measured[0], rtol=0.0, atol=1e-9)
    distances = np.linalg.norm(measured[:, None, :] - trace[None, :, :], axis=2).min(axis=0)
    assert distances.max() < 1e-9
    assert np.linalg.norm(trace[-1] - planned[-1]) < 2e-3  # it ends where the plan does
