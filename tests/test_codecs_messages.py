"""Message codecs: hardware words in JointState, motor volts, stamps, setpoint tables."""

from __future__ import annotations

import re
from typing import Any

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from puma_msgs_py.codecs.messages import (
    CommandWords,
    SensorWords,
    command_from_msg,
    command_to_msg,
    joint_state_from_msg,
    joint_state_to_msg,
    make_duration,
    make_time,
    motor_volts_from_msg,
    motor_volts_to_msg,
    sensors_from_msg,
    sensors_to_msg,
    trajectory_from_cdr,
    trajectory_from_msg,
    trajectory_to_cdr,
    trajectory_to_msg,
)
from puma_msgs_py.codecs.stamps import (
    exact_seconds_to_ns,
    ns_to_exact_seconds,
    ns_to_sec_nanosec,
    ns_to_step,
    seconds_to_ns,
    stamp_to_ns,
    step_to_ns,
    steps_between,
)
from puma_msgs_py.errors import (
    JointError,
    MessageLayoutError,
    NonFiniteError,
    StampError,
    TrajectoryError,
    WordRangeError,
)
from puma_msgs_py.topics import JOINT_NAMES

H_NS = 5_000_000  # h = 5 ms


def _cdr_round_trip(msg: Any) -> Any:
    """What a subscriber receives: the message serialised and deserialised by rclpy."""
    return deserialize_message(serialize_message(msg), type(msg))


# --- stamps ---------------------------------------------------------------------------------


def test_step_stamps_are_k_times_h_in_integer_nanoseconds() -> None:
    # seconds_to_ns(0.005) = round(5 000 000.000000001) = 5 000 000.
    assert seconds_to_ns(0.005) == H_NS
    assert step_to_ns(1200, H_NS) == 6_000_000_000  # end of the 6 s standard run
    assert ns_to_step(6_000_000_000, H_NS) == 1200
    assert all(ns_to_step(step_to_ns(k, H_NS), H_NS, max_offset_ns=0) == k for k in range(5000))


def test_step_index_rounds_to_nearest_with_ties_up() -> None:
    # k = round(t/h): 7.4999 ms → 1 step, 7.5 ms (tie) → 2, 2.4999 ms → 0.
    assert ns_to_step(7_499_999, H_NS) == 1
    assert ns_to_step(7_500_000, H_NS) == 2
    assert ns_to_step(2_499_999, H_NS) == 0


def test_off_grid_stamp_raises_when_a_tolerance_is_given() -> None:
    assert ns_to_step(10_000_050, H_NS, max_offset_ns=100) == 2
    with pytest.raises(StampError, match=r"\+50 ns from step 2"):
        ns_to_step(10_000_050, H_NS, max_offset_ns=0)


def test_stamp_splits_into_sec_and_nanosec_and_back() -> None:
    assert ns_to_sec_nanosec(6_005_000_000) == (6, 5_000_000)
    time = make_time(6_005_000_000)
    assert (time.sec, time.nanosec) == (6, 5_000_000)
    assert stamp_to_ns(time) == 6_005_000_000
    assert stamp_to_ns(make_duration(999_999_999)) == 999_999_999


@pytest.mark.parametrize("ns", [-1, 2**31 * 1_000_000_000, 1.5])
def test_stamps_outside_builtin_time_raise(ns: Any) -> None:
    with pytest.raises(StampError, match="stamp"):
        make_time(ns)


def test_bad_periods_and_steps_raise() -> None:
    with pytest.raises(StampError, match="period 0 ns"):
        ns_to_step(5, 0)
    with pytest.raises(StampError, match="step -1"):
        step_to_ns(-1, H_NS)
    with pytest.raises(NonFiniteError, match="time nan s"):
        seconds_to_ns(float("nan"))


@pytest.mark.parametrize(("rate_hz", "steps"), [(200.0, 1), (50.0, 4), (40.0, 5), (10.0, 20)])
def test_a_rate_on_the_step_grid_is_a_whole_number_of_steps(rate_hz: float, steps: int) -> None:
    # n = 1/(rate·h): at h = 5 ms, 1/(50 · 0.005) = 4 steps between two /clock messages.
    assert steps_between(rate_hz, H_NS) == steps


@pytest.mark.parametrize(("rate_hz", "reason"), [
    (30.0, "every 6.66667 steps"),  # 1/(30 · 0.005) = 6.67: off the grid
    (400.0, "every 0.5 steps"),  # faster than the steps themselves
    (0.0, "not a finite rate > 0"),
    (float("nan"), "not a finite rate > 0"),
])
def test_a_rate_off_the_step_grid_raises_naming_it(rate_hz: float, reason: str) -> None:
    with pytest.raises(StampError, match=rf"rate {rate_hz!r} Hz .*{reason}"):
        steps_between(rate_hz, H_NS)


# --- board → DSP sensor words ---------------------------------------------------------------


@pytest.mark.parametrize("joint", [1, 2, 3])
def test_sensor_words_round_trip_through_cdr(joint: int) -> None:
    words = SensorWords(
        stamp_ns=step_to_ns(601, H_NS), encoder_count=65535, pot_adc=4095,
        index_pulse=True, armed=False, brake_release=True,
    )
    msg = sensors_to_msg(joint, words)
    assert sensors_from_msg(joint, _cdr_round_trip(msg)) == words


def test_sensor_message_layout_is_named_words_as_exact_integers() -> None:
    msg = sensors_to_msg(2, SensorWords(5_000_000, 12345, 678, False, True, False))
    assert msg.name == [
        "joint2/encoder_count", "joint2/pot_adc", "joint2/index", "joint2/armed",
        "joint2/brake_release",
    ]
    assert list(msg.position) == [12345.0, 678.0, 0.0, 1.0, 0.0]
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (0, 5_000_000)
    assert list(msg.velocity) == [] and list(msg.effort) == []


def test_sensor_message_of_another_joint_is_rejected_naming_the_names() -> None:
    msg = sensors_to_msg(2, SensorWords(0, 1, 2, False, False, False))
    with pytest.raises(MessageLayoutError, match="joint2/encoder_count"):
        sensors_from_msg(1, msg)


@pytest.mark.parametrize(
    ("index", "value", "message"),
    [
        (0, 65536.0, "joint1/encoder_count 65536.0 is outside 0..65535"),
        (0, 10.5, "joint1/encoder_count 10.5 is not an integer"),
        (1, 4096.0, "joint1/pot_adc 4096.0 is outside 0..4095"),
        (2, 2.0, "joint1/index 2.0 is outside 0..1"),
        (3, float("nan"), "joint1/armed nan is not an integer"),
    ],
)
def test_sensor_word_out_of_range_is_rejected_naming_word_and_value(
    index: int, value: float, message: str
) -> None:
    msg = sensors_to_msg(1, SensorWords(0, 1, 2, False, False, False))
    msg.position[index] = value
    with pytest.raises(WordRangeError, match=message):
        sensors_from_msg(1, msg)


def test_sensor_message_with_missing_values_is_rejected() -> None:
    msg = sensors_to_msg(3, SensorWords(0, 1, 2, False, False, False))
    msg.position.pop()
    with pytest.raises(MessageLayoutError, match="4 values, expected 5"):
        sensors_from_msg(3, msg)


def test_the_board_cannot_publish_a_word_the_counter_cannot_hold() -> None:
    with pytest.raises(WordRangeError, match="joint1/encoder_count -1"):
        sensors_to_msg(1, SensorWords(0, -1, 0, False, False, False))


@pytest.mark.parametrize("joint", [0, 4, "joint1", None])
def test_unknown_joint_is_rejected(joint: Any) -> None:
    with pytest.raises(JointError, match="is not one of 1, 2, 3"):
        sensors_to_msg(joint, SensorWords(0, 0, 0, False, False, False))
    with pytest.raises(JointError, match="is not one of 1, 2, 3"):
        command_from_msg(joint, JointState())


# --- DSP → board command words --------------------------------------------------------------


@pytest.mark.parametrize("dac_word", [-2048, -701, 0, 2047])
def test_command_words_round_trip_through_cdr(dac_word: int) -> None:
    words = CommandWords(stamp_ns=step_to_ns(3, H_NS), dac_word=dac_word, arm_reset=True)
    msg = command_to_msg(3, words)
    assert msg.name == ["joint3/dac_word", "joint3/arm_reset"]
    assert list(msg.position) == [float(dac_word), 1.0]
    assert command_from_msg(3, _cdr_round_trip(msg)) == words


def test_command_with_a_dac_word_beyond_12_bits_is_rejected() -> None:
    msg = command_to_msg(1, CommandWords(0, 0, False))
    msg.position[0] = 2048.0
    with pytest.raises(WordRangeError, match=r"joint1/dac_word 2048\.0 is outside -2048\.\.2047"):
        command_from_msg(1, msg)
    with pytest.raises(WordRangeError, match="joint1/dac_word -2049"):
        command_to_msg(1, CommandWords(0, -2049, False))


# --- board → plant motor volts, plant → board ground truth ----------------------------------


def test_motor_volts_travel_in_effort_and_round_trip() -> None:
    volts = (39.98046875, -13.69140625, 0.0)
    msg = motor_volts_to_msg(step_to_ns(7, H_NS), volts)
    assert msg.name == list(JOINT_NAMES)
    assert list(msg.effort) == list(volts) and list(msg.position) == []
    assert motor_volts_from_msg(_cdr_round_trip(msg)) == (35_000_000, volts)


def test_motor_volts_must_be_three_finite_values_for_joint1_to_3() -> None:
    with pytest.raises(MessageLayoutError, match="2 motor voltages"):
        motor_volts_to_msg(0, (1.0, 2.0))
    with pytest.raises(NonFiniteError, match="joint2 nan V"):
        motor_volts_to_msg(0, (1.0, float("nan"), 0.0))
    msg = motor_volts_to_msg(0, (1.0, 2.0, 3.0))
    msg.name = ["joint1", "joint3", "joint2"]
    with pytest.raises(MessageLayoutError, match="do not match the expected"):
        motor_volts_from_msg(msg)


def test_joint_state_round_trips_stamp_names_and_values() -> None:
    q, qd, tau = [0.1, -0.2, 0.3], [1.0, 2.0, 3.0], [0.0, -43.7, 0.06]
    msg = joint_state_to_msg(123_456_789_000, JOINT_NAMES, position=q, velocity=qd, effort=tau)
    decoded = joint_state_from_msg(_cdr_round_trip(msg), expected_names=JOINT_NAMES)
    assert decoded.stamp_ns == 123_456_789_000
    assert decoded.names == JOINT_NAMES
    np.testing.assert_array_equal(decoded.position, q)
    np.testing.assert_array_equal(decoded.velocity, qd)
    np.testing.assert_array_equal(decoded.effort, tau)


def test_joint_state_with_a_field_of_the_wrong_length_is_rejected() -> None:
    with pytest.raises(MessageLayoutError, match="velocity has 2 values for 3 names"):
        joint_state_to_msg(0, JOINT_NAMES, velocity=[1.0, 2.0])
    msg = joint_state_to_msg(0, JOINT_NAMES, position=[1.0, 2.0, 3.0])
    msg.effort.append(1.0)
    with pytest.raises(MessageLayoutError, match="effort has 1 values for 3 names"):
        joint_state_from_msg(msg)


# --- setpoint tables and goals --------------------------------------------------------------


def _table(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    t = np.arange(n) * 0.005
    q = np.column_stack([np.sin(t), -np.sin(2 * t), t**2])
    qd = np.column_stack([np.cos(t), -2 * np.cos(2 * t), 2 * t])
    qdd = np.column_stack([-np.sin(t), 4 * np.sin(2 * t), np.full(n, 2.0)])
    return t, q, qd, qdd


def _from_rclpy_bytes(msg: Any, **kwargs: Any) -> Any:
    """Decode a typed message as a raw subscriber does: rclpy's CDR bytes, column-wise."""
    return trajectory_from_cdr(serialize_message(msg), **kwargs)


#: The two decoders of a received table; both must accept and refuse alike.
DECODERS = [pytest.param(trajectory_from_msg, id="typed"),
            pytest.param(_from_rclpy_bytes, id="cdr")]


def _typed_via_rclpy(*args: Any) -> Any:
    return _cdr_round_trip(trajectory_to_msg(*args))


def _cdr_via_rclpy(*args: Any) -> Any:
    return deserialize_message(trajectory_to_cdr(*args), JointTrajectory)


@pytest.mark.parametrize("encode", [_typed_via_rclpy, _cdr_via_rclpy], ids=["typed", "cdr"])
@pytest.mark.parametrize("decode", DECODERS)
def test_setpoint_table_round_trips_with_exact_step_times(encode: Any, decode: Any) -> None:
    # A 6 s move at h = 5 ms: 1200 points, time_from_start = k · 5 000 000 ns exactly. Either
    # encoder's bytes are a JointTrajectory to rclpy, and either decoder gets the table back.
    t, q, qd, qdd = _table(1200)
    msg = encode(step_to_ns(40, H_NS), JOINT_NAMES, t, q, qd, qdd)
    decoded = decode(msg, expected_joints=JOINT_NAMES)
    assert decoded.start_ns == 200_000_000
    assert decoded.joint_names == JOINT_NAMES
    np.testing.assert_array_equal(decoded.t_ns, np.arange(1200) * H_NS)
    np.testing.assert_allclose(decoded.t, t, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(decoded.q, q)
    assert decoded.qd is not None and decoded.qdd is not None
    np.testing.assert_array_equal(decoded.qd, qd)
    np.testing.assert_array_equal(decoded.qdd, qdd)


@pytest.mark.parametrize("decode", DECODERS)
def test_knots_without_velocities_decode_to_none(decode: Any) -> None:
    msg = trajectory_to_msg(0, JOINT_NAMES, [0.0, 1.0, 3.0, 4.0], np.zeros((4, 3)))
    assert all(len(p.velocities) == 0 for p in msg.points)
    decoded = decode(msg)
    assert decoded.qd is None and decoded.qdd is None
    np.testing.assert_array_equal(decoded.t_ns, [0, 1_000_000_000, 3_000_000_000, 4_000_000_000])


ENCODERS = [pytest.param(trajectory_to_msg, id="typed"),
            pytest.param(trajectory_to_cdr, id="cdr")]


@pytest.mark.parametrize("encode", ENCODERS)
def test_times_that_do_not_increase_are_rejected_naming_the_points(encode: Any) -> None:
    with pytest.raises(TrajectoryError, match="Time between points 1 and 2 is not strictly"):
        encode(0, JOINT_NAMES, [0.0, 0.5, 0.5], np.zeros((3, 3)))
    # Two times 0.1 ns apart collapse to the same nanosecond: also not increasing.
    with pytest.raises(TrajectoryError, match="Time between points 0 and 1"):
        encode(0, JOINT_NAMES, [1.0, 1.0 + 1e-10], np.zeros((2, 3)))
    with pytest.raises(TrajectoryError, match="point 0 is negative"):
        encode(0, JOINT_NAMES, [-0.005, 0.0], np.zeros((2, 3)))


@pytest.mark.parametrize("decode", DECODERS)
def test_received_times_that_do_not_increase_are_rejected(decode: Any) -> None:
    msg = trajectory_to_msg(0, JOINT_NAMES, [0.0, 0.005, 0.01], np.zeros((3, 3)))
    msg.points[2].time_from_start = make_duration(5_000_000)
    with pytest.raises(TrajectoryError, match="Time between points 1 and 2 is not strictly"):
        decode(msg)


@pytest.mark.parametrize("decode", DECODERS)
def test_received_values_that_are_not_finite_are_rejected_naming_the_point(decode: Any) -> None:
    msg = trajectory_to_msg(0, JOINT_NAMES, [0.0, 0.005], np.zeros((2, 3)), np.zeros((2, 3)))
    msg.points[1].velocities[2] = np.nan
    with pytest.raises(TrajectoryError, match="velocity of joint3 at point 1 is nan"):
        decode(msg)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"q": np.zeros((2, 2))}, r"position has shape \(2, 2\), expected \(2, 3\)"),
        ({"qd": np.zeros((3, 3))}, r"velocity has shape \(3, 3\)"),
        ({"q": [[0, 0, 0], [0, np.nan, 0]]}, "position of joint2 at point 1 is nan"),
        ({"qdd": [[0, 0, np.inf], [0, 0, 0]]}, "acceleration of joint3 at point 0 is inf"),
        ({"joint_names": ["joint1", "joint1", "joint3"]}, "not unique"),
        ({"joint_names": []}, "no joint names"),
        ({"t": [0.0, np.nan]}, "time_from_start nan s"),
    ],
)
@pytest.mark.parametrize("encode", ENCODERS)
def test_malformed_tables_are_rejected_naming_the_fault(
    kwargs: dict[str, Any], message: str, encode: Any
) -> None:
    args: dict[str, Any] = {"joint_names": JOINT_NAMES, "t": [0.0, 0.005], "q": np.zeros((2, 3))}
    args.update(kwargs)
    with pytest.raises(TrajectoryError, match=message):
        encode(0, **args)


@pytest.mark.parametrize("decode", DECODERS)
def test_received_trajectory_for_other_joints_is_rejected(decode: Any) -> None:
    msg = trajectory_to_msg(0, ["joint1", "joint2"], [0.0], np.zeros((1, 2)))
    with pytest.raises(TrajectoryError, match="don't match the expected"):
        decode(msg, expected_joints=JOINT_NAMES)


@pytest.mark.parametrize("decode", DECODERS)
def test_received_trajectory_with_velocities_on_some_points_only_is_rejected(decode: Any) -> None:
    msg = trajectory_to_msg(0, JOINT_NAMES, [0.0, 0.005], np.zeros((2, 3)), np.zeros((2, 3)))
    msg.points[1].velocities = msg.points[1].velocities[:0]
    with pytest.raises(TrajectoryError, match="point 1 has 0 velocities for 3 joints"):
        decode(msg)


@pytest.mark.parametrize("decode", DECODERS)
def test_received_trajectory_without_points_is_rejected(decode: Any) -> None:
    msg = JointTrajectory(joint_names=list(JOINT_NAMES))
    with pytest.raises(TrajectoryError, match="no points"):
        decode(msg)
    msg.points = [JointTrajectoryPoint(positions=[0.0, 0.0])]
    with pytest.raises(TrajectoryError, match="point 0 has 2 positions for 3 joints"):
        decode(msg)


@pytest.mark.parametrize("ns", [0, 1, 5_000_000, -1_000_000_005, 1_798_194_492_739_987_600])
def test_exact_seconds_text_carries_every_nanosecond_both_ways(ns: int) -> None:
    text = ns_to_exact_seconds(ns)
    assert len(text.partition(".")[2]) == 9
    assert exact_seconds_to_ns(text) == ns


@pytest.mark.parametrize("text", ["", "1.0000000001", "1e3", "nan", "1.2.3", "--1", " 1"])
def test_a_text_that_is_not_decimal_seconds_is_refused_naming_it(text: str) -> None:
    with pytest.raises(StampError, match=re.escape(repr(text))):
        exact_seconds_to_ns(text)
