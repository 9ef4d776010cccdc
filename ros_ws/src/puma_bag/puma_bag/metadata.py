"""rosbag2's ``BagMetadata`` (version 9, Jazzy) as stored in an MCAP metadata record.

rosbag2_storage_mcap's ``update_metadata`` writes a metadata record named ``"rosbag2"`` with one
key, ``"serialized_metadata"``: the ``YAML::convert<BagMetadata>::encode`` of the bag's metadata.
Unlike ``metadata.yaml`` in a bag directory, that YAML has **no** ``rosbag2_bagfile_information``
root key: its top-level keys are ``version``, ``storage_identifier``, ``duration``,
``starting_time``, ``message_count``, ``topics_with_message_count``, ``compression_format``,
``compression_mode``, ``relative_file_paths``, ``files``, ``custom_data``, ``ros_distro``.
rosbag2 writes the record when the file is opened (no messages, ``starting_time`` =
INT64_MAX) and again on close; a reader takes the last one.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import yaml

from puma_msgs_py.yamlfmt import dump, safe_load

from .qos import parse_offered_qos

#: ``BagMetadata::version`` in Jazzy.
METADATA_VERSION = 9
#: ``std::chrono::nanoseconds::max()``: rosbag2's ``starting_time`` before the first message.
NO_START_TIME = 2**63 - 1
#: Name and key of the MCAP metadata record.
METADATA_RECORD_NAME = "rosbag2"
METADATA_RECORD_KEY = "serialized_metadata"


@dataclass(frozen=True)
class TopicMetadata:
    """One entry of ``topics_with_message_count``.

    ``offered_qos_profiles`` is the channel's YAML text; it is embedded as a YAML list.
    """

    name: str
    type: str
    serialization_format: str
    offered_qos_profiles: str
    type_description_hash: str
    message_count: int


def bag_metadata(
    *,
    topics: Sequence[TopicMetadata],
    starting_time_ns: int | None,
    duration_ns: int,
    relative_file_path: str,
    ros_distro: str,
    custom_data: Mapping[str, str] | None = None,
) -> dict[str, Any]:
    """Return the version-9 ``BagMetadata`` map of one MCAP file, keys in rosbag2's order.

    ``starting_time_ns=None`` (no message yet) is written as rosbag2 writes it, INT64_MAX.
    Compression fields are empty: MCAP chunk compression is a storage option, not rosbag2's
    file/message compression.
    """
    start = NO_START_TIME if starting_time_ns is None else starting_time_ns
    count = sum(t.message_count for t in topics)
    return {
        "version": METADATA_VERSION,
        "storage_identifier": "mcap",
        "duration": {"nanoseconds": duration_ns},
        "starting_time": {"nanoseconds_since_epoch": start},
        "message_count": count,
        "topics_with_message_count": [
            {
                "topic_metadata": {
                    "name": t.name,
                    "type": t.type,
                    "serialization_format": t.serialization_format,
                    "offered_qos_profiles": parse_offered_qos(t.offered_qos_profiles),
                    "type_description_hash": t.type_description_hash,
                },
                "message_count": t.message_count,
            }
            for t in topics
        ],
        "compression_format": "",
        "compression_mode": "",
        "relative_file_paths": [relative_file_path],
        "files": [
            {
                "path": relative_file_path,
                "starting_time": {"nanoseconds_since_epoch": start},
                "duration": {"nanoseconds": duration_ns},
                "message_count": count,
            }
        ],
        "custom_data": dict(custom_data) if custom_data else None,
        "ros_distro": ros_distro,
    }


def serialize_bag_metadata(metadata: Mapping[str, Any]) -> str:
    """Return the ``serialized_metadata`` text (yaml-cpp layout) of a ``BagMetadata`` map."""
    return dump(metadata)


def parse_bag_metadata(text: str) -> dict[str, Any] | None:
    """Parse a ``serialized_metadata`` text; ``None`` if it is not a YAML map with ``version``."""
    try:
        value = safe_load(text)
    except yaml.YAMLError:
        return None
    if not isinstance(value, dict) or "version" not in value:
        return None
    return value


__all__ = [
    "METADATA_RECORD_KEY",
    "METADATA_RECORD_NAME",
    "METADATA_VERSION",
    "NO_START_TIME",
    "TopicMetadata",
    "bag_metadata",
    "parse_bag_metadata",
    "serialize_bag_metadata",
]
