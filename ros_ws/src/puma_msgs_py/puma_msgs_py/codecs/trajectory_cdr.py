"""``trajectory_msgs/JointTrajectory`` as CDR bytes ↔ numpy columns (the setpoint download).

On the 200 Hz path: the upper node builds ``/upper/setpoints`` here and each DSP takes it with a
raw subscription on the executor thread that runs its 200 Hz loop. A table is one message of
n points (12 001 for a minute at h = 5 ms), which rclpy's typed path would turn into Python
objects point by point while that loop waits (``tests/bench/test_bench_codecs.py``); these
functions move whole columns with numpy views instead. Pure (numpy and the standard library).
The bytes are the ones rclpy serialises (plain CDR, XCDR1), so typed subscribers, rosbag2 and
the recorder see the standard message.

Layout (offsets from the byte after the 4-byte encapsulation header, as in
:mod:`puma_msgs_py.codecs.wire`): ``header`` (stamp int32 sec + uint32 nanosec, frame_id
string), ``joint_names`` (uint32 count, then each string), ``points`` (uint32 count, then each
``JointTrajectoryPoint``: ``positions``, ``velocities``, ``accelerations``, ``effort`` — each a
uint32 count and, when not empty, float64 values aligned to 8 — then ``time_from_start``,
int32 sec + uint32 nanosec).

Every item of a point is a multiple of 4 bytes, so a point starts 0 or 4 bytes past an 8-byte
boundary, and its padding (so its size) depends only on that and on its four lengths. When
every point has the lengths of the first (every table the contract accepts), the points that
start on the same alignment lie at one constant stride, and each column is one strided numpy
view (:func:`_classes`). Other messages are read point by point, so that the contract's checks
(:mod:`puma_msgs_py.codecs.messages`) can name the odd point.
"""

from __future__ import annotations

import itertools
import struct
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from puma_msgs_py.codecs.stamps import NS_PER_S
from puma_msgs_py.codecs.wire import CdrReader, header_and_names_to_cdr
from puma_msgs_py.errors import MessageLayoutError

#: The float64 sequences of a ``JointTrajectoryPoint``, in message order.
POINT_FIELDS = ("positions", "velocities", "accelerations", "effort")
_MIN_POINT_BYTES = 4 * len(POINT_FIELDS) + 8  # four empty counts and the duration


class Ragged(NamedTuple):
    """One float64 field of every point: ``lengths`` (n,) and the values in point order."""

    lengths: npt.NDArray[np.int64]
    flat: npt.NDArray[np.float64]


class TrajectoryFields(NamedTuple):
    """A JointTrajectory as plain values (unchecked; frame_id dropped).

    ``time_from_start_ns`` (n,) int64; ``points`` holds one :class:`Ragged` per name of
    :data:`POINT_FIELDS`, in that order.
    """

    start_ns: int
    joint_names: tuple[str, ...]
    time_from_start_ns: npt.NDArray[np.int64]
    points: tuple[Ragged, ...]


class _PointLayout(NamedTuple):
    """Byte offsets, from a point's start, of each field's count and first value."""

    size: int
    counts: tuple[int, ...]
    values: tuple[int, ...]
    duration: int


class _Class(NamedTuple):
    """The points ``first``, ``first + step``, … (``n_points`` of them), all laid out alike
    and ``stride`` bytes apart from the first's body offset ``offset``."""

    layout: _PointLayout
    first: int
    step: int
    offset: int
    stride: int
    n_points: int

    @property
    def rows(self) -> slice:
        """This class's points, as a slice of the point index."""
        return slice(self.first, self.first + self.step * self.n_points, self.step)


def _point_layout(misalign: int, lengths: Sequence[int]) -> _PointLayout:
    """Layout of a point with field ``lengths`` starting ``misalign`` (0 or 4) bytes past an
    8-byte boundary; a non-empty float64 sequence pads its values to 8."""
    offset, counts, values = 0, [], []
    for n in lengths:
        counts.append(offset)
        offset += 4
        if n:
            offset += -(misalign + offset) % 8
        values.append(offset)
        offset += 8 * n
    return _PointLayout(offset + 8, tuple(counts), tuple(values), offset)


def _classes(first: int, lengths: Sequence[int], n: int) -> list[_Class]:
    """The n points of equal ``lengths`` from body offset ``first``, split by alignment.

    A point of size ≡ 0 (mod 8) leaves the next on its own alignment, one of size ≡ 4 on the
    other. So either every point has the first's alignment, or all but the first have the
    other, or the two alternate; in each case a class's points are equally spaced.
    """
    a = _point_layout(first % 8, lengths)
    b = _point_layout((first + 4) % 8, lengths)
    second = first + a.size
    if a.size % 8 == 0:
        classes = [_Class(a, 0, 1, first, a.size, n)]
    elif b.size % 8 == 0:
        classes = [_Class(a, 0, 1, first, a.size, 1), _Class(b, 1, 1, second, b.size, n - 1)]
    else:
        pair = a.size + b.size
        classes = [_Class(a, 0, 2, first, pair, n - n // 2), _Class(b, 1, 2, second, pair, n // 2)]
    return [c for c in classes if c.n_points]


def _view(
    buffer: bytes | bytearray | memoryview, c: _Class, offset: int, dtype: str, width: int
) -> npt.NDArray[np.generic]:
    """(c.n_points, width) array over ``buffer``: ``width`` values of ``dtype`` at ``offset``
    bytes into each point of class ``c`` (no copy)."""
    strides = (c.stride, np.dtype(dtype).itemsize)
    start = 4 + c.offset + offset
    return np.ndarray((c.n_points, width), dtype, buffer=buffer, offset=start, strides=strides)


def _header(start_ns: int, joint_names: Sequence[str], n: int) -> bytes:
    """Encapsulation, stamp, empty frame_id, joint names and the point count (little-endian)."""
    head = header_and_names_to_cdr(start_ns, joint_names)
    return head + bytes(-(len(head) - 4) % 4) + struct.pack("<I", n)


def trajectory_to_cdr(
    start_ns: int,
    joint_names: Sequence[str],
    time_from_start_ns: npt.NDArray[np.int64],
    columns: Sequence[npt.NDArray[np.float64] | None],
) -> bytes:
    """CDR bytes of a JointTrajectory (frame_id empty; values as given, unchecked).

    ``time_from_start_ns`` (n,) ns ≥ 0; ``columns``: positions, velocities, accelerations
    (and optionally effort), each (n, m_k) or ``None`` for a field no point has.
    """
    t_ns = np.asarray(time_from_start_ns, dtype=np.int64)
    n = t_ns.size
    fields = [np.zeros((n, 0)) if c is None else np.asarray(c, dtype=np.float64) for c in columns]
    fields += [np.zeros((n, 0))] * (len(POINT_FIELDS) - len(fields))
    lengths = [f.shape[1] for f in fields]
    head = _header(start_ns, joint_names, n)
    if n == 0:
        return head
    classes = _classes(len(head) - 4, lengths, n)
    buffer = bytearray(len(head) + sum(c.n_points * c.layout.size for c in classes))
    buffer[: len(head)] = head
    sec, nanosec = np.divmod(t_ns, NS_PER_S)
    for c in classes:
        rows = c.rows
        for k, values in enumerate(fields):
            _view(buffer, c, c.layout.counts[k], "<u4", 1)[:] = lengths[k]
            if lengths[k]:
                _view(buffer, c, c.layout.values[k], "<f8", lengths[k])[:] = values[rows]
        _view(buffer, c, c.layout.duration, "<i4", 1)[:, 0] = sec[rows]
        _view(buffer, c, c.layout.duration + 4, "<u4", 1)[:, 0] = nanosec[rows]
    return bytes(buffer)


def trajectory_fields_from_cdr(data: bytes | memoryview) -> TrajectoryFields:
    """Decode CDR bytes of a ``trajectory_msgs/JointTrajectory`` (either byte order; bytes
    past its end are ignored); :class:`MessageLayoutError` naming where truncated bytes end."""
    reader = CdrReader(data, "JointTrajectory")
    start_ns = reader.time_ns("header.stamp")
    reader.string("header.frame_id")
    names = reader.strings("joint_names")
    n = reader.uint32("points count")
    if n * _MIN_POINT_BYTES > len(data):
        raise MessageLayoutError(
            f"JointTrajectory points count {n} exceeds its {len(data)} bytes"
        )
    return TrajectoryFields(start_ns, names, *_columns(reader, n))


def _first_point_lengths(reader: CdrReader) -> list[int]:
    """The four field lengths of the point at the reader (the reader is left after it)."""
    lengths = []
    for field in POINT_FIELDS:
        lengths.append(len(reader.float64s(f"points[0].{field}")))
    reader.time_ns("points[0].time_from_start")
    return lengths


def _columns(reader: CdrReader, n: int) -> tuple[npt.NDArray[np.int64], tuple[Ragged, ...]]:
    """Durations and fields of the n points at the reader: strided views when every point is
    laid out like the first, else point by point."""
    first = reader.offset
    if n == 0:
        empty = Ragged(np.zeros(0, dtype=np.int64), np.zeros(0))
        return np.zeros(0, dtype=np.int64), (empty,) * len(POINT_FIELDS)
    lengths = _first_point_lengths(reader)
    classes = _classes(first, lengths, n)
    end = first + sum(c.n_points * c.layout.size for c in classes)
    if 4 + end <= len(reader.data) and _all_counts_are(reader, classes, lengths):
        return _strided_columns(reader, classes, lengths, n)
    reader.offset = first
    return _walked_columns(reader, n)


def _all_counts_are(reader: CdrReader, classes: list[_Class], lengths: Sequence[int]) -> bool:
    order = reader.order
    return all(
        np.all(_view(reader.data, c, c.layout.counts[k], f"{order}u4", 1) == length)
        for c in classes
        for k, length in enumerate(lengths)
    )


def _strided_columns(
    reader: CdrReader, classes: list[_Class], lengths: Sequence[int], n: int
) -> tuple[npt.NDArray[np.int64], tuple[Ragged, ...]]:
    order = reader.order
    t_ns = np.empty(n, dtype=np.int64)
    values = [np.empty((n, length)) for length in lengths]
    for c in classes:
        rows = c.rows
        sec = _view(reader.data, c, c.layout.duration, f"{order}i4", 1)[:, 0]
        nanosec = _view(reader.data, c, c.layout.duration + 4, f"{order}u4", 1)[:, 0]
        t_ns[rows] = sec.astype(np.int64) * NS_PER_S + nanosec.astype(np.int64)
        for k, length in enumerate(lengths):
            if length:
                values[k][rows] = _view(reader.data, c, c.layout.values[k], f"{order}f8", length)
    return t_ns, tuple(
        Ragged(np.full(n, length, dtype=np.int64), v.reshape(-1))
        for length, v in zip(lengths, values, strict=True)
    )


def _walked_columns(
    reader: CdrReader, n: int
) -> tuple[npt.NDArray[np.int64], tuple[Ragged, ...]]:
    """Each point in turn (points of differing lengths)."""
    fields: list[list[tuple[float, ...]]] = [[] for _ in POINT_FIELDS]
    t_ns = np.empty(n, dtype=np.int64)
    for i in range(n):
        for values, field in zip(fields, POINT_FIELDS, strict=True):
            values.append(reader.float64s(f"points[{i}].{field}"))
        t_ns[i] = reader.time_ns(f"points[{i}].time_from_start")
    return t_ns, tuple(
        Ragged(
            np.array([len(v) for v in values], dtype=np.int64),
            np.fromiter(itertools.chain.from_iterable(values), dtype=np.float64),
        )
        for values in fields
    )


__all__ = [
    "POINT_FIELDS",
    "Ragged",
    "TrajectoryFields",
    "trajectory_fields_from_cdr",
    "trajectory_to_cdr",
]
