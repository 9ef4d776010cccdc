"""What ``puma info`` says of a file: counts and times as the reader has them, per-topic rates,
chunk compression, ``ros2 bag info``'s formatting, and what cannot be opened at all."""

from __future__ import annotations

import io
from pathlib import Path

import pytest
from mcap.reader import make_reader

from puma_analysis.baginfo import (
    RecordingFileError,
    bag_info,
    chunk_compression,
    format_info,
    format_size,
    format_time,
    open_recording,
)
from puma_bag import BagDirectoryError, BagReader, BagWriter, NotMcapError, offered_qos_yaml
from puma_bag.writer import Compression

MS = 1_000_000
QOS = offered_qos_yaml([])


def _write(path: Path, compression: Compression = "zstd", seconds: int = 3) -> None:
    """/fast at 200 Hz, /slow at 10 Hz (k = 0, 20, …), /once at t = 0.5 s; 1 s chunks."""
    with BagWriter(path, compression=compression) as bag:
        bag.add_topic("/fast", "sensor_msgs/msg/JointState", QOS)
        bag.add_topic("/slow", "std_msgs/msg/Bool", QOS)
        bag.add_topic("/once", "std_msgs/msg/Float64", QOS)
        bag.add_topic("/never", "std_msgs/msg/Float64", QOS)
        for k in range(200 * seconds):
            t = k * 5 * MS
            bag.write("/fast", b"f%d" % k, t, t)
            if k % 20 == 0:
                bag.write("/slow", b"s%d" % k, t, t)
            if k == 100:
                bag.write("/once", b"o", t, t)


@pytest.fixture(scope="module")
def recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("info") / "three.mcap"
    _write(path)
    return path


def test_counts_types_and_times_are_the_readers(recording: Path) -> None:
    with open_recording(recording) as bag:
        info = bag_info(bag)
        expected = {name: (t.type, t.message_count) for name, t in bag.topics.items()}
    assert {t.topic: (t.type, t.count) for t in info.topics} == expected
    # 600 fast, 30 slow (k = 0, 20, …, 580), one once, none on /never.
    assert [t.count for t in info.topics] == [600, 30, 1, 0]
    assert info.message_count == 631
    assert (info.start_ns, info.end_ns, info.duration_s) == (0, 599 * 5 * MS, 2.995)
    assert not info.truncated and info.size_bytes == recording.stat().st_size


def test_each_topic_rate_is_its_count_over_its_own_span(recording: Path) -> None:
    with open_recording(recording) as bag:
        rates = {t.topic: t.rate_hz for t in bag_info(bag).topics}
    # /fast: 599 intervals over 599·5 ms = 200 Hz; /slow: 29 over 29·100 ms = 10 Hz; one
    # message or none has no rate.
    assert rates == {"/fast": 200.0, "/slow": 10.0, "/once": None, "/never": None}


@pytest.mark.parametrize(("compression", "name"), [("zstd", "zstd"), ("lz4", "lz4"),
                                                   ("none", "none")])
def test_chunk_compression_counts_every_chunk_of_the_summary(
    compression: Compression, name: str, tmp_path: Path
) -> None:
    path = tmp_path / f"{compression}.mcap"
    _write(path, compression)
    with path.open("rb") as file:
        summary = make_reader(file).get_summary()
        assert summary is not None
        assert chunk_compression(file) == {name: len(summary.chunk_indexes)}
    assert len(summary.chunk_indexes) == 3  # three seconds, chunks of < 1 s


def test_a_truncated_file_is_summarised_as_far_as_it_was_recovered(
    recording: Path, tmp_path: Path
) -> None:
    with recording.open("rb") as file:
        summary = make_reader(file).get_summary()
    assert summary is not None
    second = summary.chunk_indexes[1]
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(recording.read_bytes()[: second.chunk_start_offset + second.chunk_length // 2])
    with open_recording(cut) as bag:
        info = bag_info(bag)
        assert info.message_count == bag.message_count
        assert [t.count for t in info.topics] == [t.message_count for t in bag.topics.values()]
    assert info.truncated and "is truncated" in info.status
    # The first chunk (t < 1 s): 200 fast, 10 slow, the one /once.
    assert [t.count for t in info.topics] == [200, 10, 1, 0]
    assert info.compression == {"zstd": 1}  # the second chunk is not complete
    assert info.as_dict()["truncated"] is True


def test_the_text_has_ros2_bag_infos_layout(recording: Path) -> None:
    with open_recording(recording) as bag:
        text = format_info(bag_info(bag))
    lines = text.splitlines()
    assert lines[0] == "Files:             three.mcap"
    assert "Duration:          2.995000000s" in lines
    assert "Start:             Jan  1 1970 00:00:00.000000000 (0.000000000)" in lines
    assert "Messages:          631" in lines
    assert "Compression:       zstd (3 chunks)" in lines
    assert ("Topic information: Topic: /fast | Type: sensor_msgs/msg/JointState | Count: 600 | "
            "Rate: 200.0 Hz | Serialization Format: cdr") in lines
    assert lines[-1].startswith("Status:            ")


def test_times_and_sizes_are_formatted_as_ros2_bag_info_does() -> None:
    assert format_time(6_000_000_001) == "Jan  1 1970 00:00:06.000000001 (6.000000001)"
    assert format_time(1_700_000_000_250_000_000) == (
        "Nov 14 2023 22:13:20.250000000 (1700000000.250000000)"
    )
    assert format_time(None) == "—"
    assert [format_size(n) for n in (512, 415_028, 3 * 1024**3)] == [
        "512.0 B", "405.3 KiB", "3.0 GiB",
    ]


def test_a_missing_path_and_a_plain_directory_are_refused_naming_them(tmp_path: Path) -> None:
    with pytest.raises(RecordingFileError, match=r"nope\.mcap does not exist$"):
        open_recording(tmp_path / "nope.mcap").__enter__()
    with pytest.raises(BagDirectoryError, match=r"is a directory without metadata\.yaml, not a "):
        open_recording(tmp_path).__enter__()  # (bag directories: tests/test_bag_directory.py)


def test_a_file_cut_inside_its_header_has_nothing_to_read(recording: Path, tmp_path: Path) -> None:
    cut = tmp_path / "head.mcap"
    for size in (0, 5, 8, 30):  # the header record ends past byte 30 (profile, library names)
        cut.write_bytes(recording.read_bytes()[:size])
        with pytest.raises(RecordingFileError, match=rf"cut short before the end of its MCAP "
                                                     rf"header \({size} bytes\)"):
            open_recording(cut).__enter__()


def test_a_file_that_is_not_mcap_is_refused_with_the_readers_sentence(tmp_path: Path) -> None:
    path = tmp_path / "notes.mcap"
    path.write_text("not a recording\n")
    with pytest.raises(NotMcapError, match=r"is not an MCAP file: it starts with b'not a re'"):
        open_recording(path).__enter__()


def test_compression_of_a_file_object_without_chunks_is_empty() -> None:
    buffer = io.BytesIO()
    with BagWriter(buffer) as bag:
        bag.add_topic("/x", "std_msgs/msg/Bool", QOS)
    assert chunk_compression(io.BytesIO(buffer.getvalue())) == {}
    assert BagReader(io.BytesIO(buffer.getvalue())).message_count == 0
