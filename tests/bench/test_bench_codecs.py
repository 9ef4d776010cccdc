"""Cost per call of the codecs on the 200 Hz path (report only: no timing asserts).

``make bench`` (or ``pytest tests/bench --benchmark-enable --benchmark-only``) prints the
median per call; in the normal suite each runs once as a smoke test.

Each hand-written CDR codec the loop's nodes use on their raw publishers and subscriptions
(:mod:`puma_msgs_py.codecs.wire`, :mod:`puma_msgs_py.codecs.trajectory_cdr`) is timed beside
what a typed publisher or subscription does instead, in the same benchmark group: build the
message object and ``serialize_message`` it, or ``deserialize_message`` the bytes and decode the
object. Both sides give the same bytes or the same values (asserted).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from pytest_benchmark.fixture import BenchmarkFixture
from rclpy.serialization import deserialize_message, serialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory

from bench_figures import describe
from puma_msgs_py.codecs.dac_adc import DacSpec, dac_word_to_volts, volts_to_dac_word
from puma_msgs_py.codecs.encoder import (
    CountUnwrapper,
    EncoderSpec,
    count_to_joint_angle,
    joint_angle_to_word,
)
from puma_msgs_py.codecs.messages import (
    CommandWords,
    SensorWords,
    command_from_cdr,
    command_from_msg,
    command_to_cdr,
    command_to_msg,
    joint_state_from_msg,
    joint_state_to_msg,
    joint_states_from_cdr,
    joint_states_to_cdr,
    make_time,
    motor_volts_from_cdr,
    motor_volts_from_msg,
    motor_volts_to_cdr,
    motor_volts_to_msg,
    sensors_from_cdr,
    sensors_from_msg,
    sensors_to_cdr,
    sensors_to_msg,
    trajectory_from_cdr,
    trajectory_from_msg,
    trajectory_to_cdr,
    trajectory_to_msg,
)
from puma_msgs_py.codecs.stamps import stamp_to_ns
from puma_msgs_py.codecs.wire import clock_to_cdr, stamp_from_cdr
from puma_msgs_py.topics import JOINT_NAMES

ENCODER = EncoderSpec(states_per_rev=800, gear_ratio=107.815)
DAC = DacSpec()


def test_bench_count_to_joint_angle(benchmark: BenchmarkFixture) -> None:
    # count 12 345 on joint 2 = 12 345 · 7.2847e-5 rad = 0.89930 rad
    q = benchmark(count_to_joint_angle, 12345, ENCODER, 0.0)
    assert abs(q - 12345 * ENCODER.rad_per_count) < 1e-15


def test_bench_word_to_joint_angle_with_unwrap(benchmark: BenchmarkFixture) -> None:
    # The DSP's whole measurement path: counter word → unwrapped count → joint angle.
    unwrapper = CountUnwrapper()

    def measure(word: int) -> float:
        return count_to_joint_angle(unwrapper.update(word), ENCODER, 0.25)

    q = benchmark(measure, 65535)  # word 65535 next to count 0 or −1 → count −1
    assert q == 0.25 - ENCODER.rad_per_count


def test_bench_volts_to_dac_word(benchmark: BenchmarkFixture) -> None:
    # −13.69 V / 19.53125 mV = −700.93 → −701
    assert benchmark(volts_to_dac_word, -13.69, DAC) == -701


def test_bench_dac_word_to_volts(benchmark: BenchmarkFixture) -> None:
    assert benchmark(dac_word_to_volts, -701, DAC) == -13.69140625


def test_bench_joint_angle_to_word(benchmark: BenchmarkFixture) -> None:
    # The board's side: −0.5 rad on joint 2 = −6863.8 counts → −6864 → word 58 672.
    assert benchmark(joint_angle_to_word, -0.5, ENCODER, 0.0) == 65536 - 6864


# -- CDR on the loop's topics: the hand codec against rclpy's typed path ---------------------

SENSORS = SensorWords(5_000_000, 65535, 2048, False, True, True)
COMMAND = CommandWords(5_000_000, -701, False)
VOLTS = (1.5, -13.69140625, 40.0)
STATE = ((0.1, -0.2, 0.3), (1.0, 2.0, 3.0), (4.0, 5.0, 6.0))
STAMP_NS = 12_345_000_007


def _joint_states_msg(stamp_ns: int) -> Any:
    return joint_state_to_msg(stamp_ns, JOINT_NAMES, *STATE)


def _clock_msg(stamp_ns: int) -> Any:
    return Clock(clock=make_time(stamp_ns))


#: (what, who, the hand encoder, the typed message builder, its argument)
ENCODERS: list[tuple[str, str, Callable[[Any], bytes], Callable[[Any], Any], Any]] = [
    ("sensors", "board", lambda w: sensors_to_cdr(2, w), lambda w: sensors_to_msg(2, w),
     SENSORS),
    ("command", "DSP", lambda w: command_to_cdr(2, w), lambda w: command_to_msg(2, w),
     COMMAND),
    ("motor volts", "board", lambda v: motor_volts_to_cdr(5_000_000, v),
     lambda v: motor_volts_to_msg(5_000_000, v), VOLTS),
    ("joint states", "plant", lambda ns: joint_states_to_cdr(ns, *STATE), _joint_states_msg,
     5_000_000),
    ("clock", "plant", clock_to_cdr, _clock_msg, STAMP_NS),
]

#: (what, who, the hand decoder, the typed message's decoder, the message type)
DECODERS: list[tuple[str, str, Callable[[bytes], Any], Callable[[Any], Any], Any]] = [
    ("sensors", "DSP", lambda d: sensors_from_cdr(2, d), lambda m: sensors_from_msg(2, m),
     JointState),
    ("command", "board", lambda d: command_from_cdr(2, d), lambda m: command_from_msg(2, m),
     JointState),
    ("motor volts", "plant", motor_volts_from_cdr, motor_volts_from_msg, JointState),
    ("joint states", "board", joint_states_from_cdr,
     lambda m: joint_state_from_msg(m, JOINT_NAMES), JointState),
    ("stamp", "recorder", stamp_from_cdr, lambda m: stamp_to_ns(m.header.stamp), JointState),
]

_SAMPLE_CDR = {
    "sensors": sensors_to_cdr(2, SENSORS),
    "command": command_to_cdr(2, COMMAND),
    "motor volts": motor_volts_to_cdr(5_000_000, VOLTS),
    "joint states": joint_states_to_cdr(5_000_000, *STATE),
    "stamp": joint_states_to_cdr(STAMP_NS, *STATE),
}


def _same(a: Any, b: Any) -> bool:
    """Equal values, numpy arrays compared element by element."""
    if isinstance(a, tuple) and isinstance(b, tuple):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return bool(np.array_equal(a, b))
    return bool(a == b)


@pytest.mark.parametrize("path", ["cdr", "rclpy"])
@pytest.mark.parametrize(("what", "who", "hand", "typed", "value"), ENCODERS,
                         ids=[e[0].replace(" ", "_") for e in ENCODERS])
def test_bench_encode(
    benchmark: BenchmarkFixture, path: str, what: str, who: str,
    hand: Callable[[Any], bytes], typed: Callable[[Any], Any], value: Any,
) -> None:
    # cdr: the raw publisher's bytes; rclpy: what a typed publish does (message, then CDR).
    benchmark.group = f"{what} → CDR ({who})"
    describe(benchmark, f"{what} → CDR ({who}): " + (
        "hand codec" if path == "cdr" else "message + serialize_message"))
    expected = hand(value)
    if path == "cdr":
        assert benchmark(hand, value) == expected
    else:
        data = benchmark(lambda v: serialize_message(typed(v)), value)
        assert deserialize_message(data, type(typed(value))) == deserialize_message(
            expected, type(typed(value)))


@pytest.mark.parametrize("path", ["cdr", "rclpy"])
@pytest.mark.parametrize(("what", "who", "hand", "typed", "msg_type"), DECODERS,
                         ids=[d[0].replace(" ", "_") for d in DECODERS])
def test_bench_decode(
    benchmark: BenchmarkFixture, path: str, what: str, who: str,
    hand: Callable[[bytes], Any], typed: Callable[[Any], Any], msg_type: Any,
) -> None:
    # cdr: a raw subscription's bytes decoded here; rclpy: a typed subscription's message
    # (deserialize_message) decoded from its fields.
    benchmark.group = f"CDR → {what} ({who})"
    describe(benchmark, f"CDR → {what} ({who}): " + (
        "hand codec" if path == "cdr" else "deserialize_message + message decode"))
    data = _SAMPLE_CDR[what]
    expected = hand(data)
    if path == "cdr":
        assert _same(benchmark(hand, data), expected)
    else:
        assert _same(benchmark(lambda d: typed(deserialize_message(d, msg_type)), data), expected)


# -- the setpoint download: a minute's table (12 001 points at h = 5 ms) ---------------------

T = np.arange(12_001) * 0.005
Q = np.column_stack([np.sin(T), np.cos(T), T])
TABLE_CDR = trajectory_to_cdr(0, JOINT_NAMES, T, Q, Q, Q)


@pytest.mark.parametrize("path", ["cdr", "rclpy"])
def test_bench_setpoints_encode(benchmark: BenchmarkFixture, path: str) -> None:
    # The upper node's download: column-wise bytes, or the typed message serialised.
    benchmark.group = "setpoints → CDR (upper)"
    describe(benchmark, "12 001 setpoints → CDR (upper): " + (
        "hand codec" if path == "cdr" else "message + serialize_message"))
    if path == "cdr":
        assert benchmark(trajectory_to_cdr, 0, JOINT_NAMES, T, Q, Q, Q) == TABLE_CDR
    else:
        data = benchmark(lambda: serialize_message(trajectory_to_msg(0, JOINT_NAMES, T, Q, Q, Q)))
        assert deserialize_message(data, JointTrajectory) == deserialize_message(
            TABLE_CDR, JointTrajectory)


@pytest.mark.parametrize("path", ["cdr", "rclpy"])
def test_bench_setpoints_decode(benchmark: BenchmarkFixture, path: str) -> None:
    # Each DSP's take of the download, on the thread that runs its 200 Hz loop.
    benchmark.group = "CDR → setpoints (DSP)"
    describe(benchmark, "CDR → 12 001 setpoints (DSP): " + (
        "hand codec" if path == "cdr" else "deserialize_message + message decode"))
    if path == "cdr":
        arrays = benchmark(trajectory_from_cdr, TABLE_CDR)
    else:
        arrays = benchmark(
            lambda d: trajectory_from_msg(deserialize_message(d, JointTrajectory)), TABLE_CDR
        )
    np.testing.assert_array_equal(arrays.q, Q)
    np.testing.assert_array_equal(arrays.t_ns, np.arange(12_001) * 5_000_000)
