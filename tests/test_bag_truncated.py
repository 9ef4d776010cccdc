"""BagReader on files cut short: a recorder killed mid-way leaves no summary and a partial tail.

The writer closes a chunk before it spans 1 s of log time and hands it to the OS, so what is
on disk at any moment is: magic, header, metadata, complete chunks (+ message indexes), maybe
part of the next record. The reader must recover every complete chunk and say so.
"""

from __future__ import annotations

import io
import random
from pathlib import Path
from typing import Any

import pytest
from mcap.reader import make_reader
from mcap.writer import IndexType, Writer

from puma_bag import BagMessage, BagReader, BagWriter, CorruptBagError, offered_qos_yaml

MS = 1_000_000
QOS = offered_qos_yaml([])
TOPICS = {
    "/joint_states": "sensor_msgs/msg/JointState",
    "/clock": "rosgraph_msgs/msg/Clock",
    "/diagnostics": "diagnostic_msgs/msg/DiagnosticArray",
}


def _recording(seconds: float = 5.0) -> bytes:
    """A complete file: three topics at 200, 100 and 10 Hz, payloads that name themselves."""
    buffer = io.BytesIO()
    with BagWriter(buffer) as bag:
        for name, type_name in TOPICS.items():
            bag.add_topic(name, type_name, QOS)
        for k in range(int(seconds * 200)):
            t = k * 5 * MS
            bag.write("/joint_states", b"js%d" % k, t, t)
            if k % 2 == 0:
                bag.write("/clock", b"clock%d" % k, t, t)
            if k % 20 == 0:
                bag.write("/diagnostics", b"diag%d" % k, t, t + 1)
    return buffer.getvalue()


FULL = _recording()
ALL: list[BagMessage] = list(BagReader(io.BytesIO(FULL)).messages())


def _chunk_ends() -> list[int]:
    summary = make_reader(io.BytesIO(FULL)).get_summary()
    assert summary is not None
    return [c.chunk_start_offset + c.chunk_length for c in summary.chunk_indexes]


def test_the_reference_recording_is_complete() -> None:
    # 5 s: 1000 joint states, 500 clocks, 50 diagnostics, in 5 chunks of < 1 s each.
    reader = BagReader(io.BytesIO(FULL))
    assert not reader.truncated
    assert reader.message_count == len(ALL) == 1550
    assert len(_chunk_ends()) == 5


def test_a_cut_right_after_a_chunk_recovers_exactly_the_chunks_before_it() -> None:
    # Chunk i holds log times [i s, i+1 s): 200 joint states + 100 clocks + 10 diagnostics.
    for i, end in enumerate(_chunk_ends()):
        reader = BagReader(io.BytesIO(FULL[:end]))
        assert reader.truncated
        assert reader.message_count == 310 * (i + 1)
        assert list(reader.messages()) == ALL[: 310 * (i + 1)]
        assert reader.recovered_bytes == end
        assert reader.topics["/joint_states"].message_count == 200 * (i + 1)
        assert reader.end_time_ns == (i + 1) * 1000 * MS - 5 * MS


def test_random_cuts_never_crash_and_always_yield_a_prefix() -> None:
    rng = random.Random(560)
    cuts = sorted({0, 1, 7, 8, 9, len(FULL) - 1, *rng.sample(range(len(FULL)), 400)})
    ends = _chunk_ends()
    for cut in cuts:
        reader = BagReader(io.BytesIO(FULL[:cut]))
        messages = list(reader.messages())
        assert reader.truncated, cut
        assert messages == ALL[: len(messages)], cut
        assert reader.message_count == len(messages), cut
        assert reader.recovered_bytes <= cut
        # Every chunk that ends at or before the cut is recovered (message indexes may not be).
        complete_chunks = sum(1 for end in ends if end <= cut)
        assert len(messages) == 310 * complete_chunks, cut
        assert "is truncated" in reader.status
        assert f"recovered {len(messages)} messages" in reader.status


def test_a_cut_in_the_summary_recovers_everything() -> None:
    summary_start = int.from_bytes(FULL[-8 - 20 : -8 - 12], "little")  # footer.summary_start
    reader = BagReader(io.BytesIO(FULL[: summary_start + 10]))
    assert reader.truncated
    assert list(reader.messages()) == ALL
    assert reader.bag_metadata is not None and reader.bag_metadata["message_count"] == 1550


@pytest.mark.parametrize("content", [b"", b"\x89", b"\x89MCAP0\r"])
def test_a_cut_inside_the_magic_is_an_empty_truncated_file(content: bytes) -> None:
    reader = BagReader(io.BytesIO(content))
    assert reader.truncated
    assert (reader.message_count, reader.topics, list(reader.messages())) == (0, {}, [])


def test_a_writer_that_is_never_closed_leaves_a_file_readable_up_to_its_last_chunk(
    tmp_path: Path,
) -> None:
    # What a SIGKILL leaves: the bytes the writer has handed to the OS. 2.5 s at 100 Hz: the
    # chunks [0, 0.99] and [1, 1.99] were flushed when 1.00 s and 2.00 s arrived; the last 50
    # messages are still in memory. Recovered: 200 messages, in order.
    path = tmp_path / "killed.mcap"
    bag = BagWriter(path)
    bag.add_topic("/joint_states", TOPICS["/joint_states"], QOS)
    for k in range(250):
        bag.write("/joint_states", b"%d" % k, k * 10 * MS, k * 10 * MS)
    reader = BagReader(path)
    assert reader.truncated
    assert [m.data for m in reader.messages()] == [b"%d" % k for k in range(200)]
    assert reader.topics["/joint_states"].type == TOPICS["/joint_states"]
    assert reader.profile == "ros2"
    # The metadata record written at open is there (no messages yet, as in rosbag2).
    assert reader.bag_metadata is not None and reader.bag_metadata["message_count"] == 0
    assert reader.status.startswith(f"{path} is truncated (no valid summary): recovered 200")
    reader.close()
    bag.close()
    assert not BagReader(path).truncated


@pytest.mark.parametrize(
    "options",
    [
        {"use_statistics": False},  # summary without statistics: counted from the chunks
        {  # no summary section at all: footer.summary_start == 0, records are scanned
            "use_statistics": False,
            "repeat_channels": False,
            "repeat_schemas": False,
            "index_types": IndexType.NONE,
            "use_summary_offsets": False,
        },
    ],
)
def test_a_complete_file_without_statistics_or_summary_is_not_truncated(
    options: dict[str, Any],
) -> None:
    buffer = io.BytesIO()
    writer = Writer(buffer, **options)
    writer.start(profile="ros2", library="test")
    schema = writer.register_schema("sensor_msgs/msg/JointState", "ros2msg", b"")
    channel = writer.register_channel("/joint_states", "cdr", schema)
    for t in (3, 1, 2):
        writer.add_message(channel, t, b"%d" % t, t)
    writer.finish()  # type: ignore[no-untyped-call]
    reader = BagReader(io.BytesIO(buffer.getvalue()))
    assert not reader.truncated
    assert reader.topics["/joint_states"].message_count == 3
    assert [m.log_time for m in reader.messages()] == [1, 2, 3]


def test_messages_outside_chunks_are_read_too() -> None:
    buffer = io.BytesIO()
    writer = Writer(buffer, use_chunking=False)
    writer.start(profile="ros2", library="test")
    schema = writer.register_schema("rosgraph_msgs/msg/Clock", "ros2msg", b"")
    channel = writer.register_channel("/clock", "cdr", schema)
    for t in range(5):
        writer.add_message(channel, t, b"%d" % t, t)
    complete = buffer.getvalue() + b""
    writer.finish()  # type: ignore[no-untyped-call]
    assert [m.data for m in BagReader(io.BytesIO(buffer.getvalue())).messages()] == [
        b"0", b"1", b"2", b"3", b"4",
    ]  # fmt: skip
    cut = BagReader(io.BytesIO(complete[:-3]))  # the last message record is incomplete
    assert cut.truncated and [m.data for m in cut.messages()] == [b"0", b"1", b"2", b"3"]


def test_a_damaged_chunk_in_a_complete_file_is_a_named_error() -> None:
    # Flip one byte inside the first chunk's compressed records: its CRC-32 then fails.
    summary = make_reader(io.BytesIO(FULL)).get_summary()
    assert summary is not None
    first = summary.chunk_indexes[0]
    damaged = bytearray(FULL)
    damaged[first.chunk_start_offset + first.chunk_length // 2] ^= 0xFF
    reader = BagReader(io.BytesIO(bytes(damaged)))
    assert not reader.truncated  # the summary is intact
    with pytest.raises(CorruptBagError, match=f"chunk at byte {first.chunk_start_offset} "):
        list(reader.messages())


def test_a_damaged_chunk_in_a_truncated_file_ends_the_recovery() -> None:
    # Without a summary the scan stops at the damaged chunk: chunks 0 and 1 are recovered.
    summary = make_reader(io.BytesIO(FULL)).get_summary()
    assert summary is not None
    third = summary.chunk_indexes[2]
    damaged = bytearray(FULL[: summary.chunk_indexes[4].chunk_start_offset])
    damaged[third.chunk_start_offset + third.chunk_length // 2] ^= 0xFF
    reader = BagReader(io.BytesIO(bytes(damaged)))
    assert reader.truncated
    assert list(reader.messages()) == ALL[: 2 * 310]
