"""diagnostic_msgs ↔ plain values: the per-node status every node publishes on /diagnostics.

Levels as diagnostic_msgs defines them (OK 0, WARN 1, ERROR 2, STALE 3); ``values`` are
key/value strings. Every status published carries one more value, ``process``: the host and
process id of its publisher (``arm-pc:4711``), so a node heard under a name of the run but from
another process is known to belong to another graph on the domain (a node that ended is no
longer heard, though discovery may still list it). Imports the message classes, never an rclpy
node.
"""

from __future__ import annotations

import functools
import os
import socket
from collections.abc import Mapping
from typing import Any, Final, NamedTuple

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

from puma_msgs_py.codecs.messages import make_header
from puma_msgs_py.codecs.stamps import stamp_to_ns

OK: Final = 0
WARN: Final = 1
ERROR: Final = 2
LEVEL_NAMES: Final = {OK: "OK", WARN: "WARN", ERROR: "ERROR", 3: "STALE"}


class Status(NamedTuple):
    """One node's status: ``level`` (OK/WARN/ERROR), one-sentence ``message``, values."""

    name: str
    level: int
    message: str
    values: dict[str, str]
    hardware_id: str = ""
    #: ``host:pid`` of the process that published it ("" until published; see the module notes)
    process: str = ""


#: The value key of :attr:`Status.process` in a ``DiagnosticStatus``.
PROCESS_KEY: Final = "process"


@functools.cache
def _host() -> str:
    return socket.gethostname()


def process_id(pid: int | None = None) -> str:
    """``host:pid`` of process ``pid`` of this host, by default the calling process (read at
    each call: a forked child has its own)."""
    return f"{_host()}:{os.getpid() if pid is None else pid}"


def status_to_msg(status: Status) -> Any:
    """A ``diagnostic_msgs/DiagnosticStatus``, its ``process`` value the calling process's."""
    values = [KeyValue(key=k, value=v) for k, v in status.values.items()]
    values.append(KeyValue(key=PROCESS_KEY, value=process_id()))
    return DiagnosticStatus(
        level=bytes([status.level]),
        name=status.name,
        message=status.message,
        hardware_id=status.hardware_id,
        values=values,
    )


def status_from_msg(msg: Any) -> Status:
    """Decode a ``DiagnosticStatus`` (level as an int)."""
    level = msg.level
    level_int = level[0] if isinstance(level, bytes | bytearray) else int(level)
    values = {kv.key: kv.value for kv in msg.values}
    process = values.pop(PROCESS_KEY, "")
    return Status(msg.name, level_int, msg.message, values, msg.hardware_id, process)


def diagnostics_to_msg(stamp_ns: int, statuses: list[Status]) -> Any:
    """A ``diagnostic_msgs/DiagnosticArray`` stamped ``stamp_ns``."""
    return DiagnosticArray(
        header=make_header(stamp_ns), status=[status_to_msg(s) for s in statuses]
    )


def diagnostics_from_msg(msg: Any) -> tuple[int, list[Status]]:
    """Decode a ``DiagnosticArray`` into (stamp ns, statuses)."""
    return stamp_to_ns(msg.header.stamp), [status_from_msg(s) for s in msg.status]


def status_values(values: Mapping[str, object]) -> dict[str, str]:
    """``values`` with every value turned into its string."""
    return {key: str(value) for key, value in values.items()}


__all__ = [
    "ERROR",
    "LEVEL_NAMES",
    "OK",
    "PROCESS_KEY",
    "WARN",
    "Status",
    "diagnostics_from_msg",
    "diagnostics_to_msg",
    "process_id",
    "status_from_msg",
    "status_to_msg",
    "status_values",
]
