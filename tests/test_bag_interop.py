"""Files written by BagWriter open completely in independent readers (mcap-ros2-support,
rosbags, rclpy) with CDR from rclpy.serialization.serialize_message of real messages, and
:func:`puma_bag.deserialize` decodes that CDR to the values rclpy reads."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from mcap_ros2.reader import read_ros2_messages
from rclpy.qos import QoSProfile
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.highlevel import AnyReader
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from puma_bag import (
    BagReader,
    BagWriter,
    DecodeError,
    deserialize,
    header_stamp_ns,
    offered_qos_yaml,
)
from puma_bag.serialization import typestore
from puma_msgs_py.codecs.messages import (
    CommandWords,
    command_to_msg,
    trajectory_from_msg,
    trajectory_to_msg,
)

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


def test_our_reader_returns_the_bytes_rclpy_wrote_and_our_decoder_reads_them(
    recording: tuple[Path, dict[str, list[Any]]],
) -> None:
    path, sent = recording
    with BagReader(path) as reader:
        stored = {topic: list(reader.messages(topic)) for topic in TYPES}
        assert reader.topics["/trajectory"].message_count == 4
    states = stored["/joint_states"]
    assert [deserialize_message(m.data, JointState) for m in states] == sent["/joint_states"]
    assert [
        (m.header.frame_id, m.name, m.position.tolist(), m.velocity.tolist(), m.effort.tolist())
        for m in (deserialize(s.data, s.type) for s in states)
    ] == [
        (m.header.frame_id, list(m.name), list(m.position), list(m.velocity), list(m.effort))
        for m in sent["/joint_states"]
    ]
    trajectory = deserialize(stored["/trajectory"][3].data, TYPES["/trajectory"])
    assert [p.positions.tolist() for p in trajectory.points] == [[300.0 + p] * 6 for p in range(3)]
    (status,) = deserialize(stored["/diagnostics"][1].data, TYPES["/diagnostics"]).status
    assert (status.level, status.values[1].value) == (DiagnosticStatus.WARN[0], "200")
    clocks = [deserialize(m.data, m.type).clock for m in stored["/clock"]]
    assert [c.sec * 1_000_000_000 + c.nanosec for c in clocks] == [k * 5 * MS for k in range(400)]


def test_padded_cdr_from_serialize_message_is_stored_verbatim(tmp_path: Path) -> None:
    # rclpy 7.1.6's serialize_message (rmw_fastrtps) returns up to 8 bytes past the end of the
    # CDR when a message ends in empty 8-byte sequences (here velocity and effort); a raw
    # subscription receives the exact payload. The bag stores what it is given; mcap_ros2,
    # rclpy and puma_bag.deserialize decode it, rosbags' Typestore.deserialize_cdr refuses
    # more than 3 trailing bytes ("CDR message size mismatch").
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
    assert deserialize_message(stored.data, JointState) == msg
    assert deserialize(stored.data, stored.type).position.tolist() == [0.1]


# -- puma_bag.deserialize: rosbags' type store, the same values as rclpy's deserialisation -----

JOINT_STATE = TYPES["/joint_states"]
TRAJECTORY = TYPES["/trajectory"]


def test_a_command_serialised_by_rclpy_decodes_to_its_stamp_and_words() -> None:
    data = serialize_message(command_to_msg(2, CommandWords(1_005_000_000, -731, True)))
    msg = deserialize(data, JOINT_STATE)
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (1, 5_000_000)
    assert msg.name == ["joint2/dac_word", "joint2/arm_reset"]
    assert msg.position.tolist() == [-731.0, 1.0]
    assert msg.velocity.size == 0 and msg.effort.size == 0


def test_rclpy_padding_past_the_message_is_ignored_and_the_exact_payload_decodes_alike() -> None:
    # rclpy 7.1.6 pads a JointState whose velocity and effort are empty by 8 bytes; the exact
    # payload (rosbags' own serialisation, what a raw subscription receives) is 8 bytes shorter.
    msg = JointState(name=["j"], position=[0.25])
    padded = serialize_message(msg)
    exact = bytes(typestore().serialize_cdr(deserialize(padded, JOINT_STATE), JOINT_STATE))
    assert len(padded) - len(exact) == 8
    assert deserialize(exact, JOINT_STATE).position.tolist() == [0.25]
    assert deserialize(padded, JOINT_STATE).position.tolist() == [0.25]


def test_a_long_setpoint_table_decodes_to_the_same_arrays_as_it_was_made_from() -> None:
    # 2001 points, 3 joints: rclpy's buffer runs 8 bytes per point past the CDR (empty effort).
    t = np.arange(2001) * 0.005
    q = np.column_stack([np.sin(t), np.cos(t), t])
    data = serialize_message(trajectory_to_msg(5_000_000, ["joint1", "joint2", "joint3"], t, q, q))
    arrays = trajectory_from_msg(deserialize(data, TRAJECTORY))
    assert arrays.start_ns == 5_000_000
    np.testing.assert_array_equal(arrays.q, q)
    np.testing.assert_array_equal(arrays.qd, q)
    np.testing.assert_array_equal(arrays.t_ns, np.arange(2001) * 5_000_000)
    assert arrays.qdd is None


def test_the_header_stamp_alone_is_read_from_a_message_that_begins_with_a_header() -> None:
    data = serialize_message(_joint_state(401))  # 401 · 5 ms = 2.005 s
    assert header_stamp_ns(data, JOINT_STATE) == 2_005_000_000
    assert header_stamp_ns(serialize_message(_trajectory(0)), TRAJECTORY) == 0
    with pytest.raises(DecodeError, match=r"^rosgraph_msgs/msg/Clock does not begin with a "
                                          r"std_msgs/msg/Header$"):
        header_stamp_ns(serialize_message(_clock(1)), "rosgraph_msgs/msg/Clock")


def test_an_unknown_type_is_refused_naming_it() -> None:
    with pytest.raises(DecodeError, match=r"'puma_msgs/msg/Nope' is not one of ROS 2 Jazzy"):
        deserialize(b"\x00\x01\x00\x00", "puma_msgs/msg/Nope")


def test_bytes_without_a_cdr_encapsulation_header_are_refused() -> None:
    with pytest.raises(DecodeError, match=r"starts with b'js12', not a CDR encapsulation"):
        deserialize(b"js12", JOINT_STATE)


def test_a_message_cut_short_is_refused_with_its_size() -> None:
    data = serialize_message(JointState(name=["joint1"], position=[1.0]))
    with pytest.raises(DecodeError, match=r"^20 bytes do not hold a sensor_msgs/msg/JointState"):
        deserialize(data[:20], JOINT_STATE)


def test_a_string_longer_than_the_bytes_is_refused_as_a_decode_error() -> None:
    data = bytearray(serialize_message(JointState(name=["joint1"])))
    data[12:16] = (1_000_000).to_bytes(4, "little")  # header.frame_id's length
    with pytest.raises(DecodeError, match=r"^\d+ bytes do not hold a sensor_msgs/msg/JointState"):
        deserialize(bytes(data), JOINT_STATE)
