"""CDR (de)serialisation of rclpy messages, importing rclpy only when called.

The rest of :mod:`puma_bag` handles CDR bytes and never imports rclpy; these two helpers
are for callers that want message objects (tests, analysis scripts).
"""

from __future__ import annotations

import importlib
from functools import cache
from typing import Any

from .errors import TypeNameError


@cache
def message_class(type_name: str) -> Any:
    """Return the rclpy message class of ``pkg/msg/Type`` (or ``pkg/Type``)."""
    parts = type_name.split("/")
    if len(parts) == 3 and parts[1] == "msg":
        package, name = parts[0], parts[2]
    elif len(parts) == 2:
        package, name = parts
    else:
        raise TypeNameError(
            f"Message type name {type_name!r} is not of the form 'pkg/msg/Type' or 'pkg/Type'."
        )
    try:
        return getattr(importlib.import_module(f"{package}.msg"), name)
    except (ImportError, AttributeError):
        raise TypeNameError(
            f"Message type {type_name!r} is not installed ({package}.msg.{name})."
        ) from None


def deserialize(data: bytes, type_name: str) -> Any:
    """Turn CDR bytes into an rclpy message of ``type_name`` (imports rclpy lazily)."""
    from rclpy.serialization import deserialize_message  # noqa: PLC0415 - lazy rclpy

    return deserialize_message(data, message_class(type_name))


def serialize(message: Any) -> bytes:
    """Turn an rclpy message into CDR bytes (imports rclpy lazily)."""
    from rclpy.serialization import serialize_message  # noqa: PLC0415 - lazy rclpy

    data: bytes = serialize_message(message)
    return data


__all__ = ["deserialize", "message_class", "serialize"]
