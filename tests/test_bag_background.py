"""BackgroundBagWriter: BagWriter's file from a child process, its errors at once, a file that
outlives a killed parent, and a dead child named at the next hand-over."""

from __future__ import annotations

import os
import select
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from puma_bag import (
    BackgroundBagWriter,
    BagClosedError,
    BagReader,
    BagWriter,
    InvalidTimestampError,
    OutputExistsError,
    TopicConflictError,
    UnknownTopicError,
    WriterProcessError,
    offered_qos_yaml,
)

MS = 1_000_000
QOS = offered_qos_yaml([])
STRING = "std_msgs/msg/String"


def _exited_within(pid: int, timeout_s: float) -> bool:
    """Whether process ``pid`` (not necessarily our child) ends within ``timeout_s``."""
    try:
        fd = os.pidfd_open(pid)
    except ProcessLookupError:
        return True
    try:
        return bool(select.select([fd], [], [], timeout_s)[0])
    finally:
        os.close(fd)


def _fill(bag: BagWriter | BackgroundBagWriter) -> None:
    # 3000 messages over 3 s of log time on two topics, 0–49 bytes each, into chunks of at most
    # 20 kB: both chunk bounds (size and 1 s) are crossed, and many batches of 7.
    bag.add_topic("/a", STRING, QOS)
    bag.add_topic("/b", STRING, QOS)
    for k in range(3000):
        bag.write("/a" if k % 3 else "/b", bytes([k % 256]) * (k % 50), k * MS, k * MS)
    bag.close()


def test_the_file_is_byte_for_byte_what_bag_writer_writes(tmp_path: Path) -> None:
    # Same calls, same order, in the child: the same bytes (the file name, stored in the
    # rosbag2 metadata, is the same too).
    (tmp_path / "fg").mkdir()
    (tmp_path / "bg").mkdir()
    _fill(BagWriter(tmp_path / "fg" / "run.mcap", chunk_size=20_000))
    _fill(BackgroundBagWriter(tmp_path / "bg" / "run.mcap", chunk_size=20_000, batch_messages=7))
    written = (tmp_path / "bg" / "run.mcap").read_bytes()
    assert written == (tmp_path / "fg" / "run.mcap").read_bytes()
    with BagReader(tmp_path / "bg" / "run.mcap") as bag:
        assert not bag.truncated
        assert bag.message_count == 3000


def test_bad_calls_are_refused_at_once_with_bag_writers_errors(tmp_path: Path) -> None:
    (tmp_path / "taken.mcap").write_bytes(b"")
    with pytest.raises(OutputExistsError, match=r"taken\.mcap exists already"):
        BackgroundBagWriter(tmp_path / "taken.mcap")
    with pytest.raises(ValueError, match="compression='brotli' is not one of"):
        BackgroundBagWriter(tmp_path / "bad.mcap", compression="brotli")  # type: ignore[arg-type]
    bag = BackgroundBagWriter(tmp_path / "run.mcap")
    assert bag.add_topic("/a", STRING, QOS) == 1  # mcap numbers channels from 1
    with pytest.raises(TopicConflictError, match="'/a' is registered as 'std_msgs/msg/String'"):
        bag.add_topic("/a", "std_msgs/msg/Bool", QOS)
    with pytest.raises(UnknownTopicError, match="'/b' was not added"):
        bag.write("/b", b"x", 0, 0)
    with pytest.raises(InvalidTimestampError, match=r"log_time_ns=0\.5 for topic '/a'"):
        bag.write("/a", b"x", 0.5, 0)  # type: ignore[arg-type]
    bag.write("/a", b"x", 5 * MS, 5 * MS)
    bag.close()
    bag.close()  # again: nothing
    with pytest.raises(BagClosedError, match="is closed"):
        bag.write("/a", b"x", 10 * MS, 10 * MS)
    with BagReader(tmp_path / "run.mcap") as reader:
        assert [(m.topic, m.data, m.log_time) for m in reader.messages()] == [("/a", b"x", 5 * MS)]


_KILLED_PARENT = textwrap.dedent("""
    import os, signal, sys, time
    from puma_bag import BackgroundBagWriter
    bag = BackgroundBagWriter(sys.argv[1], batch_messages=1000, batch_age_s=0.05)
    print(bag.pid, flush=True)
    bag.add_topic("/a", "std_msgs/msg/String", "")
    bag.write("/a", b"1", 1, 1)
    time.sleep(0.1)
    bag.write("/a", b"2", 2, 2)   # the queue's first message is 0.1 s old: both handed over
    bag.write("/a", b"3", 3, 3)
    if sys.argv[2] == "hand_over":
        bag.hand_over()
    bag.write("/a", b"4", 4, 4)   # queued when the parent dies: lost
    os.kill(os.getpid(), signal.SIGKILL)
""")


@pytest.mark.parametrize(("last", "kept"), [("none", [b"1", b"2"]),
                                             ("hand_over", [b"1", b"2", b"3"])])
def test_a_killed_parent_leaves_a_finished_file_with_all_it_handed_over(
    tmp_path: Path, last: str, kept: list[bytes]
) -> None:
    path = tmp_path / "run.mcap"
    parent = subprocess.run([sys.executable, "-c", _KILLED_PARENT, str(path), last],
                            capture_output=True, text=True, timeout=60, check=False)
    assert parent.returncode == -signal.SIGKILL, parent.stderr
    assert parent.stderr == ""  # nor did the child, which shares it, say a word (no warning)
    assert _exited_within(int(parent.stdout), 10.0)  # the child saw its input end and finished
    with BagReader(path) as bag:
        assert not bag.truncated  # summary and footer written
        assert [m.data for m in bag.messages()] == kept


def test_a_dead_writer_process_is_a_named_error_at_the_next_hand_over(tmp_path: Path) -> None:
    bag = BackgroundBagWriter(tmp_path / "run.mcap")
    bag.add_topic("/a", STRING, QOS)
    os.kill(bag.pid, signal.SIGKILL)
    assert _exited_within(bag.pid, 10.0)
    bag.write("/a", b"x", 0, 0)  # queued: no error yet
    pattern = rf"writer process \(pid {bag.pid}\) of .*run.mcap exited with code -9; 1 messages"
    with pytest.raises(WriterProcessError, match=pattern):
        bag.hand_over()
    with pytest.raises(WriterProcessError, match=pattern):
        bag.close()  # the file could not be finished: said again
    assert bag.closed


def test_the_writer_process_outlives_sigint_and_sigterm(tmp_path: Path) -> None:
    # Ctrl-C in a terminal reaches the whole process group; the parent ends the file, not the
    # signal. The add_topic round trip after the signals proves the child read on.
    bag = BackgroundBagWriter(tmp_path / "run.mcap")
    os.kill(bag.pid, signal.SIGINT)
    os.kill(bag.pid, signal.SIGTERM)
    bag.add_topic("/a", STRING, QOS)
    bag.write("/a", b"x", 0, 0)
    bag.close()
    with BagReader(tmp_path / "run.mcap") as reader:
        assert reader.message_count == 1


def test_a_writer_process_that_stops_reading_is_killed_and_named_within_the_timeout(
    tmp_path: Path,
) -> None:
    # A stopped child (SIGSTOP: as good as hung) reads nothing: 64 kB a hand-over fills the
    # 1 MiB pipe within 17 writes, and the next hand-over waits reply_timeout_s (0.5 s), not
    # for ever, kills the child and names it.
    bag = BackgroundBagWriter(tmp_path / "run.mcap", batch_messages=1, reply_timeout_s=0.5)
    bag.add_topic("/a", STRING, QOS)
    os.kill(bag.pid, signal.SIGSTOP)
    pattern = rf"\(pid {bag.pid}\) of .*run.mcap did not read its input within 0.5 s and was killed"
    with pytest.raises(WriterProcessError, match=pattern):
        for k in range(100):
            bag.write("/a", bytes(64_000), k * MS, k * MS)
    assert _exited_within(bag.pid, 10.0)
    with pytest.raises(WriterProcessError, match=pattern):
        bag.close()
