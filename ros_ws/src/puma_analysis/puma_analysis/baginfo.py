"""What a recording holds, as ``ros2 bag info`` tells it, plus per-topic rates and compression.

Pure MCAP reading (:class:`puma_bag.BagReader`), nothing decoded: counts, types and
times come from the summary (or, for a file a killed run left behind, from the chunks that were
recovered); each topic's rate is (count − 1) / (last − first log time) over its own messages.
Chunk compression is read from the chunk records' headers.

:func:`open_recording` is the one way ``puma info``, ``puma report`` and ``puma identify`` open a
recording, an MCAP file or a bag directory (:func:`puma_bag.resolve_recording`): a missing path,
a directory that is not a readable bag directory, a file that is not MCAP and a file cut short
inside its header are refused with one sentence (a ``ValueError``: :class:`RecordingFileError`,
:class:`puma_bag.BagDirectoryError` or :class:`puma_bag.NotMcapError`).
"""

from __future__ import annotations

import datetime
import struct
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any, Final

from puma_bag import BagReader, resolve_recording
from puma_bag.mcapfile import MAGIC, RECORD_HEADER

#: MCAP opcodes (mcap.dev/spec) of the records the compression scan looks at.
_OP_FOOTER: Final = 0x02
_OP_CHUNK: Final = 0x06
_OP_DATA_END: Final = 0x0F
#: A chunk body starts with start, end, uncompressed size (uint64), CRC, name length (uint32).
_CHUNK_HEAD: Final = struct.Struct("<QQQII")
_NS_PER_S: Final = 1_000_000_000


class RecordingFileError(ValueError):
    """A path that cannot be read as a recording at all; the message says why, in one sentence."""


@contextmanager
def open_recording(path: str | Path) -> Iterator[BagReader]:
    """Open ``path`` (an MCAP file or a bag directory) with :class:`BagReader`; refuse what
    has nothing readable in it.

    Raises :class:`RecordingFileError` for a missing path, one that is not a file or a
    directory, or a file cut short before the end of its MCAP header;
    :class:`puma_bag.BagDirectoryError` for a directory that is not a readable bag directory;
    and :class:`puma_bag.NotMcapError` for a file that does not start with the MCAP magic
    (all three are ``ValueError``).
    """
    file = resolve_recording(path)
    if not file.exists():
        raise RecordingFileError(f"{file} does not exist")
    if not file.is_file():
        raise RecordingFileError(f"{file} is not a file (give an .mcap file or a bag directory)")
    with BagReader(file) as bag:
        # A readable header ends past the magic; recovered_bytes stops at the magic otherwise.
        if bag.truncated and bag.recovered_bytes <= len(MAGIC):
            raise RecordingFileError(
                f"{file} is cut short before the end of its MCAP header ({bag.file_size} "
                "bytes): there is nothing to read in it"
            )
        yield bag


def chunk_compression(file: IO[bytes]) -> dict[str, int]:
    """Complete chunks per compression (``"zstd"``, ``"lz4"``, ``"none"``) of an MCAP file.

    Walks the top-level records from the start, reading only each chunk's header; stops at the
    data end, the footer, or the first record that runs past the end of the file.
    """
    size = file.seek(0, 2)
    counts: dict[str, int] = {}
    pos = len(MAGIC)
    while pos + RECORD_HEADER.size <= size:
        file.seek(pos)
        opcode, length = RECORD_HEADER.unpack(file.read(RECORD_HEADER.size))
        end = pos + RECORD_HEADER.size + length
        if opcode in (_OP_DATA_END, _OP_FOOTER) or end > size:
            break
        if opcode == _OP_CHUNK and length >= _CHUNK_HEAD.size:
            *_, name_length = _CHUNK_HEAD.unpack(file.read(_CHUNK_HEAD.size))
            if _CHUNK_HEAD.size + name_length > length:
                break
            name = file.read(name_length).decode("utf-8", errors="replace") or "none"
            counts[name] = counts.get(name, 0) + 1
        pos = end
    return counts


@dataclass(frozen=True, slots=True)
class TopicSummary:
    """One topic: ``count`` messages; ``rate_hz`` = (count − 1)/(last − first log time), Hz.

    ``rate_hz`` is ``None`` for fewer than two messages or all at one instant.
    """

    topic: str
    type: str
    count: int
    rate_hz: float | None
    serialization_format: str

    def as_dict(self) -> dict[str, Any]:
        """The JSON form of ``puma info --json``."""
        return {"topic": self.topic, "type": self.type, "count": self.count,
                "rate_hz": self.rate_hz}


@dataclass(frozen=True, slots=True)
class BagInfo:
    """A recording's summary: size (bytes), times (ns, log time), counts, compression.

    ``status`` is the reader's one sentence (it says whether the file is truncated and how much
    was recovered); ``compression`` maps each chunk compression to its number of chunks.
    ``storage_id`` and ``ros_distro`` come from the rosbag2 metadata record ("" without one).
    """

    path: str
    size_bytes: int
    recovered_bytes: int
    truncated: bool
    status: str
    start_ns: int | None
    end_ns: int | None
    message_count: int
    topics: tuple[TopicSummary, ...]
    compression: Mapping[str, int]
    storage_id: str
    ros_distro: str

    @property
    def duration_s(self) -> float:
        """end − start (s), 0 without messages (rosbag2's duration)."""
        if self.start_ns is None or self.end_ns is None:
            return 0.0
        return (self.end_ns - self.start_ns) / _NS_PER_S

    def as_dict(self) -> dict[str, Any]:
        """The JSON form of ``puma info --json``."""
        return {
            "file": self.path,
            "size_bytes": self.size_bytes,
            "duration_s": self.duration_s,
            "start_ns": self.start_ns,
            "end_ns": self.end_ns,
            "message_count": self.message_count,
            "truncated": self.truncated,
            "recovered_bytes": self.recovered_bytes,
            "status": self.status,
            "compression": dict(self.compression),
            "storage_id": self.storage_id,
            "ros_distro": self.ros_distro,
            "topics": [t.as_dict() for t in self.topics],
        }


def _rates(bag: BagReader) -> dict[str, float | None]:
    first: dict[str, int] = {}
    last: dict[str, int] = {}
    for message in bag.messages():
        first.setdefault(message.topic, message.log_time)
        last[message.topic] = message.log_time
    rates: dict[str, float | None] = {}
    for name, info in bag.topics.items():
        span = last.get(name, 0) - first.get(name, 0)
        rates[name] = (info.message_count - 1) * _NS_PER_S / span if span > 0 else None
    return rates


def bag_info(bag: BagReader) -> BagInfo:
    """Summarise an open recording (reads every message's log time, decodes nothing)."""
    rates = _rates(bag)
    metadata = bag.bag_metadata or {}
    with Path(bag.name).open("rb") as file:
        compression = chunk_compression(file)
    return BagInfo(
        path=bag.name,
        size_bytes=bag.file_size,
        recovered_bytes=bag.recovered_bytes,
        truncated=bag.truncated,
        status=bag.status,
        start_ns=bag.start_time_ns,
        end_ns=bag.end_time_ns,
        message_count=bag.message_count,
        topics=tuple(
            TopicSummary(name, t.type, t.message_count, rates[name], t.serialization_format)
            for name, t in bag.topics.items()
        ),
        compression=compression,
        storage_id=str(metadata.get("storage_identifier", "")),
        ros_distro=str(metadata.get("ros_distro", "")),
    )


def format_size(size_bytes: int) -> str:
    """``ros2 bag info``'s size: one decimal and a binary unit (B, KiB, MiB, GiB, TiB)."""
    value = float(size_bytes)
    for unit in ("B", "KiB", "MiB", "GiB"):
        if value < 1024.0:
            return f"{value:.1f} {unit}"
        value /= 1024.0
    return f"{value:.1f} TiB"


def format_time(ns: int | None) -> str:
    """``ros2 bag info``'s time point, in UTC: ``Jan  1 1970 00:00:06.000000000 (6.000000000)``."""
    if ns is None:
        return "—"
    seconds, nanos = divmod(ns, _NS_PER_S)
    utc = datetime.datetime.fromtimestamp(seconds, tz=datetime.UTC)
    day = f"{utc.day:2d}"
    return f"{utc:%b} {day} {utc:%Y %H:%M:%S}.{nanos:09d} ({seconds}.{nanos:09d})"


def format_info(info: BagInfo) -> str:
    """The text of ``puma info``: ``ros2 bag info``'s layout with a rate per topic."""
    label = "{:<19}".format
    compression = ", ".join(f"{name} ({n} chunks)" for name, n in info.compression.items())
    lines = [
        label("Files:") + Path(info.path).name,
        label("Bag size:") + format_size(info.size_bytes),
        label("Storage id:") + (info.storage_id or "mcap"),
        label("ROS Distro:") + (info.ros_distro or "—"),
        label("Duration:") + f"{info.duration_s:.9f}s",
        label("Start:") + format_time(info.start_ns),
        label("End:") + format_time(info.end_ns),
        label("Messages:") + str(info.message_count),
        label("Compression:") + (compression or "none (no chunks)"),
    ]
    for i, t in enumerate(info.topics):
        rate = "—" if t.rate_hz is None else f"{t.rate_hz:.1f} Hz"
        lines.append(
            label("Topic information:" if i == 0 else "")
            + f"Topic: {t.topic} | Type: {t.type} | Count: {t.count} | Rate: {rate} | "
            f"Serialization Format: {t.serialization_format}"
        )
    if not info.topics:
        lines.append(label("Topic information:") + "—")
    lines.append(label("Status:") + info.status)
    return "\n".join(lines)


__all__ = [
    "BagInfo",
    "RecordingFileError",
    "TopicSummary",
    "bag_info",
    "chunk_compression",
    "format_info",
    "format_size",
    "format_time",
    "open_recording",
]
