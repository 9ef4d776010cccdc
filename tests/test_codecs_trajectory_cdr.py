"""JointTrajectory CDR ↔ columns: rclpy's layout at every alignment, ragged points, truncation."""

from __future__ import annotations

import itertools
import struct
from typing import Any

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from puma_msgs_py.codecs import trajectory_cdr
from puma_msgs_py.codecs.messages import make_duration, make_time
from puma_msgs_py.codecs.trajectory_cdr import (
    POINT_FIELDS,
    trajectory_fields_from_cdr,
    trajectory_to_cdr,
)
from puma_msgs_py.errors import MessageLayoutError

START_NS = 7_000_000_011
# Name lists whose lengths put the first point 0 or 4 bytes past an 8-byte boundary, and
# field lengths (positions, velocities, accelerations, effort) giving point sizes ≡ 0 and
# ≡ 4 (mod 8): every case of the alignment classes (all alike, first apart, alternating).
NAMES = [["a"], ["joint1", "joint2", "joint3"], ["ab", "abc", "abcd", "x"]]
LENGTHS = list(itertools.product((0, 1, 3), (0, 3), (0, 2), (0, 1)))


def _message(names: list[str], t_ns: np.ndarray, columns: list[np.ndarray]) -> Any:
    """The typed message, point by point, as any ROS user would build it."""
    msg = JointTrajectory(joint_names=names)
    msg.header.stamp = make_time(START_NS)
    for i, ns in enumerate(t_ns.tolist()):
        point = JointTrajectoryPoint(time_from_start=make_duration(ns))
        for field, values in zip(POINT_FIELDS, columns, strict=True):
            setattr(point, field, values[i].tolist())
        msg.points.append(point)
    return msg


def _case(n: int, lengths: tuple[int, ...]) -> tuple[np.ndarray, list[np.ndarray]]:
    rng = np.random.default_rng(n * 100 + sum(lengths))
    t_ns = np.arange(n, dtype=np.int64) * 1_505_000_007  # crosses whole seconds
    return t_ns, [rng.standard_normal((n, m)) for m in lengths]


@pytest.mark.parametrize("names", NAMES, ids=len)
@pytest.mark.parametrize("n", [0, 1, 2, 3, 6])
def test_encoded_bytes_are_the_message_rclpy_would_send(names: list[str], n: int) -> None:
    # rclpy deserialises our bytes to the very message built point by point (padding bytes
    # aside, which rclpy leaves uninitialised, so the bytes themselves are not compared).
    for lengths in LENGTHS:
        t_ns, columns = _case(n, lengths)
        data = trajectory_to_cdr(START_NS, names, t_ns, columns)
        assert deserialize_message(data, JointTrajectory) == _message(names, t_ns, columns)


@pytest.mark.parametrize("names", NAMES, ids=len)
@pytest.mark.parametrize("n", [0, 1, 2, 3, 6])
def test_rclpy_bytes_decode_to_every_value_of_every_point(names: list[str], n: int) -> None:
    for lengths in LENGTHS:
        t_ns, columns = _case(n, lengths)
        fields = trajectory_fields_from_cdr(serialize_message(_message(names, t_ns, columns)))
        assert fields.start_ns == START_NS
        assert fields.joint_names == tuple(names)
        np.testing.assert_array_equal(fields.time_from_start_ns, t_ns)
        for field, m, values in zip(fields.points, lengths, columns, strict=True):
            np.testing.assert_array_equal(field.lengths, np.full(n, m))
            np.testing.assert_array_equal(field.flat, values.reshape(-1))


def test_points_of_differing_lengths_are_read_point_by_point() -> None:
    msg = _message(["joint1", "joint2", "joint3"], *_case(3, (3, 3, 0, 0)))
    msg.points[1].positions = [1.0, 2.0]  # shifts the alignment of every later value
    fields = trajectory_fields_from_cdr(serialize_message(msg))
    positions, velocities = fields.points[:2]
    np.testing.assert_array_equal(positions.lengths, [3, 2, 3])
    expected = [*msg.points[0].positions, 1.0, 2.0, *msg.points[2].positions]
    np.testing.assert_array_equal(positions.flat, expected)
    all_velocities = np.concatenate([p.velocities for p in msg.points])
    np.testing.assert_array_equal(velocities.flat, all_velocities)


def test_a_long_uniform_table_is_decoded_without_the_point_by_point_reader(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # A minute at h = 5 ms with positions, velocities and accelerations: the column views
    # take it all (the point-by-point reader is for ragged messages and must not run).
    t_ns, columns = _case(12_001, (3, 3, 3, 0))
    data = serialize_message(_message(["joint1", "joint2", "joint3"], t_ns, columns))

    def refuse(*_: Any) -> Any:
        raise AssertionError("the point-by-point reader ran on a uniform table")

    monkeypatch.setattr(trajectory_cdr, "_walked_columns", refuse)
    fields = trajectory_fields_from_cdr(data)
    np.testing.assert_array_equal(fields.points[2].flat, columns[2].reshape(-1))


def _big_endian(names: list[str], t_ns: np.ndarray, columns: list[np.ndarray]) -> bytes:
    """The same message in big-endian CDR, written value by value (alignment from the body)."""
    body = bytearray()

    def put(fmt: str, *values: Any, align: int) -> None:
        body.extend(bytes(-len(body) % align))
        body.extend(struct.pack(">" + fmt, *values))

    def string(text: str) -> None:
        put("I", len(text) + 1, align=4)
        body.extend(text.encode() + b"\0")

    put("iI", *divmod(START_NS, 10**9), align=4)
    string("")
    put("I", len(names), align=4)
    for name in names:
        string(name)
    put("I", t_ns.size, align=4)
    for i in range(t_ns.size):
        for values in columns:
            put("I", values.shape[1], align=4)
            if values.shape[1]:
                put(f"{values.shape[1]}d", *values[i], align=8)
        put("iI", *divmod(int(t_ns[i]), 10**9), align=4)
    return b"\x00\x00\x00\x00" + bytes(body)


def test_big_endian_bytes_decode_alike() -> None:
    names = ["joint1", "joint2", "joint3"]
    t_ns, columns = _case(5, (3, 3, 0, 1))
    fields = trajectory_fields_from_cdr(_big_endian(names, t_ns, columns))
    assert fields.start_ns == START_NS and fields.joint_names == tuple(names)
    np.testing.assert_array_equal(fields.time_from_start_ns, t_ns)
    for field, values in zip(fields.points, columns, strict=True):
        np.testing.assert_array_equal(field.flat, values.reshape(-1))


def test_truncated_bytes_raise_a_layout_error_naming_where_they_end() -> None:
    # Cut anywhere before the last point's duration ends: a MessageLayoutError (never a numpy
    # error or an IndexError) that names the field the bytes end in.
    t_ns, columns = _case(3, (3, 3, 0, 0))
    data = trajectory_to_cdr(START_NS, ["joint1", "joint2", "joint3"], t_ns, columns)
    for cut in range(len(data)):
        with pytest.raises(MessageLayoutError, match="JointTrajectory"):
            trajectory_fields_from_cdr(data[:cut])
    with pytest.raises(MessageLayoutError, match=r"inside its points\[2\].time_from_start"):
        trajectory_fields_from_cdr(data[:-4])


def test_a_points_count_beyond_the_bytes_is_refused_before_reading_points() -> None:
    data = bytearray(trajectory_to_cdr(START_NS, ["a"], np.zeros(0, dtype=np.int64), []))
    data[-4:] = struct.pack("<I", 10**9)
    with pytest.raises(MessageLayoutError, match="points count 1000000000 exceeds"):
        trajectory_fields_from_cdr(bytes(data))
