"""Write MCAP files in rosbag2's layout (what ``ros2 bag record -s mcap`` writes in Jazzy).

The layout of ``rosbag2_storage_mcap`` (``mcap_storage.cpp``, branch ``jazzy``): header profile
``"ros2"``; one schema per message type (``ros2msg``, rosbag2's concatenated definition,
:mod:`.schema`); one ``cdr`` channel per topic with metadata ``offered_qos_profiles`` and
``topic_type_hash``; a ``"rosbag2"`` metadata record (:mod:`.metadata`) on open and on close;
a path not ending in ``.mcap`` is a bag directory (:mod:`.bagdir`), whose ``metadata.yaml``
(the same metadata) is written on close;
zstd chunks, each closed before ``chunk_duration_ns`` of log time or ``chunk_size`` bytes and
flushed to the operating system, so a run killed mid-way leaves a file readable up to its last
chunk.

Both times of a message (log = receive, publish = send, ns of the ROS clock in use) are given by
the caller; there is no default. :meth:`BagWriter.write` takes CDR bytes (from
``rclpy.serialization.serialize_message`` or a ``raw=True`` subscription).
"""

from __future__ import annotations

import operator
import os
import tempfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from importlib import metadata as importlib_metadata
from pathlib import Path
from typing import IO, Any, Literal, SupportsIndex, cast

from mcap.writer import CompressionType, Writer

from .bagdir import is_bag_directory, make_bag_directory, write_metadata_yaml
from .closing import Closing
from .errors import (
    BagClosedError,
    InvalidTimestampError,
    OutputExistsError,
    OutputUnwritableError,
    TopicConflictError,
    UnknownTopicError,
)
from .metadata import (
    METADATA_RECORD_KEY,
    METADATA_RECORD_NAME,
    TopicMetadata,
    bag_metadata,
    serialize_bag_metadata,
)
from .qos import parse_offered_qos
from .schema import MessageDefinition, message_definition


def _version(distribution: str) -> str:
    try:
        return importlib_metadata.version(distribution)
    except importlib_metadata.PackageNotFoundError:
        return "unknown"


#: The MCAP header's library field.
LIBRARY = f"puma_bag {_version('puma_msgs_py')} (mcap-python {_version('mcap')})"
#: Default chunk bounds: less than 1 s of log time, or 1 MiB of records.
DEFAULT_CHUNK_DURATION_NS = 1_000_000_000
DEFAULT_CHUNK_SIZE = 1024 * 1024
_MAX_TIME = 2**64  # MCAP timestamps are uint64
_MESSAGE_OVERHEAD = 1 + 8 + 2 + 4 + 8 + 8  # opcode, length, channel, sequence, two times
_COMPRESSION = {
    "zstd": CompressionType.ZSTD,
    "lz4": CompressionType.LZ4,
    "none": CompressionType.NONE,
}

Compression = Literal["zstd", "lz4", "none"]


def nanoseconds(name: str, value: object, topic: str) -> int:
    """Return ``value`` as an int of nanoseconds in [0, 2**64); raise a named error otherwise.

    Accepts ``int`` and integer types with ``__index__`` (e.g. ``numpy.int64``); refuses
    ``bool``, ``float`` and anything else, so a time in seconds cannot slip in unnoticed.
    """
    if isinstance(value, bool) or not hasattr(type(value), "__index__"):
        raise InvalidTimestampError(
            f"{name}={value!r} for topic {topic!r} is not an integer number of nanoseconds."
        )
    result = operator.index(cast(SupportsIndex, value))
    if result < 0:
        raise InvalidTimestampError(f"{name}={result} for topic {topic!r} is negative.")
    if result >= _MAX_TIME:
        raise InvalidTimestampError(
            f"{name}={result} for topic {topic!r} does not fit MCAP's unsigned 64-bit time."
        )
    return int(result)


def message_times(topic: str, log_time_ns: object, publish_time_ns: object) -> tuple[int, int]:
    """Both times of a message to ``topic`` as ints of nanoseconds (see :func:`nanoseconds`),
    or its named error; a plain in-range ``int`` passes without a call."""
    if type(log_time_ns) is int and 0 <= log_time_ns < _MAX_TIME:
        log = log_time_ns
    else:
        log = nanoseconds("log_time_ns", log_time_ns, topic)
    if type(publish_time_ns) is int and 0 <= publish_time_ns < _MAX_TIME:
        pub = publish_time_ns
    else:
        pub = nanoseconds("publish_time_ns", publish_time_ns, topic)
    return log, pub


def check_output(path: Path) -> None:
    """Refuse ``path`` as a new recording before anything starts to record into it.

    ``OutputExistsError`` if it exists; ``OutputUnwritableError`` if its directory cannot be
    created or a file made in it (read-only, on ``/proc``, no permission: what opening the file
    would meet only once every node runs). The directory is created when missing.
    """
    if path.exists():
        raise OutputExistsError(f"{path} exists already, not overwriting.")
    directory = path.parent
    if directory.exists() and not directory.is_dir():
        raise OutputUnwritableError(f"{path}: cannot write in {directory} (not a directory)")
    try:
        directory.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=directory).close()
    except OSError as error:
        reason = error.strerror or type(error).__name__
        raise OutputUnwritableError(
            f"{path}: cannot write in {directory} ({reason})"
        ) from None


@dataclass
class _Topic:
    """Book-keeping of one registered topic (one MCAP channel)."""

    name: str
    type_name: str
    qos_yaml: str
    type_hash: str
    channel_id: int
    sequence: int = 0
    message_count: int = 0


class BagWriter(Closing):
    """Write one MCAP file in rosbag2's layout.

    Parameters
    ----------
    output:
        A path (refused if it exists, unless ``overwrite``) or a writable binary file object
        (left open by :meth:`close`). A path ending in ``.mcap`` is the file; any other path
        is a bag directory, as ``ros2 bag record -o NAME`` writes one: the directory ``NAME``
        with ``NAME_0.mcap`` in it, and ``metadata.yaml`` written by :meth:`close`.
    chunk_duration_ns:
        A chunk is closed before it would span this much log time (default 1 s).
    chunk_size:
        ... or once its records reach this many bytes (default 1 MiB).
    compression:
        Chunk compression, ``"zstd"`` (default), ``"lz4"`` or ``"none"``.
    share_dirs:
        Where to find ``.msg`` files (default: ``<prefix>/share`` of ``AMENT_PREFIX_PATH``).
    ros_distro:
        Stored in the metadata (default: ``$ROS_DISTRO``, else ``"jazzy"``).
    custom_data:
        rosbag2's free-form ``custom_data`` map.

    Examples
    --------
    >>> with BagWriter("run.mcap") as bag:                             # doctest: +SKIP
    ...     bag.add_topic("/joint_states", "sensor_msgs/msg/JointState", qos_yaml)
    ...     bag.write("/joint_states", cdr, log_time_ns=t_rx, publish_time_ns=t_tx)
    """

    def __init__(
        self,
        output: str | os.PathLike[str] | IO[bytes],
        *,
        chunk_duration_ns: int = DEFAULT_CHUNK_DURATION_NS,
        chunk_size: int = DEFAULT_CHUNK_SIZE,
        compression: Compression = "zstd",
        share_dirs: Sequence[str | os.PathLike[str]] | None = None,
        ros_distro: str | None = None,
        custom_data: Mapping[str, str] | None = None,
        overwrite: bool = False,
    ) -> None:
        if compression not in _COMPRESSION:
            raise ValueError(f"compression={compression!r} is not one of {sorted(_COMPRESSION)}.")
        if chunk_duration_ns <= 0 or chunk_size <= 0:
            raise ValueError(
                f"chunk_duration_ns={chunk_duration_ns} and chunk_size={chunk_size} "
                "must both be positive."
            )
        self._own_stream = isinstance(output, str | os.PathLike)
        #: The bag directory written (``None``: a single file or a file object).
        self.directory: Path | None = None
        if isinstance(output, str | os.PathLike):
            path = Path(output)
            if is_bag_directory(path):
                self.directory = path
                path = make_bag_directory(path, overwrite=overwrite)
            try:
                stream: IO[bytes] = path.open("wb" if overwrite else "xb")
            except FileExistsError:
                raise OutputExistsError(f"{path} exists already, not overwriting.") from None
            self.path: Path | None = path
        else:
            stream = output
            name = getattr(output, "name", None)
            self.path = Path(name) if isinstance(name, str) else None
        self._stream = stream
        self._chunk_duration = int(chunk_duration_ns)
        self._chunk_size = int(chunk_size)
        self._share_dirs = share_dirs
        self._ros_distro = ros_distro or os.environ.get("ROS_DISTRO") or "jazzy"
        self._custom_data = dict(custom_data) if custom_data else None
        self._topics: dict[str, _Topic] = {}
        self._schemas: dict[str, int] = {}  # type name -> schema id
        self._chunk_min: int | None = None
        self._chunk_max = 0
        self._chunk_bytes = 0
        self._start: int | None = None
        self._end = 0
        self._closed = False
        # The size bound is enforced here (so the time bound can be reset with it): tell the
        # mcap Writer never to close a chunk on its own.
        self._writer = Writer(
            stream,
            chunk_size=2**62,
            compression=_COMPRESSION[compression],
        )
        self._writer.start(profile="ros2", library=LIBRARY)
        self._write_metadata_record(self._metadata())  # like rosbag2's open(): no messages yet
        self._stream.flush()

    # -- registration -------------------------------------------------------------------------

    def add_topic(
        self,
        name: str,
        type_name: str,
        qos_yaml: str,
        *,
        definition: MessageDefinition | None = None,
    ) -> int:
        """Register a topic (one channel; one schema per type) and return its channel id.

        ``qos_yaml`` is the ``offered_qos_profiles`` text (see :func:`.qos.offered_qos_yaml`;
        ``""`` if unknown). ``definition`` overrides the lookup of the ``.msg`` files. Adding the
        same topic again with the same type and QoS returns the existing channel; with a
        different type or QoS it raises :class:`TopicConflictError`.
        """
        self._check_open()
        if not isinstance(name, str) or not name:
            raise ValueError(f"Topic name {name!r} must be a non-empty string.")
        known = self._topics.get(name)
        if known is not None:
            if (known.type_name, known.qos_yaml) != (type_name, qos_yaml):
                raise TopicConflictError(
                    f"Topic {name!r} is registered as {known.type_name!r}; cannot add it again "
                    f"as {type_name!r} with offered_qos_profiles {qos_yaml!r}."
                )
            return known.channel_id
        parse_offered_qos(qos_yaml)  # validate before anything is written
        if definition is None:
            definition = message_definition(type_name, self._share_dirs)
        schema_id = self._schemas.get(type_name)
        if schema_id is None:
            schema_id = self._writer.register_schema(
                name=type_name,
                encoding=definition.encoding,
                data=definition.text.encode("utf-8", "surrogateescape"),
            )
            self._schemas[type_name] = schema_id
        channel_id = self._writer.register_channel(
            topic=name,
            message_encoding="cdr",
            schema_id=schema_id,
            metadata={
                "offered_qos_profiles": qos_yaml,
                "topic_type_hash": definition.type_hash,
            },
        )
        self._topics[name] = _Topic(name, type_name, qos_yaml, definition.type_hash, channel_id)
        return channel_id

    # -- messages -----------------------------------------------------------------------------

    def write(
        self,
        topic: str,
        data: bytes,
        log_time_ns: int,
        publish_time_ns: int,
    ) -> None:
        """Append one CDR-serialised message.

        ``log_time_ns`` is the receive time and ``publish_time_ns`` the send time, both in
        nanoseconds of the ROS clock in use. They may arrive slightly out of order (several
        subscribers) and are stored as given; a negative, fractional or non-integer time raises
        :class:`InvalidTimestampError`, an unregistered topic :class:`UnknownTopicError`.
        """
        entry = self._topics.get(topic)
        if entry is None:
            self._check_open()
            raise UnknownTopicError(f"Topic {topic!r} was not added with add_topic() first.")
        if self._closed:
            self._check_open()
        log, pub = message_times(topic, log_time_ns, publish_time_ns)

        lo = self._chunk_min
        if lo is None:
            self._chunk_min = self._chunk_max = log
        else:
            hi = max(self._chunk_max, log)
            lo = min(lo, log)
            if hi - lo >= self._chunk_duration:
                self.flush()
                lo = hi = log
            self._chunk_min, self._chunk_max = lo, hi

        entry.sequence = (entry.sequence + 1) & 0xFFFFFFFF
        entry.message_count += 1
        self._writer.add_message(entry.channel_id, log, data, pub, entry.sequence)
        if self._start is None or log < self._start:
            self._start = log
        self._end = max(self._end, log)
        self._chunk_bytes += _MESSAGE_OVERHEAD + len(data)
        if self._chunk_bytes >= self._chunk_size:
            self.flush()

    def flush(self) -> None:
        """Close the chunk in progress (if it has messages) and hand it to the OS now."""
        self._check_open()
        self._writer.flush()  # type: ignore[no-untyped-call]
        self._chunk_min = None
        self._chunk_bytes = 0

    # -- closing ------------------------------------------------------------------------------

    @property
    def message_count(self) -> int:
        """Messages written so far."""
        return sum(t.message_count for t in self._topics.values())

    @property
    def closed(self) -> bool:
        """Whether :meth:`close` was called."""
        return self._closed

    def close(self) -> None:
        """Finish the file: last chunk, final ``rosbag2`` metadata record, summary, footer;
        then a bag directory's ``metadata.yaml``, from the same metadata.

        Closes the file if the writer opened it; a file object passed in is flushed and left
        open. Calling it again does nothing.
        """
        if self._closed:
            return
        self.flush()
        metadata = self._metadata()
        self._write_metadata_record(metadata)
        self._writer.finish()  # type: ignore[no-untyped-call]
        self._closed = True
        if self._own_stream:
            self._stream.close()
        else:
            self._stream.flush()
        if self.directory is not None:
            write_metadata_yaml(self.directory, metadata)

    # -- internals ----------------------------------------------------------------------------

    def _check_open(self) -> None:
        if self._closed:
            raise BagClosedError(f"BagWriter for {self.path or self._stream!r} is closed.")

    def _metadata(self) -> dict[str, Any]:
        """The bag's ``BagMetadata`` map as of now (:func:`.metadata.bag_metadata`)."""
        duration = 0 if self._start is None else self._end - self._start
        file_name = "" if self.path is None else self.path.name
        topics = [
            TopicMetadata(
                name=t.name,
                type=t.type_name,
                serialization_format="cdr",
                offered_qos_profiles=t.qos_yaml,
                type_description_hash=t.type_hash,
                message_count=t.message_count,
            )
            for t in self._topics.values()
        ]
        return bag_metadata(
            topics=topics,
            starting_time_ns=self._start,
            duration_ns=duration,
            relative_file_path=file_name,
            ros_distro=self._ros_distro,
            custom_data=self._custom_data,
        )

    def _write_metadata_record(self, metadata: dict[str, Any]) -> None:
        text = serialize_bag_metadata(metadata)
        self._writer.add_metadata(METADATA_RECORD_NAME, {METADATA_RECORD_KEY: text})


__all__ = [
    "DEFAULT_CHUNK_DURATION_NS",
    "DEFAULT_CHUNK_SIZE",
    "LIBRARY",
    "BagWriter",
    "Compression",
    "check_output",
    "message_times",
    "nanoseconds",
]
