"""MCAP recording and reading in rosbag2's own layout (Jazzy), as a plain library.

No rclpy import here: :class:`BagWriter` takes CDR bytes and :class:`BagReader` yields them;
:func:`deserialize` decodes them with rosbags' type store (:mod:`.serialization`), which
:func:`serialize` also encodes with.

- :mod:`.schema`: rosbag2's concatenated ``ros2msg`` definitions and ``RIHS01`` type hashes.
- :mod:`.qos`: the ``offered_qos_profiles`` YAML of a topic.
- :mod:`.metadata`: the ``rosbag2`` / ``serialized_metadata`` record (BagMetadata version 9).
- :mod:`.writer`: :class:`BagWriter`.
- :mod:`.background`: :class:`BackgroundBagWriter`, the same writer in a child process
  (:mod:`.writer_process`, which the package does not import).
- :mod:`.reader`: :class:`BagReader`, also for files cut short by a killed recorder.
- :mod:`.bagdir`: bag directories (``NAME/metadata.yaml`` and ``NAME/NAME_0.mcap``), which the
  writers write for any path not ending in ``.mcap`` and the reader reads
  (:func:`resolve_recording`).
"""

from .background import BackgroundBagWriter
from .bagdir import is_bag_directory, resolve_recording
from .errors import (
    BagClosedError,
    BagDirectoryError,
    BagError,
    CorruptBagError,
    DefinitionNotFoundError,
    InvalidQosError,
    InvalidTimestampError,
    NotMcapError,
    OutputExistsError,
    OutputUnwritableError,
    TopicConflictError,
    TypeNameError,
    UnknownTopicError,
    WriterProcessError,
)
from .qos import offered_qos_yaml, parse_offered_qos, qos_profile_dict
from .reader import BagMessage, BagReader, TopicInfo
from .schema import MessageDefinition, message_definition, schema_text, type_hash
from .serialization import DecodeError, deserialize, header_stamp_ns, serialize
from .writer import BagWriter, check_output

__all__ = [
    "BackgroundBagWriter",
    "BagClosedError",
    "BagDirectoryError",
    "BagError",
    "BagMessage",
    "BagReader",
    "BagWriter",
    "CorruptBagError",
    "DecodeError",
    "DefinitionNotFoundError",
    "InvalidQosError",
    "InvalidTimestampError",
    "MessageDefinition",
    "NotMcapError",
    "OutputExistsError",
    "OutputUnwritableError",
    "TopicConflictError",
    "TopicInfo",
    "TypeNameError",
    "UnknownTopicError",
    "WriterProcessError",
    "check_output",
    "deserialize",
    "header_stamp_ns",
    "is_bag_directory",
    "message_definition",
    "offered_qos_yaml",
    "parse_offered_qos",
    "qos_profile_dict",
    "resolve_recording",
    "schema_text",
    "serialize",
    "type_hash",
]
