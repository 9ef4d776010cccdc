"""Read MCAP files in rosbag2's layout, including files cut short by a killed recorder.

A complete file is read through its summary (statistics, channels, schemas, chunk indexes) and
the chunks it points to. A file without a usable summary (a run killed mid-way, or a file
written without one) is scanned record by record from the start; every complete chunk is
recovered and :attr:`BagReader.truncated` / :attr:`BagReader.status` say how much.

Messages come out as :class:`BagMessage` tuples ``(topic, type, log_time, publish_time, data)``
in log-time order (ties in file order), ``data`` being the CDR bytes: decoding is the caller's
job (:func:`puma_bag.deserialize`). Chunks are parsed with ``struct`` directly rather
than through ``mcap``'s record objects (this is the reader's hot loop); the record-level work
is in :mod:`.mcapfile`.
"""

from __future__ import annotations

import os
from bisect import bisect_left
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass
from operator import itemgetter
from typing import IO, Any, NamedTuple

from mcap.records import Channel

from .bagdir import resolve_recording
from .closing import Closing
from .errors import BagClosedError, CorruptBagError, NotMcapError
from .mcapfile import (
    DECODE_ERRORS,
    MAGIC,
    MESSAGE_HEADER,
    NEVER,
    OP_MESSAGE,
    RECORD_HEADER,
    Contents,
    DamagedError,
    McapFile,
)
from .metadata import parse_bag_metadata

_LOG_TIME = itemgetter(2)


class BagMessage(NamedTuple):
    """One recorded message: CDR ``data`` of ``type`` on ``topic``, times in nanoseconds."""

    topic: str
    type: str
    log_time: int
    publish_time: int
    data: bytes


@dataclass(frozen=True)
class TopicInfo:
    """One topic of the bag (all its channels together)."""

    name: str
    type: str
    message_count: int
    serialization_format: str
    offered_qos_profiles: str
    type_hash: str


class BagReader(Closing):
    """Read an MCAP file written in rosbag2's layout (or any ROS 2 MCAP file).

    Parameters
    ----------
    source:
        A path (an MCAP file, or a bag directory: the file its ``metadata.yaml`` names, see
        :func:`.bagdir.resolve_recording`) or a readable, seekable binary file object (left
        open by :meth:`close`).
    verify_crc:
        Check each chunk's CRC-32 (when the writer stored one).

    Raises
    ------
    NotMcapError
        The input does not start with the MCAP magic bytes.
    BagDirectoryError
        A directory that is not a readable bag directory.

    Attributes
    ----------
    truncated:
        True when the file has no valid footer and summary (e.g. the recorder was killed); the
        contents were then recovered by scanning, up to the last complete chunk.
    recovered_bytes, file_size:
        How much of the file was readable (bytes up to the end of the last decoded record).
    status:
        One sentence: what the file holds, or that it is truncated and what was recovered.
    profile, library:
        The MCAP header's fields (``"ros2"`` for rosbag2-layout files).
    bag_metadata:
        The last ``rosbag2`` / ``serialized_metadata`` record, parsed, or ``None``.
    """

    def __init__(self, source: str | os.PathLike[str] | IO[bytes], *, verify_crc: bool = True):
        if isinstance(source, str | os.PathLike):
            file = resolve_recording(source)  # a bag directory: the MCAP file it names
            self.name = str(file)
            self._file: IO[bytes] = file.open("rb")
            self._own_file = True
        else:
            self._file = source
            self._own_file = False
            name = getattr(source, "name", None)
            self.name = name if isinstance(name, str) else type(source).__name__
        self._closed = False
        try:
            self._mcap = McapFile(self._file, verify_crc=verify_crc)
            self._open()
        except BaseException:
            self.close()
            raise

    # -- opening ------------------------------------------------------------------------------

    def _open(self) -> None:
        mcap = self._mcap
        self.file_size = mcap.file_size
        head = mcap.read_at(0, len(MAGIC))
        if head != MAGIC and not (len(head) < len(MAGIC) and MAGIC.startswith(head)):
            raise NotMcapError(
                f"{self.name} is not an MCAP file: it starts with {head!r} instead of the "
                f"MCAP magic {MAGIC!r}."
            )
        contents: Contents | None = None
        footer_valid = False
        if head == MAGIC and mcap.read_at(self.file_size - len(MAGIC), len(MAGIC)) == MAGIC:
            try:
                contents = mcap.read_summary()  # None: a valid footer says "no summary"
                footer_valid = True
            except DamagedError:
                contents = None
        if contents is None or (not contents.chunks and any(contents.counts.values())):
            # No summary, or messages that no chunk index points to: scan the records.
            contents, reached_end = mcap.scan()
            self.truncated = not (footer_valid and reached_end)
        else:
            self.truncated = False
            mcap.recovered_bytes = self.file_size
        self.profile, self.library = mcap.profile, mcap.library
        self.recovered_bytes = mcap.recovered_bytes
        self._contents = contents
        self._channel_info = {
            cid: (ch.topic, self._schema_name(ch)) for cid, ch in contents.channels.items()
        }
        self.bag_metadata: dict[str, Any] | None = (
            None if contents.metadata_text is None else parse_bag_metadata(contents.metadata_text)
        )
        self.topics: Mapping[str, TopicInfo] = self._topic_infos()

    def _schema_name(self, channel: Channel) -> str:
        schema = self._contents.schemas.get(channel.schema_id)
        return "" if schema is None else schema.name

    def _topic_infos(self) -> dict[str, TopicInfo]:
        infos: dict[str, TopicInfo] = {}
        for cid, channel in sorted(self._contents.channels.items()):
            count = self._contents.counts.get(cid, 0)
            known = infos.get(channel.topic)
            if known is not None:
                count += known.message_count
            infos[channel.topic] = TopicInfo(
                name=channel.topic,
                type=known.type if known else self._schema_name(channel),
                message_count=count,
                serialization_format=channel.message_encoding,
                offered_qos_profiles=channel.metadata.get("offered_qos_profiles", ""),
                type_hash=channel.metadata.get("topic_type_hash", ""),
            )
        return infos

    # -- summary ------------------------------------------------------------------------------

    @property
    def message_count(self) -> int:
        """Messages in the file (recovered ones, for a truncated file)."""
        return sum(self._contents.counts.values())

    @property
    def start_time_ns(self) -> int | None:
        """Log time of the earliest message, or ``None`` if there is none."""
        return self._contents.start

    @property
    def end_time_ns(self) -> int | None:
        """Log time of the latest message, or ``None`` if there is none."""
        return self._contents.end

    @property
    def duration_ns(self) -> int:
        """``end_time_ns - start_time_ns`` (rosbag2's duration), 0 without messages."""
        start, end = self._contents.start, self._contents.end
        return 0 if start is None or end is None else end - start

    @property
    def status(self) -> str:
        """One sentence on the file: its contents, or that it is truncated and what was saved."""
        summary = (
            f"{self.message_count} messages on {len(self.topics)} topics over "
            f"{self.duration_ns / 1e9:.3f} s"
        )
        if not self.truncated:
            return f"{self.name}: {summary}."
        share = 100.0 * self.recovered_bytes / self.file_size if self.file_size else 0.0
        return (
            f"{self.name} is truncated (no valid summary): recovered {summary} from the first "
            f"{self.recovered_bytes} of {self.file_size} bytes ({share:.1f} %)."
        )

    # -- messages -----------------------------------------------------------------------------

    def messages(
        self,
        topics: str | Iterable[str] | None = None,
        *,
        start_ns: int | None = None,
        end_ns: int | None = None,
    ) -> Iterator[BagMessage]:
        """Yield messages in log-time order, optionally of some topics and in ``[start, end)``.

        A topic the file does not have yields nothing (a truncated file may lack a topic).
        Raises :class:`BagClosedError` after :meth:`close`, and (while iterating)
        :class:`CorruptBagError` for a chunk of a complete file that cannot be decoded.
        """
        if self._closed:
            raise BagClosedError(f"BagReader for {self.name} is closed.")
        return self._iterate(topics, start_ns, end_ns)

    def _iterate(
        self, topics: str | Iterable[str] | None, start_ns: int | None, end_ns: int | None
    ) -> Iterator[BagMessage]:
        wanted: frozenset[int] | None = None
        if topics is not None:
            names = {topics} if isinstance(topics, str) else set(topics)
            wanted = frozenset(c for c, (t, _) in self._channel_info.items() if t in names)
        lo = 0 if start_ns is None else start_ns
        hi = NEVER if end_ns is None else end_ns
        refs = sorted(
            (
                r
                for r in self._contents.chunks
                if r.end >= lo
                and r.start < hi
                and (wanted is None or r.channels is None or not wanted.isdisjoint(r.channels))
            ),
            key=lambda r: (r.start, r.offset),
        )
        pending: list[BagMessage] = []
        for i, ref in enumerate(refs):
            try:
                batch = self._decode_messages(self._mcap.records(ref), wanted, lo, hi)
            except (*DECODE_ERRORS, DamagedError) as exc:
                raise CorruptBagError(
                    f"{self.name}: the chunk at byte {ref.offset} ({ref.length} bytes) cannot be "
                    "decoded."
                ) from exc
            if pending:
                pending.extend(batch)
                pending.sort(key=_LOG_TIME)
            else:
                pending = batch
            if i + 1 == len(refs):
                yield from pending
                return
            cut = bisect_left(pending, refs[i + 1].start, key=_LOG_TIME)
            if cut == len(pending):
                yield from pending
                pending = []
            else:
                yield from pending[:cut]
                pending = pending[cut:]

    def __iter__(self) -> Iterator[BagMessage]:
        """All messages in log-time order (same as :meth:`messages`)."""
        return self.messages()

    def _decode_messages(
        self, data: bytes, wanted: frozenset[int] | None, lo: int, hi: int
    ) -> list[BagMessage]:
        """The hot loop: message records of one chunk, sorted by log time (stable)."""
        info = self._channel_info
        out: list[BagMessage] = []
        append = out.append
        new = tuple.__new__
        unpack_record = RECORD_HEADER.unpack_from
        unpack_message = MESSAGE_HEADER.unpack_from
        pos, size = 0, len(data)
        last, ordered = 0, True
        while pos < size:
            opcode, length = unpack_record(data, pos)
            start = pos + 9
            pos = start + length
            if opcode != OP_MESSAGE:
                continue
            channel_id, _, log_time, publish_time = unpack_message(data, start)
            if (wanted is not None and channel_id not in wanted) or not lo <= log_time < hi:
                continue
            channel = info.get(channel_id)
            if channel is None:
                continue
            if log_time < last:
                ordered = False
            last = log_time
            append(new(BagMessage, (*channel, log_time, publish_time, data[start + 22 : pos])))
        if pos != size:
            raise DamagedError
        if not ordered:
            out.sort(key=_LOG_TIME)
        return out

    # -- closing ------------------------------------------------------------------------------

    def close(self) -> None:
        """Close the file if the reader opened it. Calling it again does nothing."""
        if not self._closed and self._own_file:
            self._file.close()
        self._closed = True


__all__ = ["MAGIC", "BagMessage", "BagReader", "TopicInfo"]
