"""Messages ↔ plain values: JointState hardware words, motor volts, setpoint tables.

Imports the standard message classes (sensor_msgs, trajectory_msgs, builtin_interfaces), never
an rclpy node. Every decode checks the layout the contract fixes (names in order, field
lengths, integer words in range) and raises a :class:`~puma_msgs_py.errors.ContractError`
subclass naming the fault; a node catches it, drops the sample and reports it.

Hardware words (thesis §8.2) travel in ``sensor_msgs/JointState``: ``name`` names each word
(``joint{j}/encoder_count`` …), ``position`` holds its value as an exact integer in float64,
``header.stamp`` = the step's time. Motor volts travel in ``effort`` (names ``joint1..3``).
"""

from __future__ import annotations

import math
from array import array
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt
from builtin_interfaces.msg import Duration, Time
from sensor_msgs.msg import JointState
from std_msgs.msg import Header
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from puma_msgs_py.codecs import trajectory_cdr
from puma_msgs_py.codecs._words import as_word
from puma_msgs_py.codecs.dac_adc import ADC_BITS, DAC_BITS
from puma_msgs_py.codecs.encoder import ENCODER_BITS
from puma_msgs_py.codecs.stamps import NS_PER_S, ns_to_sec_nanosec, stamp_to_ns
from puma_msgs_py.codecs.trajectory_cdr import (
    POINT_FIELDS,
    Ragged,
    TrajectoryFields,
    trajectory_fields_from_cdr,
)
from puma_msgs_py.codecs.wire import JointStateCodec, JointStateFields
from puma_msgs_py.errors import JointError, MessageLayoutError, NonFiniteError, TrajectoryError
from puma_msgs_py.topics import JOINT_NAMES, JOINTS, command_word_names, sensor_word_names

_ENCODER_MAX = (1 << ENCODER_BITS) - 1
_ADC_MAX = (1 << ADC_BITS) - 1
_DAC_MIN = -(1 << (DAC_BITS - 1))
_DAC_MAX = (1 << (DAC_BITS - 1)) - 1
_SENSOR_NAMES = {j: sensor_word_names(j) for j in JOINTS}
_COMMAND_NAMES = {j: command_word_names(j) for j in JOINTS}


# --- stamps ---------------------------------------------------------------------------------


def make_time(ns: int) -> Any:
    """``builtin_interfaces/Time`` for ``ns`` nanoseconds (0 … int32 seconds)."""
    sec, nanosec = ns_to_sec_nanosec(ns)
    return Time(sec=sec, nanosec=nanosec)


def make_duration(ns: int) -> Any:
    """``builtin_interfaces/Duration`` for a non-negative ``ns`` nanoseconds."""
    sec, nanosec = ns_to_sec_nanosec(ns)
    return Duration(sec=sec, nanosec=nanosec)


def make_header(stamp_ns: int, frame_id: str = "") -> Any:
    """``std_msgs/Header`` stamped ``stamp_ns``."""
    return Header(stamp=make_time(stamp_ns), frame_id=frame_id)


# --- JointState, generic --------------------------------------------------------------------


class JointStateArrays(NamedTuple):
    """A decoded JointState: stamp (ns), names, and the three value arrays (empty if absent)."""

    stamp_ns: int
    names: tuple[str, ...]
    position: npt.NDArray[np.float64]
    velocity: npt.NDArray[np.float64]
    effort: npt.NDArray[np.float64]


def _float_array(
    values: Sequence[float] | npt.NDArray[np.float64], field: str, n: int
) -> array[float]:
    data = array("d", values)
    if data and len(data) != n:
        raise MessageLayoutError(f"{field} has {len(data)} values for {n} names")
    return data


def joint_state_to_msg(
    stamp_ns: int,
    names: Sequence[str],
    position: Sequence[float] | npt.NDArray[np.float64] = (),
    velocity: Sequence[float] | npt.NDArray[np.float64] = (),
    effort: Sequence[float] | npt.NDArray[np.float64] = (),
) -> Any:
    """``sensor_msgs/JointState`` stamped ``stamp_ns``; each value field empty or one per name."""
    n = len(names)
    sec, nanosec = ns_to_sec_nanosec(stamp_ns)
    msg = JointState()
    stamp = msg.header.stamp  # fill the default Header in place, cheaper than a new one
    stamp.sec = sec
    stamp.nanosec = nanosec
    if not all(isinstance(name, str) for name in names):
        raise MessageLayoutError(f"JointState names {list(names)} are not all strings")
    msg.name = list(names)
    msg.position = _float_array(position, "position", n)
    msg.velocity = _float_array(velocity, "velocity", n)
    msg.effort = _float_array(effort, "effort", n)
    return msg


def _check_names(got: Sequence[str], expected: Sequence[str], what: str) -> None:
    if tuple(got) != tuple(expected):
        raise MessageLayoutError(
            f"{what} names {list(got)} do not match the expected {list(expected)}"
        )


def _fields_of(msg: Any) -> JointStateFields:
    """The plain values of a typed ``sensor_msgs/JointState``."""
    stamp = msg.header.stamp
    return JointStateFields(
        stamp.sec * NS_PER_S + stamp.nanosec, tuple(msg.name),
        tuple(msg.position), tuple(msg.velocity), tuple(msg.effort),
    )


def _arrays_of(fields: JointStateFields, expected_names: Sequence[str] | None) -> JointStateArrays:
    """Check a JointState's layout (and names, when expected) and return its arrays."""
    if expected_names is not None:
        _check_names(fields.names, expected_names, "JointState")
    arrays = []
    for field, values in zip(("position", "velocity", "effort"), fields[2:], strict=True):
        if values and len(values) != len(fields.names):
            raise MessageLayoutError(
                f"JointState {field} has {len(values)} values for {len(fields.names)} names"
            )
        arrays.append(np.array(values, dtype=np.float64))
    return JointStateArrays(fields.stamp_ns, fields.names, *arrays)


def joint_state_from_msg(msg: Any, expected_names: Sequence[str] | None = None) -> JointStateArrays:
    """Decode a JointState; with ``expected_names``, the names must be exactly those, in order."""
    return _arrays_of(_fields_of(msg), expected_names)


_JOINT_STATES = JointStateCodec(JOINT_NAMES, (3, 3, 3))


def joint_states_to_cdr(
    stamp_ns: int, position: Sequence[float], velocity: Sequence[float], effort: Sequence[float]
) -> bytes:
    """``/joint_states`` (names joint1..3; q rad, q̇ rad/s, effort N·m) as CDR bytes."""
    return _JOINT_STATES.encode(stamp_ns, position, velocity, effort)


def joint_states_from_cdr(data: bytes) -> JointStateArrays:
    """Decode ``/joint_states`` CDR bytes; the names must be joint1..3 in order."""
    return _arrays_of(_JOINT_STATES.decode(data), JOINT_NAMES)


# --- hardware words: board → DSP ------------------------------------------------------------


class SensorWords(NamedTuple):
    """One joint's interface-card reading for one step (thesis §8.2).

    ``encoder_count``: the 16-bit up/down counter word, 0 … 65535 (wrapped; unwrap in the DSP).
    ``pot_adc``: potentiometer through the 12-bit ADC, 0 … 4095.
    ``index_pulse`` (word ``joint{j}/index``): an index pulse occurred since the previous
    sample (latched by the board; named so as not to shadow ``tuple.index``).
    ``armed``: ARMED STATUS, true while the reset circuit waits for the next index pulse.
    ``brake_release``: the shared BRAKE RELEASE ENABLE line (true = brakes released).
    """

    stamp_ns: int
    encoder_count: int
    pot_adc: int
    index_pulse: bool
    armed: bool
    brake_release: bool


def _names_of(table: dict[int, tuple[str, ...]], joint: int) -> tuple[str, ...]:
    try:
        return table[joint]
    except (KeyError, TypeError):
        raise JointError(f"joint {joint!r} is not one of 1, 2, 3") from None


def _flag(value: object, what: str) -> bool:
    return bool(as_word(value, 0, 1, what))


def _sensor_values(joint: int, words: SensorWords) -> tuple[int, ...]:
    """The five words of a sensor message, each checked against its register's range."""
    names = _names_of(_SENSOR_NAMES, joint)
    return (
        as_word(words.encoder_count, 0, _ENCODER_MAX, names[0]),
        as_word(words.pot_adc, 0, _ADC_MAX, names[1]),
        int(bool(words.index_pulse)),
        int(bool(words.armed)),
        int(bool(words.brake_release)),
    )


def sensors_to_msg(joint: int, words: SensorWords) -> Any:
    """The ``/board/joint{j}/sensors`` JointState of ``words`` (values checked against ranges)."""
    values = _sensor_values(joint, words)
    return joint_state_to_msg(words.stamp_ns, _SENSOR_NAMES[joint], position=values)


def sensors_to_cdr(joint: int, words: SensorWords) -> bytes:
    """The CDR bytes of :func:`sensors_to_msg`'s message."""
    values = _sensor_values(joint, words)
    return _SENSOR_CODECS[joint].encode(words.stamp_ns, [float(v) for v in values])


def _words_of(fields: JointStateFields, names: tuple[str, ...], what: str) -> tuple[float, ...]:
    """The word values of a hardware-word JointState, its layout checked."""
    _check_names(fields.names, names, what)
    p = fields.position
    if len(p) != len(names):
        raise MessageLayoutError(f"{what} position has {len(p)} values, expected {len(names)}")
    return p


def _sensors_of(joint: int, fields: JointStateFields) -> SensorWords:
    names = _names_of(_SENSOR_NAMES, joint)
    p = _words_of(fields, names, f"joint {joint} sensor")
    return SensorWords(
        fields.stamp_ns,
        as_word(p[0], 0, _ENCODER_MAX, names[0]),
        as_word(p[1], 0, _ADC_MAX, names[1]),
        _flag(p[2], names[2]),
        _flag(p[3], names[3]),
        _flag(p[4], names[4]),
    )


def sensors_from_msg(joint: int, msg: Any) -> SensorWords:
    """Decode a ``/board/joint{j}/sensors`` message (names, length, integer ranges checked)."""
    return _sensors_of(joint, _fields_of(msg))


def sensors_from_cdr(joint: int, data: bytes) -> SensorWords:
    """Decode ``/board/joint{j}/sensors`` CDR bytes, checked as :func:`sensors_from_msg`."""
    _names_of(_SENSOR_NAMES, joint)
    return _sensors_of(joint, _SENSOR_CODECS[joint].decode(data))


# --- hardware words: DSP → board ------------------------------------------------------------


class CommandWords(NamedTuple):
    """One joint's DSP output for one step.

    ``dac_word``: signed 12-bit DAC word, −2048 … 2047 (0 = 0 V; see ``codecs.dac_adc``).
    ``arm_reset``: ARM RESET (thesis §8.2.4); the board arms the index-reset circuit on 0 → 1.
    """

    stamp_ns: int
    dac_word: int
    arm_reset: bool


def _command_values(joint: int, words: CommandWords) -> tuple[int, int]:
    names = _names_of(_COMMAND_NAMES, joint)
    return as_word(words.dac_word, _DAC_MIN, _DAC_MAX, names[0]), int(bool(words.arm_reset))


def command_to_msg(joint: int, words: CommandWords) -> Any:
    """The ``/board/joint{j}/command`` JointState of ``words``."""
    values = _command_values(joint, words)
    return joint_state_to_msg(words.stamp_ns, _COMMAND_NAMES[joint], position=values)


def command_to_cdr(joint: int, words: CommandWords) -> bytes:
    """The CDR bytes of :func:`command_to_msg`'s message."""
    word, reset = _command_values(joint, words)
    return _COMMAND_CODECS[joint].encode(words.stamp_ns, (float(word), float(reset)))


def _command_of(joint: int, fields: JointStateFields) -> CommandWords:
    names = _names_of(_COMMAND_NAMES, joint)
    p = _words_of(fields, names, f"joint {joint} command")
    return CommandWords(
        fields.stamp_ns,
        as_word(p[0], _DAC_MIN, _DAC_MAX, names[0]),
        _flag(p[1], names[1]),
    )


def command_from_msg(joint: int, msg: Any) -> CommandWords:
    """Decode a ``/board/joint{j}/command`` message (names, length, integer ranges checked)."""
    return _command_of(joint, _fields_of(msg))


def command_from_cdr(joint: int, data: bytes) -> CommandWords:
    """Decode ``/board/joint{j}/command`` CDR bytes, checked as :func:`command_from_msg`."""
    _names_of(_COMMAND_NAMES, joint)
    return _command_of(joint, _COMMAND_CODECS[joint].decode(data))


# --- motor volts: board → plant -------------------------------------------------------------


def _finite_volts(volts: Sequence[float]) -> tuple[float, ...]:
    values = tuple(float(v) for v in volts)
    if len(values) != len(JOINT_NAMES):
        raise MessageLayoutError(
            f"{len(values)} motor voltages given for {len(JOINT_NAMES)} joints"
        )
    for name, v in zip(JOINT_NAMES, values, strict=True):
        if not math.isfinite(v):
            raise NonFiniteError(f"motor voltage of {name} {v!r} V is not finite")
    return values


def motor_volts_to_msg(stamp_ns: int, volts: Sequence[float]) -> Any:
    """``/plant/motor_volts``: names joint1..3, ``effort`` = motor terminal volts (V)."""
    return joint_state_to_msg(stamp_ns, JOINT_NAMES, effort=_finite_volts(volts))


def motor_volts_to_cdr(stamp_ns: int, volts: Sequence[float]) -> bytes:
    """The CDR bytes of :func:`motor_volts_to_msg`'s message."""
    return _MOTOR_VOLTS.encode(stamp_ns, effort=_finite_volts(volts))


def _volts_of(fields: JointStateFields) -> tuple[int, tuple[float, ...]]:
    _check_names(fields.names, JOINT_NAMES, "motor volts")
    if len(fields.effort) != len(JOINT_NAMES):
        raise MessageLayoutError(
            f"motor volts effort has {len(fields.effort)} values, expected 3"
        )
    return fields.stamp_ns, _finite_volts(fields.effort)


def motor_volts_from_msg(msg: Any) -> tuple[int, tuple[float, ...]]:
    """Decode ``/plant/motor_volts`` into (stamp ns, volts per joint)."""
    return _volts_of(_fields_of(msg))


def motor_volts_from_cdr(data: bytes) -> tuple[int, tuple[float, ...]]:
    """Decode ``/plant/motor_volts`` CDR bytes, checked as :func:`motor_volts_from_msg`."""
    return _volts_of(_MOTOR_VOLTS.decode(data))


_SENSOR_CODECS = {j: JointStateCodec(names, (5, 0, 0)) for j, names in _SENSOR_NAMES.items()}
_COMMAND_CODECS = {j: JointStateCodec(names, (2, 0, 0)) for j, names in _COMMAND_NAMES.items()}
_MOTOR_VOLTS = JointStateCodec(JOINT_NAMES, (0, 0, 3))


# --- JointTrajectory ↔ arrays ---------------------------------------------------------------


class TrajectoryArrays(NamedTuple):
    """A decoded JointTrajectory: start stamp, joint names, times and samples.

    ``t_ns`` (n,) int64, time_from_start of each point; ``q``, ``qd``, ``qdd`` (n, m) in rad,
    rad/s, rad/s² (``qd`` / ``qdd`` ``None`` when the message has none).
    """

    start_ns: int
    joint_names: tuple[str, ...]
    t_ns: npt.NDArray[np.int64]
    q: npt.NDArray[np.float64]
    qd: npt.NDArray[np.float64] | None
    qdd: npt.NDArray[np.float64] | None

    @property
    def t(self) -> npt.NDArray[np.float64]:
        """time_from_start of each point in seconds."""
        return self.t_ns.astype(np.float64) / NS_PER_S


def _check_increasing(t_ns: npt.NDArray[np.int64]) -> None:
    if t_ns.size and t_ns[0] < 0:
        raise TrajectoryError(f"time_from_start of point 0 is negative ({int(t_ns[0])} ns)")
    bad = np.flatnonzero(np.diff(t_ns) <= 0)
    if bad.size:
        i = int(bad[0])
        raise TrajectoryError(
            f"Time between points {i} and {i + 1} is not strictly increasing "
            f"({int(t_ns[i]) / NS_PER_S!r} s, {int(t_ns[i + 1]) / NS_PER_S!r} s)"
        )


def _check_names_unique(names: tuple[str, ...]) -> None:
    if not names:
        raise TrajectoryError("trajectory has no joint names")
    if len(set(names)) != len(names):
        raise TrajectoryError(f"joint names {list(names)} are not unique")


def _samples(
    values: npt.ArrayLike, shape: tuple[int, int], what: str, names: tuple[str, ...]
) -> npt.NDArray[np.float64]:
    a = np.asarray(values, dtype=np.float64)
    if a.shape != shape:
        raise TrajectoryError(f"{what} has shape {a.shape}, expected {shape} (points, joints)")
    finite = np.isfinite(a)
    if not np.all(finite):
        i, j = (int(k) for k in np.argwhere(~finite)[0])
        raise TrajectoryError(
            f"{what} of {names[j]} at point {i} is {float(a[i, j])!r}, not finite"
        )
    return a


class _Table(NamedTuple):
    """A checked table to send: names, time_from_start (ns) and the (n, m) columns."""

    names: tuple[str, ...]
    t_ns: npt.NDArray[np.int64]
    columns: tuple[npt.NDArray[np.float64] | None, ...]


def _checked_table(
    joint_names: Sequence[str],
    t: npt.ArrayLike,
    q: npt.ArrayLike,
    qd: npt.ArrayLike | None,
    qdd: npt.ArrayLike | None,
) -> _Table:
    names = tuple(joint_names)
    if not all(isinstance(name, str) for name in names):
        raise TrajectoryError(f"joint names {list(names)} are not all strings")
    _check_names_unique(names)
    times = np.asarray(t, dtype=np.float64)
    if times.ndim != 1 or times.size == 0:
        raise TrajectoryError(f"t has shape {times.shape}, expected (n,) with n >= 1")
    if not np.all(np.isfinite(times)):
        bad = float(times[~np.isfinite(times)][0])
        raise TrajectoryError(f"time_from_start {bad!r} s is not finite")
    t_ns = np.rint(times * NS_PER_S).astype(np.int64)
    _check_increasing(t_ns)
    shape = (times.size, len(names))
    columns = tuple(
        None if values is None else _samples(values, shape, what, names)
        for values, what in ((q, "position"), (qd, "velocity"), (qdd, "acceleration"))
    )
    return _Table(names, t_ns, columns)


def trajectory_to_msg(
    start_ns: int,
    joint_names: Sequence[str],
    t: npt.ArrayLike,
    q: npt.ArrayLike,
    qd: npt.ArrayLike | None = None,
    qdd: npt.ArrayLike | None = None,
) -> Any:
    """``trajectory_msgs/JointTrajectory`` of a sampled move or a list of knots.

    ``start_ns``: header.stamp, the time of point 0 (ns). ``t`` (n,): time_from_start of each
    point (s), rounded to whole ns, strictly increasing from ≥ 0. ``q`` (n, m) positions (rad),
    optional ``qd`` (rad/s) and ``qdd`` (rad/s²) of the same shape. Raises
    :class:`TrajectoryError` naming the fault.
    """
    table = _checked_table(joint_names, t, q, qd, qdd)
    msg = JointTrajectory()
    msg.header = make_header(start_ns)
    msg.joint_names = list(table.names)
    rows = [None if c is None else c.tolist() for c in table.columns]
    points = []
    for i, ns in enumerate(table.t_ns.tolist()):
        point = JointTrajectoryPoint()
        for field, values in zip(POINT_FIELDS[:3], rows, strict=True):
            if values is not None:
                setattr(point, field, array("d", values[i]))
        duration = point.time_from_start
        duration.sec, duration.nanosec = ns_to_sec_nanosec(ns)
        points.append(point)
    msg.points = points
    return msg


def trajectory_to_cdr(
    start_ns: int,
    joint_names: Sequence[str],
    t: npt.ArrayLike,
    q: npt.ArrayLike,
    qd: npt.ArrayLike | None = None,
    qdd: npt.ArrayLike | None = None,
) -> bytes:
    """The CDR bytes of :func:`trajectory_to_msg`'s message (same arguments and checks),
    built column by column rather than point by point. ``Publisher.publish`` sends them as
    they are."""
    table = _checked_table(joint_names, t, q, qd, qdd)
    return trajectory_cdr.trajectory_to_cdr(start_ns, table.names, table.t_ns, table.columns)


def _field_values(
    field: Ragged, what: str, m: int, names: tuple[str, ...], alternative: str = ""
) -> npt.NDArray[np.float64]:
    bad = np.flatnonzero(field.lengths != m)
    if bad.size:
        i = int(bad[0])
        raise TrajectoryError(
            f"point {i} has {int(field.lengths[i])} {what} for {m} joints "
            f"(every point needs {m}{alternative})"
        )
    n = field.lengths.size
    return _samples(field.flat.reshape(n, m), (n, m), _SINGULAR[what], names)


def _optional_field_values(
    field: Ragged, what: str, m: int, names: tuple[str, ...]
) -> npt.NDArray[np.float64] | None:
    if not field.lengths.any():
        return None
    return _field_values(field, what, m, names, " or every point none")


_SINGULAR = {"positions": "position", "velocities": "velocity", "accelerations": "acceleration"}


def trajectory_arrays(
    fields: TrajectoryFields, expected_joints: Sequence[str] | None = None
) -> TrajectoryArrays:
    """Check a decoded JointTrajectory (names, point layout, increasing times, finite values)
    and return its arrays; :class:`TrajectoryError` naming the fault.

    With ``expected_joints``, the joint names must be exactly those, in order.
    """
    names = fields.joint_names
    _check_names_unique(names)
    if expected_joints is not None and names != tuple(expected_joints):
        raise TrajectoryError(
            f"Incoming joints {list(names)} don't match the expected {list(expected_joints)}"
        )
    if not fields.time_from_start_ns.size:
        raise TrajectoryError("trajectory has no points")
    _check_increasing(fields.time_from_start_ns)
    m = len(names)
    positions, velocities, accelerations = fields.points[:3]
    return TrajectoryArrays(
        start_ns=fields.start_ns,
        joint_names=names,
        t_ns=fields.time_from_start_ns,
        q=_field_values(positions, "positions", m, names),
        qd=_optional_field_values(velocities, "velocities", m, names),
        qdd=_optional_field_values(accelerations, "accelerations", m, names),
    )


def _ragged(points: Sequence[Any], field: str) -> Ragged:
    """One field of every point, joined with one ``concatenate`` (each point's values are an
    ``array('d')`` in rclpy's messages, a float64 array in rosbags')."""
    values = [getattr(p, field) for p in points]
    lengths = np.fromiter(map(len, values), dtype=np.int64, count=len(values))
    if not values:
        return Ragged(lengths, np.zeros(0))
    return Ragged(lengths, np.concatenate(values, dtype=np.float64))


def trajectory_fields_of_msg(msg: Any) -> TrajectoryFields:
    """The plain values of a JointTrajectory message object (unchecked): rclpy's typed message
    or a decoded recording's (:func:`puma_bag.deserialize`)."""
    points = list(msg.points)
    return TrajectoryFields(
        stamp_to_ns(msg.header.stamp),
        tuple(msg.joint_names),
        np.fromiter(
            (stamp_to_ns(p.time_from_start) for p in points), dtype=np.int64, count=len(points)
        ),
        tuple(_ragged(points, field) for field in POINT_FIELDS),
    )


def trajectory_from_msg(
    msg: Any, expected_joints: Sequence[str] | None = None
) -> TrajectoryArrays:
    """Decode and check a typed JointTrajectory (:func:`trajectory_arrays`)."""
    return trajectory_arrays(trajectory_fields_of_msg(msg), expected_joints)


def trajectory_from_cdr(
    data: bytes | memoryview, expected_joints: Sequence[str] | None = None
) -> TrajectoryArrays:
    """Decode and check a JointTrajectory's CDR bytes (a raw subscription's), as
    :func:`trajectory_from_msg`, column by column."""
    return trajectory_arrays(trajectory_fields_from_cdr(data), expected_joints)


__all__ = [
    "CommandWords",
    "JointStateArrays",
    "SensorWords",
    "TrajectoryArrays",
    "command_from_cdr",
    "command_from_msg",
    "command_to_cdr",
    "command_to_msg",
    "joint_state_from_msg",
    "joint_state_to_msg",
    "joint_states_from_cdr",
    "joint_states_to_cdr",
    "make_duration",
    "make_header",
    "make_time",
    "motor_volts_from_cdr",
    "motor_volts_from_msg",
    "motor_volts_to_cdr",
    "motor_volts_to_msg",
    "sensors_from_cdr",
    "sensors_from_msg",
    "sensors_to_cdr",
    "sensors_to_msg",
    "trajectory_arrays",
    "trajectory_fields_of_msg",
    "trajectory_from_cdr",
    "trajectory_from_msg",
    "trajectory_to_cdr",
    "trajectory_to_msg",
]
