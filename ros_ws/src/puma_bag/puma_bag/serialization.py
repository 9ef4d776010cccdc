"""CDR bytes ↔ message objects without rclpy: rosbags' generated (de)serialisers (ROS 2 Jazzy).

The one decoder of recorded messages: ``puma info``, ``puma report``, a run's recording read
back and identification from a recording all decode :class:`~puma_bag.BagReader`'s bytes here,
so they need neither rclpy nor a DDS installation. The message objects are rosbags'
dataclasses, with the ROS messages' field names (``msg.header.stamp.sec``,
``msg.points[i].positions`` …) and float64 sequences as numpy arrays.

:func:`serialize` goes the other way for messages the recorder writes itself (``/tf``, whose
``tf2_msgs`` has no wheel, so rclpy cannot serialise it here): plain little-endian CDR, the
bytes rclpy writes for the same message.

Bytes past the end of the message are ignored, as rclpy and mcap-ros2-support do: rclpy's
``serialize_message`` can hand out a buffer longer than the CDR it holds (8 bytes per trailing
empty float64 sequence), which rosbags' own ``Typestore.deserialize_cdr`` refuses. A recorder's
raw subscription stores the exact payload.
"""

from __future__ import annotations

import struct
from functools import cache
from typing import Any, Final

from rosbags.interfaces import Msgdef, Nodetype
from rosbags.serde import SerdeError
from rosbags.typesys import Stores, get_typestore
from rosbags.typesys.store import Typestore

from .errors import BagError

HEADER: Final = "std_msgs/msg/Header"
_NS_PER_S: Final = 1_000_000_000


class DecodeError(BagError, ValueError):
    """CDR bytes that are not a message of the type they are said to be; names type and fault."""


@cache
def typestore() -> Typestore:
    """rosbags' type store of ROS 2 Jazzy's standard messages (built once)."""
    return get_typestore(Stores.ROS2_JAZZY)


@cache
def _msgdef(type_name: str) -> Msgdef[object]:
    try:
        return typestore().get_msgdef(type_name)
    except KeyError:
        raise DecodeError(
            f"message type {type_name!r} is not one of ROS 2 Jazzy's standard types"
        ) from None


def deserialize(data: bytes | memoryview, type_name: str) -> Any:
    """The message of ``type_name`` (``pkg/msg/Type``) serialised in ``data`` (CDR bytes).

    The encapsulation header must be plain CDR, big- or little-endian (``00 00`` / ``00 01``).
    Raises :class:`DecodeError` for an unknown type, another header or bytes that do not hold
    such a message (too short, invalid UTF-8 …).
    """
    msgdef = _msgdef(type_name)
    if len(data) < 4 or data[0] != 0 or data[1] > 1:
        raise DecodeError(
            f"{type_name} data starts with {bytes(data[:4])!r}, not a CDR encapsulation header"
        )
    decoder = msgdef.deserialize_cdr_le if data[1] else msgdef.deserialize_cdr_be
    try:
        message, _ = decoder(data[4:], 0, msgdef.cls, typestore())
    except (struct.error, UnicodeDecodeError, ValueError, IndexError, SerdeError) as exc:
        raise DecodeError(f"{len(data)} bytes do not hold a {type_name}: {exc}") from exc
    return message


def serialize(message: object, type_name: str) -> bytes:
    """Little-endian CDR bytes (with the encapsulation header) of ``message``, an object of
    :func:`typestore`'s class for ``type_name``; :class:`DecodeError` for an unknown type or a
    message that does not fit it."""
    _msgdef(type_name)
    try:
        return bytes(typestore().serialize_cdr(message, type_name, little_endian=True))
    except (struct.error, AttributeError, TypeError, ValueError, SerdeError) as exc:
        raise DecodeError(f"{message!r:.80} is not a {type_name}: {exc}") from exc


@cache
def _begins_with_header(type_name: str) -> bool:
    fields = _msgdef(type_name).fields
    return bool(fields) and fields[0][1] == (Nodetype.NAME, HEADER)


def header_stamp_ns(data: bytes | memoryview, type_name: str) -> int:
    """``header.stamp`` (ns) of a ``type_name`` message whose first field is a
    ``std_msgs/Header`` (JointState, JointTrajectory, DiagnosticArray …), decoding only the
    header; :class:`DecodeError` for another type or bytes that do not hold a header."""
    if not _begins_with_header(type_name):
        raise DecodeError(f"{type_name} does not begin with a {HEADER}")
    stamp = deserialize(data, HEADER).stamp
    return int(stamp.sec) * _NS_PER_S + int(stamp.nanosec)


__all__ = ["HEADER", "DecodeError", "deserialize", "header_stamp_ns", "serialize", "typestore"]
