"""Real-time scheduling of a process's threads (Linux ``SCHED_FIFO``): the priority check,
setting it, and asking the host whether it grants it. Plain ``os`` calls, no rclpy; the nodes
apply it through :func:`puma_runtime.node.prioritise`.
"""

from __future__ import annotations

import contextlib
import os
import threading
from typing import Any


def realtime_priority(priority: int, *, every_thread: bool = False) -> str:
    """Put the calling thread, or with ``every_thread`` every thread of the process, under
    ``SCHED_FIFO`` at ``priority`` (1..99).

    What ros2_control's controller manager does for its update loop (``thread_priority``, 50
    by default): a node's executor thread, which runs its timers, then preempts the ordinary
    processes sharing the cores; the node's DDS threads keep their policy. ``every_thread``
    takes them too (and the threads they start later, which inherit it): a lockstep step is
    a chain of deliveries, and each is a wake of the reader's DDS thread before its
    executor's. Returns "" when set, else the sentence saying why not (no CAP_SYS_NICE or
    rtprio limit, or not Linux); the threads then run as before.
    """
    if not 1 <= priority <= 99:
        return f"thread_priority {priority!r} is not 1..99 (SCHED_FIFO)"
    threads = sorted(int(t) for t in os.listdir("/proc/self/task")) if every_thread else [0]
    try:
        for tid in threads:
            with contextlib.suppress(ProcessLookupError):  # a thread that has just ended
                os.sched_setscheduler(tid, os.SCHED_FIFO, os.sched_param(priority))
    except (OSError, AttributeError) as error:
        return (f"SCHED_FIFO priority {priority} refused ({error}); running unprioritised "
                "(grant CAP_SYS_NICE or an rtprio limit, e.g. in /etc/security/limits.conf)")
    return ""


def realtime_refusal(priority: int) -> str:
    """What :func:`realtime_priority` says on this host: "" if it grants ``priority``, else
    the sentence why not. Asked on a thread of its own, which then ends, so nothing else of
    the process changes."""
    said: list[str] = []
    thread = threading.Thread(target=lambda: said.append(realtime_priority(priority)))
    thread.start()
    thread.join()
    return said[0]


def is_priority(value: object) -> bool:
    """Whether ``value`` is a SCHED_FIFO priority 1..99 or 0 (off)."""
    return not isinstance(value, bool) and isinstance(value, int) and 0 <= value <= 99


def check_priority(parameter: str, priority: Any) -> int:
    """``priority`` if it :func:`is_priority`; else ``ValueError`` naming ``parameter`` (a
    node refuses to start on it)."""
    if not is_priority(priority):
        raise ValueError(
            f"parameter {parameter}: {priority!r} is not a SCHED_FIFO priority 1..99 (0 = off)"
        )
    return int(priority)  # an int by the check


__all__ = ["check_priority", "is_priority", "realtime_priority", "realtime_refusal"]
