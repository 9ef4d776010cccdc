"""Files written by BagWriter open completely in independent readers: mcap-ros2-support and
rosbags, with CDR from rclpy.serialization.serialize_message of real messages."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from mcap_ros2.reader import read_ros2_messages
from rclpy.qos import QoSProfile
from rclpy.serialization import serialize_message
from rosbags.highlevel import AnyReader
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from puma_bag import BagReader, BagWriter, deserialize, offered_qos_yaml

MS = 1_000_000
JOINTS = [f"joint_{i}" for i in range(1, 7)]
TYPES = {
    "/joint_states": "sensor_msgs/msg/JointState",
    "/trajectory": "trajectory_msgs/msg/JointTrajectory",
    "/diagnostics": "diagnostic_msgs/msg/DiagnosticArray",
    "/clock": "rosgraph_msgs/msg/Clock",
}


def _joint_state(k: int) -> JointState:
    msg = JointState(name=JOINTS)
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(k * 5 * MS, 1_000_000_000)
    msg.header.frame_id = "base"
    msg.position = [0.001 * k + i for i in range(6)]
    msg.velocity = [0.1 * i for i in range(6)]
    msg.effort = [-0.5 * i for i in range(6)]
    return msg


def _trajectory(k: int) -> JointTrajectory:
    msg = JointTrajectory(joint_names=JOINTS)
    for p in range(3):
        point = JointTrajectoryPoint(
            positions=[float(k + p)] * 6,
            velocities=[0.0] * 6,
            accelerations=[0.0] * 6,
            effort=[1.0] * 6,
        )
        point.time_from_start.sec = p
        msg.points.append(point)
    return msg


def _diagnostics(k: int) -> DiagnosticArray:
    status = DiagnosticStatus(
        level=DiagnosticStatus.WARN,
        name="dsp: control loop",
        message=f"overrun {k}",
        hardware_id="dsp0",
        values=[KeyValue(key="period_ms", value="5.2"), KeyValue(key="missed", value=str(k))],
    )
    return DiagnosticArray(status=[status])


def _clock(k: int) -> Clock:
    msg = Clock()
    msg.clock.sec, msg.clock.nanosec = divmod(k * 5 * MS, 1_000_000_000)
    return msg


@pytest.fixture(scope="module")
def recording(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, list[Any]]]:
    """2 s of a run: joint states and clock at 200 Hz, diagnostics at 1 Hz, 4 trajectories."""
    path = tmp_path_factory.mktemp("interop") / "run.mcap"
    sent: dict[str, list[Any]] = {topic: [] for topic in TYPES}
    qos = offered_qos_yaml([QoSProfile(depth=10)])  # type: ignore[no-untyped-call]
    with BagWriter(path) as bag:
        for topic, type_name in TYPES.items():
            bag.add_topic(topic, type_name, qos)
        for k in range(400):
            t = k * 5 * MS
            messages = {"/clock": _clock(k), "/joint_states": _joint_state(k)}
            if k % 100 == 0:
                messages["/trajectory"] = _trajectory(k)
            if k % 200 == 0:
                messages["/diagnostics"] = _diagnostics(k)
            for topic, msg in messages.items():
                bag.write(topic, serialize_message(msg), log_time_ns=t + 1000, publish_time_ns=t)
                sent[topic].append(msg)
    return path, sent


def test_mcap_ros2_decodes_every_message_with_one_channel_per_topic(
    recording: tuple[Path, dict[str, list[Any]]],
) -> None:
    path, sent = recording
    decoded: dict[str, list[Any]] = {topic: [] for topic in TYPES}
    channels: dict[str, set[int]] = {topic: set() for topic in TYPES}
    for item in read_ros2_messages(str(path)):
        decoded[item.channel.topic].append(item.ros_msg)
        channels[item.channel.topic].add(item.channel.id)
        assert item.schema is not None and item.schema.name == TYPES[item.channel.topic]
    # 400 joint states and clocks, 4 trajectories (k = 0, 100, 200, 300), 2 diagnostics.
    assert {t: len(m) for t, m in decoded.items()} == {
        "/joint_states": 400,
        "/trajectory": 4,
        "/diagnostics": 2,
        "/clock": 400,
    }
    assert all(len(ids) == 1 for ids in channels.values())
    assert [list(m.position) for m in decoded["/joint_states"]] == [
        list(m.position) for m in sent["/joint_states"]
    ]
    assert decoded["/joint_states"][7].header.frame_id == "base"
    assert [m.clock.nanosec for m in decoded["/clock"]] == [m.clock.nanosec for m in sent["/clock"]]
    assert decoded["/diagnostics"][1].status[0].values[1].value == "200"
    assert [p.time_from_start.sec for p in decoded["/trajectory"][3].points] == [0, 1, 2]


def test_rosbags_reads_every_message_of_a_bare_mcap_file(
    recording: tuple[Path, dict[str, list[Any]]],
) -> None:
    path, sent = recording
    with AnyReader([path]) as reader:
        connections = {c.topic: c for c in reader.connections}
        assert {t: c.msgtype for t, c in connections.items()} == TYPES  # one per topic
        assert {t: c.msgcount for t, c in connections.items()} == {
            t: len(m) for t, m in sent.items()
        }
        qos = connections["/joint_states"].ext.offered_qos_profiles  # type: ignore[union-attr]
        assert (qos[0].history.name, qos[0].depth) == ("KEEP_LAST", 10)
        decoded: dict[str, list[Any]] = {topic: [] for topic in TYPES}
        for connection, timestamp, raw in reader.messages():
            decoded[connection.topic].append(
                (timestamp, reader.deserialize(raw, connection.msgtype))
            )
    assert [m.effort.tolist() for _, m in decoded["/joint_states"]] == [
        list(m.effort) for m in sent["/joint_states"]
    ]
    assert [t for t, _ in decoded["/clock"]] == [k * 5 * MS + 1000 for k in range(400)]  # log time
    assert decoded["/diagnostics"][0][1].status[0].name == "dsp: control loop"
    assert decoded["/trajectory"][2][1].points[1].positions.tolist() == [201.0] * 6


def test_our_reader_returns_the_same_bytes_rclpy_can_decode(
    recording: tuple[Path, dict[str, list[Any]]],
) -> None:
    path, sent = recording
    with BagReader(path) as reader:
        got = [deserialize(m.data, m.type) for m in reader.messages("/joint_states")]
        assert reader.topics["/trajectory"].message_count == 4
    assert got == sent["/joint_states"]


def test_padded_cdr_from_serialize_message_is_stored_verbatim(tmp_path: Path) -> None:
    # rclpy 7.1.6's serialize_message (rmw_fastrtps) returns up to 8 bytes past the end of the
    # CDR when a message ends in empty 8-byte sequences (here velocity and effort); a raw
    # subscription receives the exact payload. The bag stores what it is given; mcap_ros2 and
    # rclpy decode it, rosbags refuses more than 3 trailing bytes ("CDR message size mismatch").
    msg = JointState(name=["j"], position=[0.1])
    data = serialize_message(msg)
    path = tmp_path / "padded.mcap"
    with BagWriter(path) as bag:
        bag.add_topic("/joint_states", TYPES["/joint_states"], "")
        bag.write("/joint_states", data, 1, 1)
    (item,) = read_ros2_messages(str(path))
    assert list(item.ros_msg.position) == [0.1]
    (stored,) = BagReader(path).messages()
    assert stored.data == data
    assert deserialize(stored.data, stored.type) == msg
