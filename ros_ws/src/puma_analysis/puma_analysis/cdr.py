"""CDR bytes → message objects with no rclpy: rosbags' generated deserialisers (ROS 2 Jazzy).

The analysis of a recording (``puma info``, ``puma report``, :func:`puma_analysis.recording.
read_run`) reads the MCAP file with :class:`puma_bag.BagReader` and decodes the CDR
here, so it needs neither rclpy nor a DDS installation. The message objects are rosbags'
dataclasses: the same field names as the ROS messages (``msg.header.stamp.sec``,
``msg.points[i].positions`` …), numeric sequences as numpy arrays.

Bytes past the end of the message are ignored, as rclpy and mcap-ros2-support do: rclpy
7.1.6's ``serialize_message`` hands out a buffer longer than the CDR it holds (8 bytes per
trailing empty float64 sequence: 96 kB past the end of a 12001-point JointTrajectory), which
rosbags' own ``Typestore.deserialize_cdr`` refuses. A recorder's raw subscription stores the
exact payload.
"""

from __future__ import annotations

import struct
from functools import cache
from typing import Any

from rosbags.interfaces import Msgdef
from rosbags.typesys import Stores, get_typestore
from rosbags.typesys.store import Typestore


class DecodeError(ValueError):
    """CDR bytes that are not a message of the type they are said to be; names type and fault."""


@cache
def typestore() -> Typestore:
    """rosbags' type store of ROS 2 Jazzy's standard messages (built once, ~60 ms)."""
    return get_typestore(Stores.ROS2_JAZZY)


@cache
def _msgdef(type_name: str) -> Msgdef[object]:
    try:
        return typestore().get_msgdef(type_name)
    except KeyError:
        raise DecodeError(
            f"message type {type_name!r} is not one of ROS 2 Jazzy's standard types"
        ) from None


def decode(data: bytes | memoryview, type_name: str) -> Any:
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
    deserialize = msgdef.deserialize_cdr_le if data[1] else msgdef.deserialize_cdr_be
    try:
        message, _ = deserialize(data[4:], 0, msgdef.cls, typestore())
    except (struct.error, UnicodeDecodeError, ValueError, IndexError) as exc:
        raise DecodeError(f"{len(data)} bytes do not hold a {type_name}: {exc}") from exc
    return message


__all__ = ["DecodeError", "decode", "typestore"]
