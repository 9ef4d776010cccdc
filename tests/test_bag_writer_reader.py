"""BagWriter / BagReader: rosbag2's MCAP layout, round trips, chunking and named errors.

Payloads are opaque bytes here (the bag never decodes CDR); real messages are in
test_bag_interop.py.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader

from puma_bag import (
    BagClosedError,
    BagReader,
    BagWriter,
    InvalidQosError,
    InvalidTimestampError,
    NotMcapError,
    OutputExistsError,
    TopicConflictError,
    UnknownTopicError,
    offered_qos_yaml,
    parse_offered_qos,
)
from puma_bag.qos import QOS_KEYS

MS = 1_000_000
S = 1_000_000_000
JS, CLOCK = "sensor_msgs/msg/JointState", "rosgraph_msgs/msg/Clock"
PROFILE = {
    "history": "keep_last",
    "depth": 10,
    "reliability": "reliable",
    "durability": "volatile",
    "deadline": {"sec": 9223372036, "nsec": 854775807},
    "lifespan": {"sec": 9223372036, "nsec": 854775807},
    "liveliness": "automatic",
    "liveliness_lease_duration": {"sec": 9223372036, "nsec": 854775807},
    "avoid_ros_namespace_conventions": False,
}
QOS = offered_qos_yaml([PROFILE])


def _two_topic_bag(buffer: io.BytesIO, seconds: float = 2.0) -> list[tuple[str, int, bytes]]:
    """/joint_states at 100 Hz and /clock at 10 Hz; returns (topic, log time, data) written."""
    written = []
    with BagWriter(buffer) as bag:
        bag.add_topic("/joint_states", JS, QOS)
        bag.add_topic("/clock", CLOCK, QOS)
        for k in range(int(seconds * 100)):
            t = k * 10 * MS
            data = b"js%05d" % k
            bag.write("/joint_states", data, log_time_ns=t, publish_time_ns=t)
            written.append(("/joint_states", t, data))
            if k % 10 == 0:
                bag.write("/clock", b"clock%03d" % k, log_time_ns=t, publish_time_ns=t)
                written.append(("/clock", t, b"clock%03d" % k))
    return written


def test_round_trip_keeps_topics_counts_times_and_bytes() -> None:
    buffer = io.BytesIO()
    written = _two_topic_bag(buffer)
    reader = BagReader(io.BytesIO(buffer.getvalue()))
    # 2 s at 100 Hz: 200 joint states, one clock every 10th: 20; last log time 199 * 10 ms.
    assert {n: t.message_count for n, t in reader.topics.items()} == {
        "/joint_states": 200,
        "/clock": 20,
    }
    assert {n: t.type for n, t in reader.topics.items()} == {"/joint_states": JS, "/clock": CLOCK}
    assert reader.message_count == 220
    assert (reader.start_time_ns, reader.end_time_ns) == (0, 1990 * MS)
    assert reader.duration_ns == 1990 * MS
    assert not reader.truncated
    assert [(m.topic, m.log_time, m.data) for m in reader.messages()] == written
    assert reader.status.endswith("220 messages on 2 topics over 1.990 s.")


def test_header_schemas_and_channels_follow_rosbag2() -> None:
    buffer = io.BytesIO()
    _two_topic_bag(buffer)
    mcap = make_reader(io.BytesIO(buffer.getvalue()))
    header, summary = mcap.get_header(), mcap.get_summary()
    assert summary is not None
    assert header.profile == "ros2"
    assert header.library.startswith("puma_bag ")
    assert sorted((s.name, s.encoding) for s in summary.schemas.values()) == [
        (CLOCK, "ros2msg"),
        (JS, "ros2msg"),
    ]
    channels = {c.topic: c for c in summary.channels.values()}
    assert set(channels) == {"/joint_states", "/clock"}  # one channel per topic
    for channel in channels.values():
        assert channel.message_encoding == "cdr"
        assert set(channel.metadata) == {"offered_qos_profiles", "topic_type_hash"}
        assert channel.metadata["offered_qos_profiles"] == QOS
        assert channel.metadata["topic_type_hash"].startswith("RIHS01_")
    assert summary.statistics is not None and summary.statistics.message_count == 220
    assert all(i.compression == "zstd" for i in summary.chunk_indexes)
    assert all(i.message_index_offsets for i in summary.chunk_indexes)


def test_sequence_numbers_count_per_channel_from_one() -> None:
    buffer = io.BytesIO()
    _two_topic_bag(buffer)
    sequences: dict[str, list[int]] = {}
    for _, channel, message in make_reader(io.BytesIO(buffer.getvalue())).iter_messages():
        sequences.setdefault(channel.topic, []).append(message.sequence)
    assert sequences == {"/joint_states": list(range(1, 201)), "/clock": list(range(1, 21))}


def test_rosbag2_metadata_record_is_written_on_open_and_on_close() -> None:
    buffer = io.BytesIO()
    _two_topic_bag(buffer)
    records = [
        m for m in make_reader(io.BytesIO(buffer.getvalue())).iter_metadata() if m.name == "rosbag2"
    ]
    assert [set(r.metadata) for r in records] == [{"serialized_metadata"}] * 2
    first, last = (yaml.safe_load(r.metadata["serialized_metadata"]) for r in records)
    # rosbag2 opens with no messages and starting_time = INT64_MAX.
    assert first["message_count"] == 0
    assert first["starting_time"] == {"nanoseconds_since_epoch": 2**63 - 1}
    # No "rosbag2_bagfile_information" root key: that wrapper is only in metadata.yaml.
    assert list(last) == [
        "version", "storage_identifier", "duration", "starting_time", "message_count",
        "topics_with_message_count", "compression_format", "compression_mode",
        "relative_file_paths", "files", "custom_data", "ros_distro",
    ]  # fmt: skip
    assert last["version"] == 9 and last["storage_identifier"] == "mcap"
    assert last["message_count"] == 220
    assert last["duration"] == {"nanoseconds": 1990 * MS}
    assert last["starting_time"] == {"nanoseconds_since_epoch": 0}
    topics = {t["topic_metadata"]["name"]: t for t in last["topics_with_message_count"]}
    assert topics["/clock"]["message_count"] == 20
    metadata = topics["/joint_states"]["topic_metadata"]
    assert metadata["offered_qos_profiles"] == [PROFILE]  # version 9: a YAML list, not text
    assert metadata["serialization_format"] == "cdr"
    assert metadata["type_description_hash"].startswith("RIHS01_")
    assert last["files"][0]["message_count"] == 220
    reader = BagReader(io.BytesIO(buffer.getvalue()))
    assert reader.bag_metadata == last  # the reader takes the last record


def test_chunks_span_less_than_the_chunk_duration() -> None:
    # 3.5 s of 100 Hz messages, 1 s chunks: [0, 0.99], [1, 1.99], [2, 2.99], [3, 3.49] -> 4.
    buffer = io.BytesIO()
    with BagWriter(buffer) as bag:
        bag.add_topic("/joint_states", JS, QOS)
        for k in range(350):
            bag.write("/joint_states", b"x", k * 10 * MS, k * 10 * MS)
    summary = make_reader(io.BytesIO(buffer.getvalue())).get_summary()
    assert summary is not None
    spans = [(c.message_start_time, c.message_end_time) for c in summary.chunk_indexes]
    assert spans == [(0, 990 * MS), (S, 1990 * MS), (2 * S, 2990 * MS), (3 * S, 3490 * MS)]


def test_chunks_are_also_bounded_in_size() -> None:
    # Each message record is 31 + 1000 bytes; with a 10_000-byte bound a chunk closes after
    # the 10th message (10 * 1031 >= 10_000): 95 messages -> 10 chunks (9 of 10, 1 of 5).
    buffer = io.BytesIO()
    with BagWriter(buffer, chunk_size=10_000) as bag:
        bag.add_topic("/joint_states", JS, QOS)
        for k in range(95):
            bag.write("/joint_states", bytes(1000), k, k)
    summary = make_reader(io.BytesIO(buffer.getvalue())).get_summary()
    assert summary is not None and len(summary.chunk_indexes) == 10


def test_out_of_order_log_times_are_stored_as_given_and_read_in_time_order() -> None:
    # Two subscribers deliver slightly out of order; a late message also crosses a chunk edge.
    times = [0, 20, 10, 30, 995 * MS, 1001 * MS, 990 * MS, 1002 * MS, 1002 * MS]
    buffer = io.BytesIO()
    with BagWriter(buffer) as bag:
        bag.add_topic("/a", JS, QOS)
        for i, t in enumerate(times):
            bag.write("/a", bytes([i]), t, t)
    stored = [m.log_time for _, _, m in make_reader(io.BytesIO(buffer.getvalue())).iter_messages()]
    assert sorted(stored) == sorted(times)
    read = list(BagReader(io.BytesIO(buffer.getvalue())).messages())
    assert [m.log_time for m in read] == sorted(times)
    # Ties keep file order: the two messages at 1002 ms were written 7th and 8th.
    assert [m.data for m in read if m.log_time == 1002 * MS] == [bytes([7]), bytes([8])]


def test_messages_can_be_filtered_by_topic_and_time_window() -> None:
    buffer = io.BytesIO()
    written = _two_topic_bag(buffer)
    reader = BagReader(io.BytesIO(buffer.getvalue()))
    clock = [(t, d) for topic, t, d in written if topic == "/clock"]
    assert [(m.log_time, m.data) for m in reader.messages("/clock")] == clock
    window = [
        m.log_time for m in reader.messages(["/joint_states"], start_ns=S, end_ns=S + 50 * MS)
    ]
    assert window == [S + k * 10 * MS for k in range(5)]  # [1.00, 1.05): 1.00 ... 1.04
    assert list(reader.messages("/not_recorded")) == []


def test_empty_bag_has_topics_but_no_times() -> None:
    buffer = io.BytesIO()
    with BagWriter(buffer) as bag:
        bag.add_topic("/joint_states", JS, QOS)
    reader = BagReader(io.BytesIO(buffer.getvalue()))
    assert reader.topics["/joint_states"].message_count == 0
    assert (reader.message_count, reader.start_time_ns, reader.duration_ns) == (0, None, 0)
    assert list(reader.messages()) == []


@pytest.mark.parametrize(
    ("value", "match"),
    [
        (-1, "log_time_ns=-1 for topic '/a' is negative"),
        (1.5, "log_time_ns=1.5 for topic '/a' is not an integer"),
        (True, "log_time_ns=True for topic '/a' is not an integer"),
        (None, "log_time_ns=None for topic '/a' is not an integer"),
        (2**64, "does not fit MCAP's unsigned 64-bit time"),
    ],
)
def test_bad_log_times_are_refused_with_a_named_error(value: object, match: str) -> None:
    with BagWriter(io.BytesIO()) as bag:
        bag.add_topic("/a", JS, QOS)
        with pytest.raises(InvalidTimestampError, match=match):
            bag.write("/a", b"x", value, 0)  # type: ignore[arg-type]
        assert bag.message_count == 0


def test_bad_publish_time_is_refused_and_numpy_integers_are_accepted() -> None:
    buffer = io.BytesIO()
    with BagWriter(buffer) as bag:
        bag.add_topic("/a", JS, QOS)
        with pytest.raises(InvalidTimestampError, match="publish_time_ns=-3"):
            bag.write("/a", b"x", 5, -3)
        bag.write("/a", b"x", np.int64(7), np.uint64(8))  # type: ignore[arg-type]
    (message,) = BagReader(io.BytesIO(buffer.getvalue())).messages()
    assert (message.log_time, message.publish_time) == (7, 8)


def test_writing_to_an_unregistered_topic_is_a_named_error() -> None:
    with BagWriter(io.BytesIO()) as bag, pytest.raises(UnknownTopicError, match="'/nope'"):
        bag.write("/nope", b"x", 0, 0)


def test_adding_a_topic_again_returns_its_channel_or_names_the_conflict() -> None:
    with BagWriter(io.BytesIO()) as bag:
        first = bag.add_topic("/a", JS, QOS)
        assert bag.add_topic("/a", JS, QOS) == first
        with pytest.raises(TopicConflictError, match="'/a' is registered as 'sensor_msgs"):
            bag.add_topic("/a", CLOCK, QOS)


@pytest.mark.parametrize("text", ["not: [yaml", "just a string", "- history: keep_last"])
def test_bad_qos_text_is_refused_before_anything_is_written(text: str) -> None:
    with BagWriter(io.BytesIO()) as bag:
        with pytest.raises(InvalidQosError):
            bag.add_topic("/a", JS, text)
        assert bag.add_topic("/a", JS, "") == 1  # nothing half-registered


def test_qos_text_of_an_rclpy_profile_matches_rosbag2_version_9() -> None:
    from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: PLC0415

    profile = QoSProfile(depth=5, reliability=ReliabilityPolicy.BEST_EFFORT)  # type: ignore[no-untyped-call]
    # rclpy defaults: keep_last, volatile, system_default liveliness, durations 0 (unspecified).
    assert offered_qos_yaml([profile]) == (
        "- history: keep_last\n  depth: 5\n  reliability: best_effort\n  durability: volatile\n"
        "  deadline:\n    sec: 0\n    nsec: 0\n  lifespan:\n    sec: 0\n    nsec: 0\n"
        "  liveliness: system_default\n  liveliness_lease_duration:\n    sec: 0\n    nsec: 0\n"
        "  avoid_ros_namespace_conventions: false"
    )
    assert parse_offered_qos(offered_qos_yaml([PROFILE, profile]))[0] == PROFILE
    assert list(parse_offered_qos(QOS)[0]) == list(QOS_KEYS)


def test_an_existing_path_is_not_overwritten_unless_asked(tmp_path: Path) -> None:
    path = tmp_path / "run.mcap"
    path.write_bytes(b"keep me")
    with pytest.raises(OutputExistsError, match=r"run\.mcap exists already, not overwriting\."):
        BagWriter(path)
    assert path.read_bytes() == b"keep me"
    with BagWriter(path, overwrite=True) as bag:
        bag.add_topic("/a", JS, QOS)
        bag.write("/a", b"x", 1, 1)
    with BagReader(path) as reader:
        assert reader.message_count == 1
        assert reader.bag_metadata is not None
        assert reader.bag_metadata["relative_file_paths"] == ["run.mcap"]


def test_a_with_block_closes_the_file_even_on_an_exception(tmp_path: Path) -> None:
    path = tmp_path / "run.mcap"
    with pytest.raises(RuntimeError, match="boom"), BagWriter(path) as bag:
        bag.add_topic("/a", JS, QOS)
        bag.write("/a", b"x", 1, 1)
        raise RuntimeError("boom")
    assert bag.closed
    assert not BagReader(path).truncated
    with pytest.raises(BagClosedError):
        bag.write("/a", b"x", 2, 2)
    bag.close()  # a second close does nothing


def test_a_closed_reader_refuses_to_iterate(tmp_path: Path) -> None:
    path = tmp_path / "run.mcap"
    with BagWriter(path) as bag:
        bag.add_topic("/a", JS, QOS)
    reader = BagReader(path)
    reader.close()
    with pytest.raises(BagClosedError):
        reader.messages()


@pytest.mark.parametrize(
    "content",
    [b"#ROSBAG V2.0\n" + bytes(100), b"SQLite format 3\x00" + bytes(100), b"\x89MCAP1\r\n1234"],
)
def test_a_file_that_is_not_mcap_raises_not_mcap_error(tmp_path: Path, content: bytes) -> None:
    path = tmp_path / "run.mcap"
    path.write_bytes(content)
    with pytest.raises(NotMcapError, match=r"is not an MCAP file: it starts with") as info:
        BagReader(path)
    assert isinstance(info.value, ValueError)
    assert str(info.value).count(". ") == 0  # one sentence
