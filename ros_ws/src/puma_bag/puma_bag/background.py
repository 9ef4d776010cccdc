"""A :class:`~.writer.BagWriter` in a process of its own, so that its caller only queues.

Putting a message into an MCAP chunk, and compressing the chunk when it closes, is Python work
that would otherwise run on the recorder's callback thread (in a composed graph, the loop's only
thread). As in rosbag2, whose ``SequentialWriter`` hands its message cache to a consumer thread,
the work goes elsewhere; a Python thread would need the GIL the graph runs on, so the consumer is
a child process, ``python -m puma_bag.writer_process`` (protocol there), running a
:class:`~.writer.BagWriter` with the same calls in the same order: the file is byte for byte what
:class:`~.writer.BagWriter` writes.

:meth:`BackgroundBagWriter.write` checks the topic and the times at once and queues the message;
the queue goes to the child at ``batch_messages`` messages, at ``batch_age_s``, on
:meth:`~BackgroundBagWriter.hand_over` and on close. A failed or silent child raises
:class:`~.errors.WriterProcessError` at the next hand-over. If the parent dies, the child
finishes the file with what it was handed: only the parent's queue is lost.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import pickle
import select
import struct
import subprocess
import sys
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, Final

from .closing import Closing
from .errors import BagClosedError, UnknownTopicError, WriterProcessError
from .schema import MessageDefinition
from .writer import (
    DEFAULT_CHUNK_DURATION_NS,
    DEFAULT_CHUNK_SIZE,
    Compression,
    message_times,
)

MODULE: Final = "puma_bag.writer_process"
"""What the child runs (``python -m``); also how to find it (``pgrep -f``)."""
FRAME_LENGTH: Final = struct.Struct("<I")
"""Each frame on the pipes: this length (4 bytes, little-endian), then a pickle."""
_PIPE_BYTES: Final = 1 << 20
"""Pipe capacity asked for (Linux ``F_SETPIPE_SZ``; 1 MiB is the unprivileged maximum): while
the child compresses a chunk the parent goes on queueing without blocking."""
_EXIT_TIMEOUT_S: Final = 5.0

Message = tuple[str, bytes, int, int]


class BackgroundBagWriter(Closing):
    """Write one MCAP file in rosbag2's layout from a child process.

    Takes :class:`~.writer.BagWriter`'s arguments (a path only: a file object cannot cross to
    the child) and answers its calls the same way, plus:

    batch_messages:
        Hand the queue to the child once it holds this many messages (default 256).
    batch_age_s:
        ... or once its first message has waited this long (wall s, default 0.1).
    reply_timeout_s:
        How long opening, adding a topic and closing may take the child, and how long its
        input pipe may stay full (wall s, default 30).
    """

    def __init__(
        self,
        output: str | os.PathLike[str],
        *,
        chunk_duration_ns: int = DEFAULT_CHUNK_DURATION_NS,
        chunk_size: int = DEFAULT_CHUNK_SIZE,
        compression: Compression = "zstd",
        share_dirs: Sequence[str | os.PathLike[str]] | None = None,
        ros_distro: str | None = None,
        custom_data: Mapping[str, str] | None = None,
        overwrite: bool = False,
        batch_messages: int = 256,
        batch_age_s: float = 0.1,
        reply_timeout_s: float = 30.0,
    ) -> None:
        if batch_messages < 1 or not batch_age_s > 0.0 or not reply_timeout_s > 0.0:
            raise ValueError(
                f"batch_messages={batch_messages}, batch_age_s={batch_age_s} and "
                f"reply_timeout_s={reply_timeout_s} must all be positive."
            )
        self.path = Path(output)
        self._batch = int(batch_messages)
        self._age_ns = round(batch_age_s * 1e9)
        self._timeout_s = float(reply_timeout_s)
        self._topics: set[str] = set()
        self._queue: list[Message] = []
        self._queued_ns = 0  # steady time the queue's first message came
        self._count = 0
        self._closed = False
        self._failure: WriterProcessError | None = None
        self._process = subprocess.Popen(
            [sys.executable, "-m", MODULE], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
            bufsize=0, env=_child_environment(),
        )
        assert self._process.stdin is not None and self._process.stdout is not None
        self._requests = self._process.stdin.fileno()
        self._replies = self._process.stdout.fileno()
        _widen_pipe(self._requests)
        os.set_blocking(self._requests, False)  # a full pipe waits with a deadline
        options = {
            "output": self.path, "chunk_duration_ns": chunk_duration_ns,
            "chunk_size": chunk_size, "compression": compression, "share_dirs": share_dirs,
            "ros_distro": ros_distro, "custom_data": custom_data, "overwrite": overwrite,
        }
        try:
            self._request(("open", options))
        except BaseException:
            self._closed = True
            self._end_child()
            raise

    @property
    def pid(self) -> int:
        """The writer process's id."""
        return self._process.pid

    def add_topic(
        self,
        name: str,
        type_name: str,
        qos_yaml: str,
        *,
        definition: MessageDefinition | None = None,
    ) -> int:
        """:meth:`.BagWriter.add_topic`, done by the child; its errors are raised here."""
        self._check_open()
        self.hand_over()  # the child sees every call in the order it was made
        channel = self._request(("add_topic", (name, type_name, qos_yaml, definition)))
        self._topics.add(name)
        return int(channel)

    def write(
        self,
        topic: str,
        data: bytes,
        log_time_ns: int,
        publish_time_ns: int,
    ) -> None:
        """Queue one CDR-serialised message (see :meth:`.BagWriter.write`: the same checks and
        named errors, at once); hand the queue over if it is full or old enough."""
        if topic not in self._topics:
            self._check_open()
            raise UnknownTopicError(f"Topic {topic!r} was not added with add_topic() first.")
        if self._closed:
            self._check_open()
        log, publish = message_times(topic, log_time_ns, publish_time_ns)
        queue = self._queue
        if not queue:
            self._queued_ns = time.monotonic_ns()
        queue.append((topic, data if type(data) is bytes else bytes(data), log, publish))
        self._count += 1
        if len(queue) >= self._batch or time.monotonic_ns() - self._queued_ns >= self._age_ns:
            self.hand_over()

    def hand_over(self) -> None:
        """Send the queued messages to the child now (chunks close where they would anyway)."""
        self._check_open()
        if self._failure is not None:
            raise self._failure
        if self._queue:
            batch, self._queue = self._queue, []
            self._send(("write", batch))
            if select.select([self._replies], [], [], 0.0)[0]:  # only a failed write answers
                self._answer()

    @property
    def message_count(self) -> int:
        """Messages written (queued included) so far."""
        return self._count

    @property
    def closed(self) -> bool:
        """Whether :meth:`close` was called."""
        return self._closed

    def close(self) -> None:
        """Hand over the queue, finish the file and wait for the child to exit.

        Raises :class:`~.errors.WriterProcessError` if the file could not be finished (also
        for a failure raised before). Calling it again does nothing.
        """
        if self._closed:
            return
        try:
            if self._failure is None:
                self.hand_over()
                self._request(("close", None))
        finally:
            self._closed = True
            self._end_child()
        if self._failure is not None:
            raise self._failure

    # -- internals ----------------------------------------------------------------------------

    def _check_open(self) -> None:
        if self._closed:
            raise BagClosedError(f"BackgroundBagWriter for {self.path} is closed.")

    def _request(self, message: tuple[str, Any]) -> Any:
        """Send ``message`` and return the child's answer (its error raised here)."""
        if self._failure is not None:
            raise self._failure
        self._send(message)
        return self._answer()

    def _send(self, message: tuple[str, Any]) -> None:
        """Write one frame; a child that takes none of it for ``reply_timeout_s`` (a full
        pipe: stopped, hung) is killed and raises."""
        deadline = time.monotonic() + self._timeout_s
        try:
            for piece in encode_frame(message):  # not joined: a large message is not copied
                rest = memoryview(piece)
                while rest:
                    try:
                        rest = rest[os.write(self._requests, rest):]
                        deadline = time.monotonic() + self._timeout_s
                    except BlockingIOError:
                        self._wait(self._requests, deadline, "did not read its input")
        except BrokenPipeError:
            self._answer()  # the child's last word (a failed write) or its exit code
            raise self._fail("stopped reading its input") from None

    def _wait(self, fd: int, deadline: float, what: str) -> None:
        """Wait until the pipe ``fd`` can be read (the answers) or written (the requests); at
        ``deadline`` kill the child and raise."""
        remaining = deadline - time.monotonic()
        readers, writers = ([fd], []) if fd == self._replies else ([], [fd])
        if remaining <= 0.0 or not any(select.select(readers, writers, [], remaining)[:2]):
            self._process.kill()
            raise self._fail(f"{what} within {self._timeout_s:g} s and was killed")

    def _answer(self) -> Any:
        """Read one answer: its value, or raise its error (a failed write: for good)."""
        header = self._read(FRAME_LENGTH.size)
        if header is None:
            raise self._fail(f"exited with code {self._process.wait(_EXIT_TIMEOUT_S)}")
        (length,) = FRAME_LENGTH.unpack(header)
        body = self._read(length)
        if body is None:
            raise self._fail("exited in the middle of an answer")
        kind, value = pickle.loads(body)  # our own child's answer
        if kind == "ok":
            return value
        if kind == "error":
            raise value
        raise self._fail(f"failed: {value!r}") from value

    def _read(self, size: int) -> bytes | None:
        """``size`` bytes of the child's answer; None at its end; the timeout raises."""
        data = bytearray()
        deadline = time.monotonic() + self._timeout_s
        while len(data) < size:
            self._wait(self._replies, deadline, "did not answer")
            piece = os.read(self._replies, size - len(data))
            if not piece:
                return None
            data += piece
        return bytes(data)

    def _fail(self, what: str) -> WriterProcessError:
        """Remember (and return) the child's failure; make sure it is gone."""
        if self._failure is None:
            self._failure = WriterProcessError(
                f"the writer process (pid {self.pid}) of {self.path} {what}; "
                f"{self._count} messages were given to it or queued"
            )
        self._end_child()
        return self._failure

    def _end_child(self) -> None:
        """Close the pipes and reap the child (killed if it does not exit in time)."""
        for stream in (self._process.stdin, self._process.stdout):
            if stream is not None:
                stream.close()
        try:
            self._process.wait(_EXIT_TIMEOUT_S)
        except subprocess.TimeoutExpired:
            self._process.kill()
            self._process.wait(_EXIT_TIMEOUT_S)


def encode_frame(message: object) -> tuple[bytes, bytes]:
    """One frame of the protocol, to be written in turn: :data:`FRAME_LENGTH` of the pickle,
    and the pickle."""
    data = pickle.dumps(message, protocol=pickle.HIGHEST_PROTOCOL)
    return FRAME_LENGTH.pack(len(data)), data


def _child_environment() -> dict[str, str]:
    """This environment, with the directory holding this package first on the child's path."""
    root = str(Path(__file__).resolve().parents[2])
    path = os.environ.get("PYTHONPATH")
    return {**os.environ, "PYTHONPATH": root if not path else os.pathsep.join((root, path))}


def _widen_pipe(fd: int) -> None:
    """Ask for :data:`_PIPE_BYTES` of pipe buffer (Linux); keep the default if refused."""
    setpipe = getattr(fcntl, "F_SETPIPE_SZ", None)
    if setpipe is not None:
        with contextlib.suppress(OSError):
            fcntl.fcntl(fd, setpipe, _PIPE_BYTES)


__all__ = ["FRAME_LENGTH", "MODULE", "BackgroundBagWriter", "encode_frame"]
