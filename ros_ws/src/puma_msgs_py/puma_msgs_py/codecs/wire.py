"""The control loop's messages as CDR bytes: ``sensor_msgs/JointState`` and ``rosgraph_msgs/Clock``.

On the 200 Hz path: the plant, board and DSP nodes publish these bytes with
``Publisher.publish(bytes)`` and take them with raw subscriptions, and the recorder reads their
stamps, so no sample becomes a Python message object on its way (rclpy's typed path builds one
per message, on every hop of every step: ``tests/bench/test_bench_codecs.py``). Pure (standard
library only). The bytes are the ones rclpy serialises (plain CDR, XCDR1), which any
subscriber, typed or raw, rosbag2, Foxglove and the recorder read as the standard type.

Layout (OMG CDR 1, alignment counted from the byte after the 4-byte encapsulation header
``00 01 00 00`` = little-endian; ``00 00 …`` = big-endian, accepted when decoding):

* ``Clock``: ``clock.sec`` int32, ``clock.nanosec`` uint32.
* ``JointState``: ``header.stamp`` (int32 sec, uint32 nanosec), ``header.frame_id`` (string),
  ``name`` (uint32 count, then each string), ``position``, ``velocity``, ``effort`` (each a
  uint32 count aligned to 4, then float64 values aligned to 8).
* a string: uint32 length including the terminating NUL (aligned to 4), the UTF-8 bytes, NUL.

Encoding of a given layout (names, field lengths) is one ``struct.pack`` of a cached format.
Decoding accepts any JointState, names and lengths unchecked (the contract's checks, in
:mod:`puma_msgs_py.codecs.messages`, follow); bytes that are not a JointState raise
:class:`~puma_msgs_py.errors.MessageLayoutError` naming where they end or what is wrong.
"""

from __future__ import annotations

import struct
from collections.abc import Sequence
from functools import lru_cache
from typing import NamedTuple

from puma_msgs_py.codecs.stamps import NS_PER_S, ns_to_sec_nanosec
from puma_msgs_py.errors import MessageLayoutError

_LITTLE_ENDIAN = b"\x00\x01\x00\x00"
_CLOCK = struct.Struct("<4siI")


class JointStateFields(NamedTuple):
    """A JointState as plain values: stamp (ns), names, and each value field (empty if absent)."""

    stamp_ns: int
    names: tuple[str, ...]
    position: tuple[float, ...]
    velocity: tuple[float, ...]
    effort: tuple[float, ...]


def clock_to_cdr(stamp_ns: int) -> bytes:
    """``rosgraph_msgs/Clock`` of ``stamp_ns`` (ns ≥ 0) as CDR bytes."""
    return _CLOCK.pack(_LITTLE_ENDIAN, *ns_to_sec_nanosec(stamp_ns))


def stamp_from_cdr(data: bytes | memoryview) -> int:
    """The leading stamp (ns) of CDR bytes (either byte order): ``rosgraph_msgs/Clock``'s
    ``clock``, or the ``header.stamp`` of a message that begins with a ``std_msgs/Header``
    (every step topic's ``JointState``); both are a ``builtin_interfaces/Time`` first."""
    if len(data) < _CLOCK.size or data[0] != 0 or data[1] > 1:
        raise MessageLayoutError(
            f"bytes {bytes(data[:12])!r} do not begin with a CDR header and a stamp"
        )
    sec, nanosec = struct.unpack_from("<iI" if data[1] else ">iI", data, 4)
    if sec < 0:
        raise MessageLayoutError(f"stamp {sec} s is negative")
    return int(sec) * NS_PER_S + int(nanosec)


def _pad(offset: int, alignment: int) -> int:
    """Bytes of padding before a value of ``alignment`` at body ``offset``."""
    return -offset % alignment


def _string_format(text: str, offset: int) -> tuple[str, list[object], int]:
    """struct format, values and the offset after ``text`` serialised at ``offset``."""
    data = text.encode()
    pad = _pad(offset, 4)
    return f"{pad}xI{len(data) + 1}s", [len(data) + 1, data], offset + pad + 4 + len(data) + 1


@lru_cache(maxsize=64)
def _names_prefix(names: tuple[str, ...]) -> bytes:
    """The bytes after a header's stamp: an empty frame_id, then the sequence ``names``."""
    formats: list[str] = ["<"]
    values: list[object] = []
    fmt, vals, offset = _string_format("", 8)  # frame_id, after stamp.sec and .nanosec
    formats.append(fmt + f"{_pad(offset, 4)}xI")
    values.extend([*vals, len(names)])
    offset += _pad(offset, 4) + 4
    for text in names:
        fmt, vals, offset = _string_format(text, offset)
        formats.append(fmt)
        values.extend(vals)
    return struct.pack("".join(formats), *values)


def header_and_names_to_cdr(stamp_ns: int, names: Sequence[str]) -> bytes:
    """Little-endian CDR of a ``std_msgs/Header`` (``stamp_ns``, empty frame_id) followed by a
    sequence of strings: how a JointState (``name``) and a JointTrajectory (``joint_names``)
    begin."""
    return _CLOCK.pack(_LITTLE_ENDIAN, *ns_to_sec_nanosec(stamp_ns)) + _names_prefix(tuple(names))


@lru_cache(maxsize=64)
def _joint_state_layout(names: tuple[str, ...], lengths: tuple[int, int, int]) -> tuple[
    bytes, struct.Struct
]:
    """The constant bytes after the stamp (frame_id, names) and the format of the values."""
    prefix = _names_prefix(names)
    offset = 8 + len(prefix)
    body: list[str] = ["<"]
    for n in lengths:
        pad = _pad(offset, 4)
        body.append(f"{pad}xI")
        offset += pad + 4
        if n:
            pad = _pad(offset, 8)
            body.append(f"{pad}x{n}d")
            offset += pad + 8 * n
    return prefix, struct.Struct("".join(body))


class JointStateCodec:
    """CDR of one topic's JointState layout: fixed ``names``, expected field ``lengths``.

    :meth:`encode` packs the layout in one ``struct`` call. :meth:`decode` takes any
    JointState: bytes in this layout (the prefix of names and the counts match) are unpacked
    in one call, others go through the general reader, so a message from a foreign publisher
    is decoded all the same and the contract's checks can name its fault.
    """

    def __init__(self, names: Sequence[str], lengths: tuple[int, int, int]) -> None:
        self.names = tuple(names)
        self.lengths = lengths
        self._layout = _joint_state_layout(self.names, lengths)
        self._start = _CLOCK.size + len(self._layout[0])
        self._size = self._start + self._layout[1].size
        position, velocity = lengths[0], lengths[1]
        # indices of the three counts among the unpacked values
        self._at = (0, 1 + position, 2 + position + velocity)

    def encode(
        self,
        stamp_ns: int,
        position: Sequence[float] = (),
        velocity: Sequence[float] = (),
        effort: Sequence[float] = (),
    ) -> bytes:
        """The bytes of this layout (values as given, unchecked; other lengths: the general
        packer)."""
        if (len(position), len(velocity), len(effort)) != self.lengths:
            return joint_state_to_cdr(stamp_ns, self.names, position, velocity, effort)
        return _pack(self._layout, stamp_ns, position, velocity, effort)

    def decode(self, data: bytes | memoryview) -> JointStateFields:
        """Decode any JointState's CDR bytes (fast when they are in this layout)."""
        if (
            len(data) >= self._size
            and data[:4] == _LITTLE_ENDIAN
            and data[_CLOCK.size:self._start] == self._layout[0]
        ):
            values = self._layout[1].unpack_from(data, self._start)
            a, b, c = self._at
            if (values[a], values[b], values[c]) == self.lengths:
                _, sec, nanosec = _CLOCK.unpack_from(data)
                return JointStateFields(
                    sec * NS_PER_S + nanosec, self.names,
                    values[a + 1:b], values[b + 1:c], values[c + 1:],
                )
        return joint_state_from_cdr(data)


def _pack(
    layout: tuple[bytes, struct.Struct],
    stamp_ns: int,
    position: Sequence[float],
    velocity: Sequence[float],
    effort: Sequence[float],
) -> bytes:
    """Header and stamp, the layout's constant prefix, then its counts and values."""
    prefix, body = layout
    sec, nanosec = ns_to_sec_nanosec(stamp_ns)
    return b"".join((
        _CLOCK.pack(_LITTLE_ENDIAN, sec, nanosec),
        prefix,
        body.pack(len(position), *position, len(velocity), *velocity, len(effort), *effort),
    ))


def joint_state_to_cdr(
    stamp_ns: int,
    names: Sequence[str],
    position: Sequence[float] = (),
    velocity: Sequence[float] = (),
    effort: Sequence[float] = (),
) -> bytes:
    """``sensor_msgs/JointState`` as CDR bytes (frame_id empty; values as given, unchecked)."""
    layout = _joint_state_layout(tuple(names), (len(position), len(velocity), len(effort)))
    return _pack(layout, stamp_ns, position, velocity, effort)


class CdrReader:
    """Sequential CDR reader over a message body (offsets relative to the body's start);
    ``message`` names the type in the errors (e.g. "JointState bytes end at 40 bytes, inside
    its name[1]")."""

    def __init__(self, data: bytes | memoryview, message: str) -> None:
        if len(data) < 4 or data[0] != 0 or data[1] > 1:
            raise MessageLayoutError(
                f"{message} bytes start with {bytes(data[:4])!r}, not a CDR encapsulation header"
            )
        self.data = data
        self.message = message
        self.order = "<" if data[1] else ">"  #: struct / numpy byte-order character
        self.offset = 0  #: body offset of the next value

    def take(self, fmt: str, size: int, alignment: int, what: str) -> tuple[object, ...]:
        """Values of struct ``fmt`` (``size`` bytes) at the next offset aligned to
        ``alignment``; :class:`MessageLayoutError` if the bytes end inside them."""
        start = self.offset + _pad(self.offset, alignment)
        end = start + size
        if 4 + end > len(self.data):
            raise MessageLayoutError(
                f"{self.message} bytes end at {len(self.data)} bytes, inside its {what}"
            )
        self.offset = end
        return struct.unpack_from(self.order + fmt, self.data, 4 + start)

    def uint32(self, what: str) -> int:
        value = self.take("I", 4, 4, what)[0]
        assert isinstance(value, int)
        return value

    def time_ns(self, what: str) -> int:
        """A ``builtin_interfaces`` Time or Duration (int32 sec, uint32 nanosec) in ns."""
        sec, nanosec = self.take("iI", 8, 4, what)
        assert isinstance(sec, int) and isinstance(nanosec, int)
        return sec * NS_PER_S + nanosec

    def string(self, what: str) -> str:
        size = self.uint32(what)
        if size == 0:  # some writers send an empty string as length 0
            return ""
        raw = self.take(f"{size}s", size, 1, what)[0]
        assert isinstance(raw, bytes)
        try:
            return raw[:-1].decode()
        except UnicodeDecodeError:
            raise MessageLayoutError(f"{self.message} {what} is not UTF-8 text: {raw!r}") from None

    def strings(self, what: str) -> tuple[str, ...]:
        """A sequence of strings (uint32 count, then each string)."""
        count = self.uint32(f"{what} count")
        if count > len(self.data):
            raise MessageLayoutError(
                f"{self.message} {what} count {count} exceeds its {len(self.data)} bytes"
            )
        return tuple(self.string(f"{what}[{i}]") for i in range(count))

    def float64s(self, what: str) -> tuple[float, ...]:
        n = self.uint32(f"{what} length")
        if not n:
            return ()
        values = self.take(f"{n}d", 8 * n, 8, what)
        return values  # type: ignore[return-value]


def joint_state_from_cdr(data: bytes | memoryview) -> JointStateFields:
    """Decode CDR bytes of a ``sensor_msgs/JointState`` (bytes past its end are ignored)."""
    reader = CdrReader(data, "JointState")
    stamp_ns = reader.time_ns("header.stamp")
    reader.string("header.frame_id")
    names = reader.strings("name")
    position = reader.float64s("position")
    velocity = reader.float64s("velocity")
    effort = reader.float64s("effort")
    return JointStateFields(stamp_ns, names, position, velocity, effort)


__all__ = [
    "CdrReader",
    "JointStateCodec",
    "JointStateFields",
    "clock_to_cdr",
    "header_and_names_to_cdr",
    "joint_state_from_cdr",
    "joint_state_to_cdr",
    "stamp_from_cdr",
]
