"""Low-level MCAP record access for :class:`puma_bag.BagReader`.

:class:`McapFile` reads what a file holds without going through message objects: the summary
(footer, statistics, schemas, channels, chunk indexes, the ``rosbag2`` metadata record) when the
file is complete, or, when it is not, a scan of the records from the start that stops at the
first incomplete or undecodable one. :meth:`McapFile.records` returns the decompressed, CRC-
checked records of one chunk; the reader parses messages out of them.

Record layouts: https://mcap.dev/spec (opcodes, little-endian integers, ``uint32``-prefixed
strings). Bodies of the rare records (schema, channel, metadata, chunk index, statistics) are
parsed with ``mcap.records``; the hot paths use ``struct`` directly.
"""

from __future__ import annotations

import io
import struct
import zlib
from dataclasses import dataclass, field
from typing import IO

import zstandard
from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.records import Channel, ChunkIndex, Metadata, MetadataIndex, Schema, Statistics

from .metadata import METADATA_RECORD_KEY, METADATA_RECORD_NAME

#: The 8 bytes every MCAP file starts and ends with.
MAGIC = b"\x89MCAP0\r\n"

# Opcodes (mcap.dev/spec). Only the ones read here.
_OP_HEADER, _OP_FOOTER, _OP_SCHEMA, _OP_CHANNEL, OP_MESSAGE, _OP_CHUNK = 1, 2, 3, 4, 5, 6
_OP_CHUNK_INDEX, _OP_STATISTICS, _OP_METADATA, _OP_METADATA_INDEX, _OP_DATA_END = (
    8, 11, 12, 13, 15,
)  # fmt: skip
#: Every record starts with an opcode and a body length.
RECORD_HEADER = struct.Struct("<BQ")
#: A message body starts with channel id, sequence, log time, publish time; then the data.
MESSAGE_HEADER = struct.Struct("<HIQQ")
_CHUNK_HEADER = struct.Struct("<QQQII")  # start, end, uncompressed size, crc, compression len
_FOOTER = struct.Struct("<BQQQI")  # opcode, length, summary start, summary offset start, crc
#: Later than any uint64 time.
NEVER = 2**64
#: What decoding a damaged record can raise.
DECODE_ERRORS = (struct.error, McapError, UnicodeDecodeError, ValueError, zstandard.ZstdError)


@dataclass(frozen=True)
class ChunkRef:
    """Where the records of one chunk (or one run of chunk-less messages) are."""

    offset: int
    length: int
    start: int
    end: int
    channels: frozenset[int] | None  # None: unknown (no message index)
    raw: bool = False  # True: a run of top-level records, not a chunk record


@dataclass
class Contents:
    """What opening a file found: channels, schemas, chunks, counts, metadata."""

    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    chunks: list[ChunkRef] = field(default_factory=list)
    counts: dict[int, int] = field(default_factory=dict)
    start: int | None = None
    end: int | None = None
    metadata_text: str | None = None


class DamagedError(Exception):
    """A record could not be read or decoded (internal to the bag package)."""


def _stream(body: bytes) -> ReadDataStream:
    return ReadDataStream(io.BytesIO(body))


class McapFile:
    """Records of one seekable binary MCAP file (or the readable prefix of one).

    ``profile``/``library`` come from the header, ``recovered_bytes`` is where the last decoded
    record of a scan ends (the whole file when the summary was used).
    """

    def __init__(self, file: IO[bytes], *, verify_crc: bool = True) -> None:
        self._file = file
        self._verify_crc = verify_crc
        self._zstd = zstandard.ZstdDecompressor()
        self.file_size = file.seek(0, io.SEEK_END)
        self.profile = ""
        self.library = ""
        self.recovered_bytes = 0

    def read_at(self, offset: int, length: int) -> bytes:
        """Up to ``length`` bytes from ``offset`` (fewer at the end of the file)."""
        self._file.seek(offset)
        return self._file.read(length)

    def _read_header(self) -> int:
        """Parse the header record after the magic; return the offset after it."""
        raw = self.read_at(len(MAGIC), RECORD_HEADER.size)
        if len(raw) < RECORD_HEADER.size:
            raise DamagedError
        opcode, length = RECORD_HEADER.unpack(raw)
        body = self.read_at(len(MAGIC) + RECORD_HEADER.size, length)
        if opcode != _OP_HEADER or len(body) < length:
            raise DamagedError
        try:
            stream = _stream(body)
            self.profile = stream.read_prefixed_string()
            self.library = stream.read_prefixed_string()
        except DECODE_ERRORS as exc:
            raise DamagedError from exc
        return len(MAGIC) + RECORD_HEADER.size + int(length)

    def read_summary(self) -> Contents | None:
        """Read footer and summary; ``None`` if the footer says there is no summary."""
        footer_at = self.file_size - len(MAGIC) - _FOOTER.size
        if footer_at < len(MAGIC):
            raise DamagedError
        opcode, length, summary_start, _, _ = _FOOTER.unpack(self.read_at(footer_at, _FOOTER.size))
        if opcode != _OP_FOOTER or length != _FOOTER.size - RECORD_HEADER.size:
            raise DamagedError
        self._read_header()
        if summary_start == 0:
            return None
        if not len(MAGIC) <= summary_start <= footer_at:
            raise DamagedError
        summary = self.read_at(summary_start, footer_at - summary_start)
        contents = Contents()
        statistics: Statistics | None = None
        metadata_indexes: list[MetadataIndex] = []
        try:
            pos = 0
            while pos < len(summary):
                opcode, length = RECORD_HEADER.unpack_from(summary, pos)
                body = summary[pos + RECORD_HEADER.size : pos + RECORD_HEADER.size + length]
                pos += RECORD_HEADER.size + length
                if len(body) < length:
                    raise DamagedError
                if opcode == _OP_SCHEMA:
                    schema = Schema.read(_stream(body))
                    contents.schemas[schema.id] = schema
                elif opcode == _OP_CHANNEL:
                    channel = Channel.read(_stream(body))
                    contents.channels[channel.id] = channel
                elif opcode == _OP_CHUNK_INDEX:
                    index = ChunkIndex.read(_stream(body))
                    offsets = index.message_index_offsets
                    contents.chunks.append(
                        ChunkRef(
                            offset=index.chunk_start_offset,
                            length=index.chunk_length,
                            start=index.message_start_time,
                            end=index.message_end_time,
                            channels=frozenset(offsets) if offsets else None,
                        )
                    )
                elif opcode == _OP_STATISTICS:
                    statistics = Statistics.read(_stream(body))
                elif opcode == _OP_METADATA_INDEX:
                    metadata_indexes.append(MetadataIndex.read(_stream(body)))
            for index in metadata_indexes:
                if index.name == METADATA_RECORD_NAME:
                    record = self.read_at(index.offset, index.length)
                    opcode, length = RECORD_HEADER.unpack_from(record)
                    if opcode == _OP_METADATA:
                        metadata = Metadata.read(_stream(record[RECORD_HEADER.size :]))
                        text = metadata.metadata.get(METADATA_RECORD_KEY)
                        contents.metadata_text = text or contents.metadata_text
        except DECODE_ERRORS as exc:
            raise DamagedError from exc
        if statistics is None:
            self._count(contents)
        else:
            contents.counts = dict(statistics.channel_message_counts)
            if statistics.message_count:
                contents.start = statistics.message_start_time
                contents.end = statistics.message_end_time
        return contents

    def _count(self, contents: Contents) -> None:
        """Count messages per channel by decoding every chunk (summary without statistics)."""
        for ref in contents.chunks:
            try:
                data = self.records(ref)
            except DECODE_ERRORS as exc:
                raise DamagedError from exc
            self._scan_records(data, contents)

    def scan(self) -> tuple[Contents, bool]:
        """Read records from the start; stop at the first incomplete or undecodable one.

        Returns what was found and whether the data section ended properly (DataEnd/Footer).
        """
        contents = Contents()
        self.recovered_bytes = min(self.file_size, len(MAGIC))
        try:
            pos = self._read_header()
        except DamagedError:
            return contents, False
        self.recovered_bytes = pos
        run_start: int | None = None  # a run of top-level message records
        complete = False
        while True:
            raw = self.read_at(pos, RECORD_HEADER.size)
            if len(raw) < RECORD_HEADER.size:
                break
            opcode, length = RECORD_HEADER.unpack(raw)
            end = pos + RECORD_HEADER.size + length
            if end > self.file_size:
                break
            if opcode != OP_MESSAGE and run_start is not None:
                self._add_run(contents, run_start, pos)
                run_start = None
            if opcode in (_OP_DATA_END, _OP_FOOTER):
                complete = True
                self.recovered_bytes = end
                break
            try:
                if opcode == OP_MESSAGE:
                    if run_start is None:
                        run_start = pos
                elif opcode == _OP_CHUNK:
                    self._scan_chunk(contents, pos, end - pos)
                elif opcode in (_OP_SCHEMA, _OP_CHANNEL, _OP_METADATA):
                    self._scan_records(self.read_at(pos, end - pos), contents)
            except (*DECODE_ERRORS, DamagedError):
                break
            pos = self.recovered_bytes = end
        if run_start is not None:
            self._add_run(contents, run_start, pos)
        return contents, complete

    def _add_run(self, contents: Contents, start: int, stop: int) -> None:
        try:
            lo, hi, channels = self._scan_records(self.read_at(start, stop - start), contents)
        except (*DECODE_ERRORS, DamagedError):
            return
        if channels:
            contents.chunks.append(ChunkRef(start, stop - start, lo, hi, channels, raw=True))

    def _scan_chunk(self, contents: Contents, offset: int, length: int) -> None:
        ref = ChunkRef(offset, length, 0, 0, None)
        lo, hi, channels = self._scan_records(self.records(ref), contents)
        if channels:
            contents.chunks.append(ChunkRef(offset, length, lo, hi, channels))

    def _scan_records(self, data: bytes, contents: Contents) -> tuple[int, int, frozenset[int]]:
        """Collect schemas, channels, metadata and message counts from a run of records."""
        pos, size = 0, len(data)
        lo, hi = NEVER, 0
        seen: set[int] = set()
        counts: dict[int, int] = {}  # merged only if the whole run decodes
        while pos + RECORD_HEADER.size <= size:
            opcode, length = RECORD_HEADER.unpack_from(data, pos)
            start = pos + RECORD_HEADER.size
            pos = start + length
            if pos > size:
                raise DamagedError
            if opcode == OP_MESSAGE:
                channel_id, _, log_time, _ = MESSAGE_HEADER.unpack_from(data, start)
                if channel_id not in contents.channels:
                    continue
                counts[channel_id] = counts.get(channel_id, 0) + 1
                seen.add(channel_id)
                lo, hi = min(lo, log_time), max(hi, log_time)
            elif opcode == _OP_SCHEMA:
                schema = Schema.read(_stream(data[start:pos]))
                contents.schemas[schema.id] = schema
            elif opcode == _OP_CHANNEL:
                channel = Channel.read(_stream(data[start:pos]))
                contents.channels[channel.id] = channel
            elif opcode == _OP_METADATA:
                metadata = Metadata.read(_stream(data[start:pos]))
                if metadata.name == METADATA_RECORD_NAME:
                    text = metadata.metadata.get(METADATA_RECORD_KEY)
                    contents.metadata_text = text or contents.metadata_text
        for channel_id, count in counts.items():
            contents.counts[channel_id] = contents.counts.get(channel_id, 0) + count
        if seen:
            contents.start = lo if contents.start is None else min(contents.start, lo)
            contents.end = hi if contents.end is None else max(contents.end, hi)
        return lo, hi, frozenset(seen)

    def records(self, ref: ChunkRef) -> bytes:
        """Return the (decompressed, checked) records of a chunk or run."""
        record = self.read_at(ref.offset, ref.length)
        if len(record) < ref.length:
            raise DamagedError
        if ref.raw:
            return record
        pos = RECORD_HEADER.size
        opcode, _ = RECORD_HEADER.unpack_from(record)
        if opcode != _OP_CHUNK:
            raise DamagedError
        _, _, size, crc, name_length = _CHUNK_HEADER.unpack_from(record, pos)
        pos += _CHUNK_HEADER.size
        compression = record[pos : pos + name_length].decode()
        pos += name_length
        (records_length,) = struct.unpack_from("<Q", record, pos)
        pos += 8
        if pos + records_length > len(record):
            raise DamagedError
        compressed = memoryview(record)[pos : pos + records_length]
        if compression == "zstd":
            data = self._zstd.decompress(compressed, max_output_size=size)
        elif compression == "lz4":
            import lz4.frame  # type: ignore[import-untyped]  # noqa: PLC0415 - optional, as in mcap

            data = lz4.frame.decompress(bytes(compressed))
        elif compression == "":
            data = bytes(compressed)
        else:
            raise DamagedError
        if len(data) != size or (self._verify_crc and crc and zlib.crc32(data) != crc):
            raise DamagedError
        return data


__all__ = [
    "DECODE_ERRORS",
    "MAGIC",
    "MESSAGE_HEADER",
    "NEVER",
    "OP_MESSAGE",
    "RECORD_HEADER",
    "ChunkRef",
    "Contents",
    "DamagedError",
    "McapFile",
]
