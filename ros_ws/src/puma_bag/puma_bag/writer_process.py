"""The child process of :class:`~.background.BackgroundBagWriter`: a :class:`~.writer.BagWriter`
serving its parent's requests on stdin, answering on stdout. Run as
``python -m puma_bag.writer_process``; the package does not import it, so it runs once, as
``__main__``.

Protocol (each frame: a 4-byte little-endian length, then a pickle): ``("open", kwargs)``
first, then ``("add_topic", (name, type_name, qos_yaml, definition))``,
``("write", [(topic, data, log_ns, publish_ns), …])`` and ``("close", None)``. ``open``,
``add_topic`` and ``close`` are answered with ``("ok", value)`` or ``("error", exception)``;
a ``write`` that fails answers ``("failed", exception)`` at once and ends the child.

It ignores SIGINT and SIGTERM, which a terminal or a launcher may send to the whole process
group (the parent ends the file) and, at the end of its input (the parent is gone, SIGKILL
included), finishes the file with what it was handed.
"""

from __future__ import annotations

import contextlib
import os
import pickle
import signal
import sys
from collections.abc import Iterator
from typing import IO, Any

from .background import FRAME_LENGTH, encode_frame
from .writer import BagWriter


def _frames(stream: IO[bytes]) -> Iterator[tuple[str, Any]]:
    """The parent's requests, until the end of its input."""
    while True:
        header = stream.read(FRAME_LENGTH.size)
        if len(header) < FRAME_LENGTH.size:
            return
        (length,) = FRAME_LENGTH.unpack(header)
        body = stream.read(length)
        if len(body) < length:
            return
        yield pickle.loads(body)  # our own parent's request


def _reply(stream: IO[bytes], kind: str, value: object) -> None:
    try:
        frame = encode_frame((kind, value))
    except (pickle.PicklingError, TypeError, AttributeError):  # an exception that cannot cross
        frame = encode_frame((kind, RuntimeError(repr(value))))
    for piece in frame:
        stream.write(piece)
    stream.flush()


def serve(requests: IO[bytes], replies: IO[bytes]) -> int:
    """The child's loop: carry out the parent's requests; finish the file at the end of its
    input. Returns the exit code (0: file finished; 1: it could not be)."""
    bag: BagWriter | None = None
    try:
        for kind, payload in _frames(requests):
            if kind == "write" and bag is not None:
                try:
                    for message in payload:
                        bag.write(*message)
                except Exception as error:  # any error: handed to the parent
                    _reply(replies, "failed", error)
                    return 1
                continue
            try:
                if kind == "open":
                    bag = BagWriter(**payload)
                    answer: object = None
                elif kind == "add_topic" and bag is not None:
                    name, type_name, qos_yaml, definition = payload
                    answer = bag.add_topic(name, type_name, qos_yaml, definition=definition)
                elif kind == "close" and bag is not None:
                    bag.close()
                    _reply(replies, "ok", None)
                    return 0
                else:
                    raise ValueError(f"request {kind!r} out of order")
            except Exception as error:  # any error: handed to the parent
                _reply(replies, "error", error)
                if bag is None:
                    return 1
                continue
            _reply(replies, "ok", answer)
        return 0
    finally:
        if bag is not None and not bag.closed:
            with contextlib.suppress(Exception):
                bag.close()  # the parent is gone: keep what it handed over


def main() -> int:
    """``python -m puma_bag.writer_process``: serve the parent on stdin / stdout."""
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, signal.SIG_IGN)
    replies = os.fdopen(os.dup(sys.stdout.fileno()), "wb")
    os.dup2(sys.stderr.fileno(), sys.stdout.fileno())  # a stray print cannot corrupt answers
    return serve(sys.stdin.buffer, replies)


if __name__ == "__main__":
    sys.exit(main())


__all__ = ["main", "serve"]
