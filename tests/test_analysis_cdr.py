"""CDR decoding without rclpy (rosbags): the same values as rclpy's own deserialisation, for
exact payloads (a raw subscription's) and for rclpy's padded serialize_message output."""

from __future__ import annotations

import numpy as np
import pytest
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState

from puma_analysis.cdr import DecodeError, decode, typestore
from puma_msgs_py.codecs.messages import (
    CommandWords,
    command_to_msg,
    trajectory_from_msg,
    trajectory_to_msg,
)

JOINT_STATE = "sensor_msgs/msg/JointState"
TRAJECTORY = "trajectory_msgs/msg/JointTrajectory"


def test_a_command_serialised_by_rclpy_decodes_to_its_stamp_and_words() -> None:
    data = serialize_message(command_to_msg(2, CommandWords(1_005_000_000, -731, True)))
    msg = decode(data, JOINT_STATE)
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (1, 5_000_000)
    assert msg.name == ["joint2/dac_word", "joint2/arm_reset"]
    assert msg.position.tolist() == [-731.0, 1.0]
    assert msg.velocity.size == 0 and msg.effort.size == 0


def test_rclpy_padding_past_the_message_is_ignored_and_the_exact_payload_decodes_alike() -> None:
    # rclpy 7.1.6 pads a JointState whose velocity and effort are empty by 8 bytes; the exact
    # payload (rosbags' own serialisation, what a raw subscription receives) is 8 bytes shorter.
    msg = JointState(name=["j"], position=[0.25])
    padded = serialize_message(msg)
    store = typestore()
    exact = bytes(store.serialize_cdr(decode(padded, JOINT_STATE), JOINT_STATE))
    assert len(padded) - len(exact) == 8
    assert decode(exact, JOINT_STATE).position.tolist() == [0.25]
    assert decode(padded, JOINT_STATE).position.tolist() == [0.25]


def test_a_long_setpoint_table_decodes_to_the_same_arrays_as_it_was_made_from() -> None:
    # 2001 points, 3 joints: rclpy's buffer runs 8 bytes per point past the CDR (empty effort).
    t = np.arange(2001) * 0.005
    q = np.column_stack([np.sin(t), np.cos(t), t])
    data = serialize_message(trajectory_to_msg(5_000_000, ["joint1", "joint2", "joint3"], t, q, q))
    arrays = trajectory_from_msg(decode(data, TRAJECTORY))
    assert arrays.start_ns == 5_000_000
    np.testing.assert_array_equal(arrays.q, q)
    np.testing.assert_array_equal(arrays.t_ns, np.arange(2001) * 5_000_000)
    assert arrays.qdd is None


def test_an_unknown_type_is_refused_naming_it() -> None:
    with pytest.raises(DecodeError, match=r"'puma_msgs/msg/Nope' is not one of ROS 2 Jazzy"):
        decode(b"\x00\x01\x00\x00", "puma_msgs/msg/Nope")


def test_bytes_without_a_cdr_encapsulation_header_are_refused() -> None:
    with pytest.raises(DecodeError, match=r"starts with b'js12', not a CDR encapsulation"):
        decode(b"js12", JOINT_STATE)


def test_a_message_cut_short_is_refused_with_its_size() -> None:
    data = serialize_message(JointState(name=["joint1"], position=[1.0]))
    with pytest.raises(DecodeError, match=r"^20 bytes do not hold a sensor_msgs/msg/JointState"):
        decode(data[:20], JOINT_STATE)
