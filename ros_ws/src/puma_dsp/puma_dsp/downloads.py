"""Setpoint downloads decoded beside the 200 Hz loop, and handed to it whole.

Plain Python (no rclpy). A download of ``/upper/setpoints`` (a JointTrajectory's CDR bytes, up
to ten minutes of setpoints: 120 001 points, 12.5 MB) takes tens of milliseconds to decode and
check, several periods of h = 5 ms. :class:`Downloads` runs the node's ``decode`` on a thread
of its own, below the loop's priority, so the loop's callbacks keep their periods meanwhile
(:func:`decoding_policy`); the loop takes the finished
downloads at the start of a sample (:meth:`Downloads.take`), so a new table replaces the old
one between two samples, whole, never half-applied. ``background=False`` decodes at once, on
the caller's thread (lockstep: each download then lands at the same sample in every run).
"""

from __future__ import annotations

import contextlib
import os
import queue
import sys
import threading
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass

from puma_dsp.setpoints import JointTable

SWITCH_INTERVAL_S = 0.0005
"""The interpreter's thread switch interval while a decoding thread runs (s): how long the
loop's thread can wait for the GIL held by a decode (Python's default, 5 ms, is a period)."""


@dataclass(frozen=True, slots=True)
class Download:
    """One decoded download: its table (``None``: an empty trajectory, "stop and hold"), or the
    sentence saying why it was refused (then ``table`` is ``None`` too)."""

    table: JointTable | None
    refusal: str = ""


class Downloads:
    """Decodes downloads in order, on a thread of its own unless ``background`` is false.

    ``decode(data)`` returns the table, or ``None`` for an empty trajectory, or raises one of
    ``refused`` (whose message becomes :attr:`Download.refusal`); any other exception is a
    refusal too, so that the thread never dies.
    """

    def __init__(
        self,
        decode: Callable[[bytes], JointTable | None],
        refused: tuple[type[Exception], ...],
        *,
        background: bool,
    ) -> None:
        self._decode = decode
        self._refused = refused
        self._done: deque[Download] = deque()
        self._queue: queue.SimpleQueue[bytes | None] | None = None
        self._thread: threading.Thread | None = None
        if background:
            sys.setswitchinterval(min(sys.getswitchinterval(), SWITCH_INTERVAL_S))
            self._queue = queue.SimpleQueue()
            self._thread = threading.Thread(target=self._run, name="setpoints", daemon=True)
            self._thread.start()

    def submit(self, data: bytes) -> None:
        """Queue a download's bytes (decoded at once if not ``background``)."""
        if self._queue is None:
            self._done.append(self._decoded(data))
        else:
            self._queue.put(data)

    def take(self) -> list[Download]:
        """The downloads decoded since the last call, oldest first."""
        taken = []
        while self._done:
            taken.append(self._done.popleft())
        return taken

    def close(self, timeout_s: float = 1.0) -> None:
        """Stop the thread after the download in hand (waits at most ``timeout_s``)."""
        if self._queue is not None and self._thread is not None:
            self._queue.put(None)
            self._thread.join(timeout_s)

    def _decoded(self, data: bytes) -> Download:
        try:
            return Download(self._decode(data))
        except self._refused as error:
            return Download(None, str(error))
        except Exception as error:  # a bad download must not end the thread
            return Download(None, f"{type(error).__name__}: {error}")

    def _run(self) -> None:
        assert self._queue is not None
        while (data := self._queue.get()) is not None:
            decoding_policy()
            self._done.append(self._decoded(data))


DECODING_PRIORITY = 1
"""SCHED_FIFO priority of a decoding thread whose loop runs under SCHED_FIFO: the lowest."""


def decoding_policy() -> None:
    """Put the calling (decoding) thread at SCHED_FIFO :data:`DECODING_PRIORITY` if it runs
    under SCHED_FIFO (a thread the loop's real-time threads started inherits their priority),
    else leave it as it is.

    Below the loop, which preempts it at once; but above every ordinary process. The decode
    holds the interpreter's lock between switches, so under SCHED_OTHER it could be
    descheduled holding it, behind the other processes a download wakes at once (the other
    DSPs, the recorder, the upper level), while its own loop thread waited for the lock: a
    7230-point download then stalled the loops for 21-29 ms, past the card's 15-ms watchdog.
    At the lowest real-time priority it is descheduled only by real-time threads, whose bursts
    are short, and it gives the lock up within :data:`SWITCH_INTERVAL_S`. On other systems,
    or where the change is refused, nothing.
    """
    with contextlib.suppress(AttributeError, OSError):
        if os.sched_getscheduler(0) == os.SCHED_FIFO:
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(DECODING_PRIORITY))


__all__ = ["DECODING_PRIORITY", "SWITCH_INTERVAL_S", "Download", "Downloads", "decoding_policy"]
