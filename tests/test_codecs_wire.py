"""The loop messages as CDR bytes (puma_msgs_py.codecs.wire and the *_cdr codecs).

rclpy's own serialiser is the oracle: every byte string written here must deserialise with
rclpy to the message meant, and every byte string rclpy writes must decode here to its values,
whatever the layout (the fast path of a topic's layout or the general reader).
"""

from __future__ import annotations

import struct
from typing import Any

import pytest
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.typesys import Stores, get_typestore
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from puma_msgs_py.codecs.messages import (
    CommandWords,
    SensorWords,
    command_from_cdr,
    command_from_msg,
    command_to_cdr,
    command_to_msg,
    joint_state_to_msg,
    joint_states_from_cdr,
    joint_states_to_cdr,
    motor_volts_from_cdr,
    motor_volts_from_msg,
    motor_volts_to_cdr,
    sensors_from_cdr,
    sensors_from_msg,
    sensors_to_cdr,
    sensors_to_msg,
)
from puma_msgs_py.codecs.wire import (
    JointStateCodec,
    JointStateFields,
    clock_to_cdr,
    joint_state_from_cdr,
    joint_state_to_cdr,
    stamp_from_cdr,
)
from puma_msgs_py.errors import ContractError, MessageLayoutError
from puma_msgs_py.topics import JOINT_NAMES

JOINT_STATE = "sensor_msgs/msg/JointState"

LAYOUTS = [
    # (stamp ns, names, position, velocity, effort): the loop's four layouts and odd ones
    (5_000_000, JOINT_NAMES, (0.1, -0.2, 0.3), (1.0, 2.0, -3.0), (4.0, 5.0, 6.5)),
    (1_234_567_891, tuple(f"joint1/{w}" for w in ("encoder_count", "pot_adc", "index",
                                                   "armed", "brake_release")),
     (65535.0, 4095.0, 1.0, 0.0, 1.0), (), ()),
    (6_000_000_000, ("joint2/dac_word", "joint2/arm_reset"), (-2048.0, 1.0), (), ()),
    (0, JOINT_NAMES, (), (), (40.0, -40.0, 0.0)),
    (7, (), (), (), ()),
    (9, ("é", "a_much_longer_name_than_the_others"), (1.0, 2.0), (3.0, 4.0), ()),
]


def _typed(stamp_ns: int, names: Any, position: Any, velocity: Any, effort: Any) -> Any:
    msg = JointState()
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
    msg.name, msg.position, msg.velocity, msg.effort = (
        list(names), list(position), list(velocity), list(effort))
    return msg


def _lengths(layout: Any) -> tuple[int, int, int]:
    return len(layout[2]), len(layout[3]), len(layout[4])


def _values(msg: Any) -> tuple[Any, ...]:
    stamp = msg.header.stamp
    return (stamp.sec * 1_000_000_000 + stamp.nanosec, tuple(msg.name), tuple(msg.position),
            tuple(msg.velocity), tuple(msg.effort))


@pytest.mark.parametrize("layout", LAYOUTS, ids=lambda c: f"{len(c[1])}names")
def test_our_bytes_deserialise_with_rclpy_to_the_same_message(layout: Any) -> None:
    assert _values(deserialize_message(joint_state_to_cdr(*layout), JointState)) == layout
    codec = JointStateCodec(layout[1], _lengths(layout))
    assert codec.encode(layout[0], *layout[2:]) == joint_state_to_cdr(*layout)


@pytest.mark.parametrize("layout", LAYOUTS, ids=lambda c: f"{len(c[1])}names")
def test_rclpy_bytes_decode_to_their_values_on_every_path(layout: Any) -> None:
    data = serialize_message(_typed(*layout))
    assert joint_state_from_cdr(data) == JointStateFields(*layout)
    same = JointStateCodec(layout[1], _lengths(layout))  # fast path
    other = JointStateCodec(("x",), (1, 0, 0))  # another layout: the general reader
    assert same.decode(data) == other.decode(data) == JointStateFields(*layout)


def test_big_endian_cdr_from_another_writer_decodes_too() -> None:
    # rosbags writes either byte order; header 00 00 = big-endian CDR.
    store = get_typestore(Stores.ROS2_JAZZY)
    msg = store.deserialize_cdr(joint_state_to_cdr(*LAYOUTS[0]), JOINT_STATE)
    data = store.serialize_cdr(msg, JOINT_STATE, little_endian=False)
    assert bytes(data[:2]) == b"\x00\x00"
    assert JointStateCodec(JOINT_NAMES, (3, 3, 3)).decode(data) == JointStateFields(*LAYOUTS[0])


def test_a_field_the_layout_does_not_expect_goes_to_the_general_reader() -> None:
    # Same names, a velocity field the volts layout (0, 0, 3) lacks: the counts differ.
    layout = (5_000_000, JOINT_NAMES, (), (1.0, 2.0, 3.0), (4.0, 5.0, 6.0))
    decoded = JointStateCodec(JOINT_NAMES, (0, 0, 3)).decode(joint_state_to_cdr(*layout))
    assert decoded == JointStateFields(*layout)


def test_cut_short_bytes_are_refused_naming_where_they_end() -> None:
    data = joint_state_to_cdr(*LAYOUTS[0])
    with pytest.raises(MessageLayoutError, match=r"end at 60 bytes, inside its"):
        JointStateCodec(JOINT_NAMES, (3, 3, 3)).decode(data[:60])


def test_bytes_without_a_cdr_header_are_refused() -> None:
    with pytest.raises(MessageLayoutError, match="not a CDR encapsulation header"):
        joint_state_from_cdr(b"\x07\x01\x00\x00" + bytes(40))
    with pytest.raises(MessageLayoutError, match="do not begin with a CDR header and a stamp"):
        stamp_from_cdr(b"\x00\x01")


def test_a_name_count_beyond_the_message_is_refused_not_allocated() -> None:
    data = bytearray(joint_state_to_cdr(*LAYOUTS[0]))
    # body (after the 4-byte header): stamp 0..8, frame_id "" = length 1 at 8, NUL at 12,
    # padding to 16, the name count at 16..20, i.e. bytes 20..24
    data[20:24] = (10**9).to_bytes(4, "little")
    with pytest.raises(MessageLayoutError, match="name count 1000000000 exceeds"):
        joint_state_from_cdr(bytes(data))


def test_clock_bytes_are_rosgraph_clock() -> None:
    # 12.345000007 s = 12 s + 345 000 007 ns
    msg = deserialize_message(clock_to_cdr(12_345_000_007), Clock)
    assert (msg.clock.sec, msg.clock.nanosec) == (12, 345_000_007)
    typed = Clock()
    typed.clock.sec, typed.clock.nanosec = 3, 5_000_000
    assert stamp_from_cdr(serialize_message(typed)) == 3_005_000_000


def test_the_leading_stamp_of_a_joint_state_is_its_header_stamp() -> None:
    # JointState begins with std_msgs/Header, whose first field is the stamp, as in Clock.
    msg = JointState()
    msg.header.stamp.sec, msg.header.stamp.nanosec = 7, 25_000_000
    msg.name, msg.position = ["joint1"], [0.5]
    assert stamp_from_cdr(serialize_message(msg)) == 7_025_000_000


# --- the contract's codecs: the CDR path checks as the typed one does -----------------------

SENSORS = SensorWords(1_005_000_000, 65535, 4095, True, False, True)
COMMAND = CommandWords(1_005_000_000, -731, True)


def test_each_loop_message_reads_back_what_was_written() -> None:
    assert sensors_from_cdr(2, sensors_to_cdr(2, SENSORS)) == SENSORS
    assert command_from_cdr(3, command_to_cdr(3, COMMAND)) == COMMAND
    assert motor_volts_from_cdr(motor_volts_to_cdr(5, (1.5, -2.0, 40.0))) == (
        5, (1.5, -2.0, 40.0))
    state = joint_states_from_cdr(joint_states_to_cdr(5, (0.1, 0.2, 0.3), (1, 2, 3), (4, 5, 6)))
    assert state.stamp_ns == 5 and state.position.tolist() == [0.1, 0.2, 0.3]
    assert state.effort.tolist() == [4.0, 5.0, 6.0]


def test_the_cdr_bytes_are_the_typed_message_serialised() -> None:
    assert deserialize_message(sensors_to_cdr(1, SENSORS), JointState) == sensors_to_msg(1, SENSORS)
    assert deserialize_message(command_to_cdr(2, COMMAND), JointState) == command_to_msg(2, COMMAND)
    assert deserialize_message(motor_volts_to_cdr(5, (1.0, 2.0, 3.0)), JointState) == (
        joint_state_to_msg(5, JOINT_NAMES, effort=(1.0, 2.0, 3.0)))


BAD = [
    # (decode of typed, decode of CDR, the message): each fault refused by both with one sentence
    (lambda m: sensors_from_msg(1, m), lambda d: sensors_from_cdr(1, d),
     sensors_to_msg(2, SensorWords(5, 0, 0, False, False, False))),  # another joint's names
    (lambda m: sensors_from_msg(1, m), lambda d: sensors_from_cdr(1, d),
     _typed(5, [f"joint1/{w}" for w in ("encoder_count", "pot_adc", "index", "armed",
                                         "brake_release")], (70000.0, 0, 0, 0, 0), (), ())),
    (lambda m: command_from_msg(2, m), lambda d: command_from_cdr(2, d),
     _typed(5, ["joint2/dac_word", "joint2/arm_reset"], (0.5, 0.0), (), ())),
    (lambda m: command_from_msg(2, m), lambda d: command_from_cdr(2, d),
     _typed(5, ["joint2/dac_word", "joint2/arm_reset"], (1.0,), (), ())),
    (motor_volts_from_msg, motor_volts_from_cdr,
     _typed(5, list(JOINT_NAMES), (), (), (float("nan"), 0.0, 0.0))),
    (motor_volts_from_msg, motor_volts_from_cdr, _typed(5, ["a", "b", "c"], (), (), (0, 0, 0))),
]


@pytest.mark.parametrize(("typed", "raw", "msg"), BAD)
def test_bad_input_gets_the_same_sentence_from_bytes_as_from_a_message(
    typed: Any, raw: Any, msg: Any
) -> None:
    with pytest.raises(ContractError) as from_msg:
        typed(msg)
    with pytest.raises(type(from_msg.value)) as from_bytes:
        raw(serialize_message(msg))
    assert str(from_bytes.value) == str(from_msg.value)


def test_joint_states_with_other_names_are_refused() -> None:
    data = serialize_message(_typed(5, ["a", "b", "c"], (0, 0, 0), (), ()))
    with pytest.raises(MessageLayoutError, match=r"names \['a', 'b', 'c'\] do not match"):
        joint_states_from_cdr(data)


def test_a_codec_given_other_field_lengths_still_writes_a_valid_message() -> None:
    # The volts layout (0, 0, 3) asked to write positions and velocities: the general packer.
    codec = JointStateCodec(JOINT_NAMES, (0, 0, 3))
    data = codec.encode(5, (1.0, 2.0, 3.0), (4.0, 5.0, 6.0))
    assert data == joint_state_to_cdr(5, JOINT_NAMES, (1.0, 2.0, 3.0), (4.0, 5.0, 6.0))
    assert codec.decode(data) == JointStateFields(
        5, JOINT_NAMES, (1.0, 2.0, 3.0), (4.0, 5.0, 6.0), ())


def test_an_empty_string_sent_as_length_zero_reads_as_empty() -> None:
    # Some CDR writers send "" as length 0 (no NUL): header, stamp 3 s + 7 ns, frame_id
    # length 0, no names, three empty sequences.
    data = b"\x00\x01\x00\x00" + struct.pack("<iIIIIII", 3, 7, 0, 0, 0, 0, 0)
    assert joint_state_from_cdr(data) == JointStateFields(3_000_000_007, (), (), (), ())
