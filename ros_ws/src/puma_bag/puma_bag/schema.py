"""Message definitions for MCAP schemas, built exactly as rosbag2 builds them.

rosbag2 (``LocalMessageDefinitionSource::get_full_text``, Jazzy) stores, for each type, the raw
text of its ``.msg`` file followed by the text of every type it depends on, depth first and
without repeats, each after a delimiter line of 80 ``=`` and a line ``MSG: <type as written>``.
Dependencies are found with rosbag2's regular expression and visited in sorted order; a name
without a package gets that of the file using it; file texts are copied verbatim, so the result
is byte-identical to what ``ros2 bag record`` writes. When a ``.msg`` file is missing anywhere
in the tree, the ``.idl`` files are used (encoding ``ros2idl``).

The files come from ``<prefix>/share/<pkg>/msg/`` for each prefix of ``AMENT_PREFIX_PATH`` (or
``sys.prefix``), where the ROS wheels from PyPI install them, beside the ``<Type>.json`` type
descriptions that carry the ``RIHS01_…`` type hash; then from :data:`BUNDLED_SHARE`, the
definitions this package ships of the types no wheel installs (``tf2_msgs/msg/TFMessage``; their
sources in its ``README.md``). A prefix that holds the package wins over the bundled copy.
"""

from __future__ import annotations

import json
import os
import re
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from .errors import DefinitionNotFoundError, TypeNameError

#: The bundled ``share`` tree: ``<pkg>/msg/<Type>.msg`` and ``.json`` of types no wheel ships.
BUNDLED_SHARE = Path(__file__).resolve().parent / "data" / "share"
#: rosbag2's delimiter line between two definitions (80 ``=`` characters).
DELIMITER_LINE = "=" * 80

_PACKAGE_TYPENAME = re.compile(r"^([a-zA-Z0-9_]+)/(?:msg/)?([a-zA-Z0-9_]+)$")
_MSG_FIELD_TYPE = re.compile(r"(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+", re.ASCII)
_IDL_FIELD_TYPE = re.compile(r"(?:^|\n)#include\s+(?:\"|<)([a-zA-Z0-9_/]+)\.idl(?:\"|>)", re.ASCII)
_PRIMITIVE_TYPES = frozenset(
    {
        "bool", "byte", "char", "float32", "float64", "int8", "uint8",
        "int16", "uint16", "int32", "uint32", "int64", "uint64", "string",
    }
)  # fmt: skip
_MAX_RECURSION_DEPTH = 50  # ROSBAG2_CPP_LOCAL_MESSAGE_DEFINITION_SOURCE_MAX_RECURSION_DEPTH


@dataclass(frozen=True)
class MessageDefinition:
    """What an MCAP schema record needs for one ROS message type.

    Attributes
    ----------
    type_name:
        Full type name as given, e.g. ``sensor_msgs/msg/JointState`` (the schema name).
    encoding:
        ``"ros2msg"`` or ``"ros2idl"`` (the schema encoding).
    text:
        The concatenated definition (the schema data, UTF-8 encoded).
    type_hash:
        ``RIHS01_<64 hex digits>`` from the installed type description, or ``""`` if unknown.
    """

    type_name: str
    encoding: str
    text: str
    type_hash: str


def default_share_dirs() -> list[Path]:
    """Return ``<prefix>/share`` for each prefix of ``AMENT_PREFIX_PATH`` (else ``sys.prefix``),
    then :data:`BUNDLED_SHARE`."""
    prefixes = [p for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    if not prefixes:
        prefixes = [sys.prefix]
    return [*(Path(p) / "share" for p in prefixes), BUNDLED_SHARE]


def _split_type_name(type_name: str) -> tuple[str, str]:
    """Return ``(package, Type)`` of ``pkg/msg/Type`` or ``pkg/Type``."""
    match = _PACKAGE_TYPENAME.match(type_name)
    if match is None:
        raise TypeNameError(
            f"Message type name {type_name!r} is not of the form 'pkg/msg/Type' or 'pkg/Type'."
        )
    return match.group(1), match.group(2)


def _share_dirs(share_dirs: Sequence[str | os.PathLike[str]] | None) -> list[Path]:
    return default_share_dirs() if share_dirs is None else [Path(d) for d in share_dirs]


def _find_file(type_name: str, suffix: str, share_dirs: list[Path]) -> Path | None:
    """Find ``<share>/<pkg>/msg/<Type><suffix>`` in the first share dir that has ``<pkg>``.

    Like ``ament_index_cpp::get_package_share_directory``, the first prefix that holds the
    package wins, even if a later one would also have the file.
    """
    package, name = _split_type_name(type_name)
    for share in share_dirs:
        package_dir = share / package
        if package_dir.is_dir():
            candidate = package_dir / "msg" / f"{name}{suffix}"
            return candidate if candidate.is_file() else None
    return None


def parse_msg_dependencies(text: str, package: str) -> list[str]:
    """Return the non-primitive field types of a ``.msg`` text, sorted, as rosbag2 finds them.

    A type without a package gets ``package``: ``JointTrajectoryPoint`` in trajectory_msgs
    becomes ``trajectory_msgs/JointTrajectoryPoint``; ``std_msgs/Header`` stays as written.
    """
    found: set[str] = set()
    for match in _MSG_FIELD_TYPE.finditer(text):
        type_ = match.group(1)
        if type_ in _PRIMITIVE_TYPES:
            continue
        found.add(type_ if "/" in type_ else f"{package}/{type_}")
    return sorted(found)


def parse_idl_dependencies(text: str) -> list[str]:
    """Return the ``#include``-d types of an ``.idl`` text, sorted (``pkg/msg/Type``)."""
    return sorted({m.group(1) for m in _IDL_FIELD_TYPE.finditer(text)})


class _MissingFileError(Exception):
    """Internal: a definition file was not found (triggers the IDL fallback)."""

    def __init__(self, type_name: str) -> None:
        super().__init__(type_name)
        self.type_name = type_name


def _full_text(root: str, idl: bool, share_dirs: list[Path]) -> str:
    """rosbag2's ``append_recursive`` for one format, from the root type."""
    suffix, tag = (".idl", "IDL") if idl else (".msg", "MSG")
    seen: set[str] = set()
    cache: dict[str, str] = {}

    def load(type_name: str) -> str:
        if type_name not in cache:
            path = _find_file(type_name, suffix, share_dirs)
            if path is None:
                raise _MissingFileError(type_name)
            # Raw bytes, no newline translation: rosbag2 copies the file as it is.
            cache[type_name] = path.read_bytes().decode("utf-8", "surrogateescape")
        return cache[type_name]

    def append_recursive(type_name: str, depth: int) -> str:
        if depth <= 0:
            raise DefinitionNotFoundError(
                f"Reached max recursion depth resolving definition of {root!r}."
            )
        text = load(type_name)
        if idl:
            dependencies = parse_idl_dependencies(text)
        else:
            dependencies = parse_msg_dependencies(text, _split_type_name(type_name)[0])
        parts = [text]
        for dep in dependencies:
            if dep in seen:
                continue
            seen.add(dep)
            parts.append(f"\n{DELIMITER_LINE}\n{tag}: {dep}\n")
            parts.append(append_recursive(dep, depth - 1))
        return "".join(parts)

    body = append_recursive(root, _MAX_RECURSION_DEPTH)
    return f"{DELIMITER_LINE}\n{tag}: {root}\n{body}" if idl else body


def type_hash(type_name: str, share_dirs: Sequence[str | os.PathLike[str]] | None = None) -> str:
    """Return the ``RIHS01_…`` hash of a type from its installed ``.json``, or ``""``.

    The wheels install ``<share>/<pkg>/msg/<Type>.json`` with a ``type_hashes`` list; the entry
    whose ``type_name`` is ``pkg/msg/Type`` is the type's own hash (the value ``ros2 topic info
    -v`` shows and rosbag2 stores as ``topic_type_hash``).
    """
    package, name = _split_type_name(type_name)
    full = f"{package}/msg/{name}"
    path = _find_file(type_name, ".json", _share_dirs(share_dirs))
    if path is None:
        return ""
    try:
        description = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return ""
    hashes = description.get("type_hashes", []) if isinstance(description, dict) else []
    for entry in hashes:
        if isinstance(entry, dict) and entry.get("type_name") == full:
            value = entry.get("hash_string", "")
            return value if isinstance(value, str) else ""
    return ""


def message_definition(
    type_name: str, share_dirs: Sequence[str | os.PathLike[str]] | None = None
) -> MessageDefinition:
    """Return the schema (encoding, concatenated text, type hash) rosbag2 records for a type.

    Raises
    ------
    TypeNameError
        ``type_name`` is not ``pkg/msg/Type`` or ``pkg/Type`` (services are not supported).
    DefinitionNotFoundError
        Neither the ``.msg`` nor the ``.idl`` tree of the type is installed.
    """
    _split_type_name(type_name)
    dirs = _share_dirs(share_dirs)
    try:
        text, encoding = _full_text(type_name, False, dirs), "ros2msg"
    except _MissingFileError as missing_msg:
        try:
            text, encoding = _full_text(type_name, True, dirs), "ros2idl"
        except _MissingFileError as missing_idl:
            searched = ", ".join(str(d) for d in dirs) or "(none)"
            raise DefinitionNotFoundError(
                f"No .msg file for {missing_msg.type_name!r} (needed by {type_name!r}) and no "
                f".idl file for {missing_idl.type_name!r} in share directories: {searched}."
            ) from None
    return MessageDefinition(type_name, encoding, text, type_hash(type_name, dirs))


def schema_text(type_name: str, share_dirs: Sequence[str | os.PathLike[str]] | None = None) -> str:
    """Return rosbag2's concatenated definition text of ``type_name`` (see module docstring)."""
    return message_definition(type_name, share_dirs).text


__all__ = [
    "BUNDLED_SHARE",
    "DELIMITER_LINE",
    "MessageDefinition",
    "default_share_dirs",
    "message_definition",
    "parse_idl_dependencies",
    "parse_msg_dependencies",
    "schema_text",
    "type_hash",
]
