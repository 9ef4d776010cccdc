"""Bag directories as rosbag2 writes them: ``NAME/metadata.yaml`` beside ``NAME/NAME_0.mcap``.

``ros2 bag record -o NAME`` makes the directory ``NAME`` and writes ``NAME_0.mcap`` in it; on
close, rosbag2's ``MetadataIo::write_metadata`` writes ``metadata.yaml``: the same
``BagMetadata`` the MCAP file's ``"rosbag2"`` record holds (:mod:`.metadata`), under the root
key ``rosbag2_bagfile_information``. ``ros2 bag info NAME`` and ``rosbags.rosbag2.Reader(NAME)``
read a directory through that file.

A recording path names one MCAP file when it ends in ``.mcap``, and a bag directory otherwise
(:func:`is_bag_directory`: ``runs/lead.mcap`` is a file, ``runs/lead`` and ``runs/lead/`` the
directory ``runs/lead``). Readers take either: :func:`resolve_recording` turns a directory into
the MCAP file its ``metadata.yaml`` names, or refuses it in one sentence
(:class:`~.errors.BagDirectoryError`, a ``ValueError``).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path, PurePath
from typing import Any, Final

import yaml

from puma_msgs_py.yamlfmt import dump, safe_load

from .errors import BagDirectoryError, OutputExistsError

METADATA_FILE: Final = "metadata.yaml"
"""The bag directory's metadata file."""
ROOT_KEY: Final = "rosbag2_bagfile_information"
"""``metadata.yaml``'s one root key; the ``BagMetadata`` map is under it."""
FILE_SUFFIX: Final = ".mcap"
"""The suffix of an MCAP recording (rosbag2's storage plugin ``mcap`` writes it)."""


def is_bag_directory(path: str | os.PathLike[str]) -> bool:
    """Whether a recording written to ``path`` is a bag directory (any path not ``*.mcap``)."""
    return Path(path).suffix != FILE_SUFFIX


def bag_file_of(directory: str | os.PathLike[str]) -> Path:
    """The MCAP file rosbag2 writes in bag directory ``directory``: ``NAME/NAME_0.mcap``."""
    folder = Path(directory)
    return folder / f"{folder.name}_0{FILE_SUFFIX}"


def make_bag_directory(directory: str | os.PathLike[str], *, overwrite: bool = False) -> Path:
    """Create ``directory`` (and its parents) for a recording; return its MCAP file's path.

    An existing directory is refused (:class:`~.errors.OutputExistsError`), as rosbag2 refuses
    an existing output folder, unless ``overwrite``.
    """
    folder = Path(directory)
    try:
        folder.mkdir(parents=True, exist_ok=overwrite)
    except FileExistsError:
        raise OutputExistsError(f"{folder} exists already, not overwriting.") from None
    return bag_file_of(folder)


def metadata_yaml(metadata: Mapping[str, Any]) -> str:
    """The text of ``metadata.yaml`` for a ``BagMetadata`` map (:func:`.metadata.bag_metadata`)."""
    return dump({ROOT_KEY: dict(metadata)})


def write_metadata_yaml(directory: str | os.PathLike[str], metadata: Mapping[str, Any]) -> Path:
    """Write ``directory/metadata.yaml`` for ``metadata``; return its path."""
    path = Path(directory) / METADATA_FILE
    path.write_text(metadata_yaml(metadata), encoding="utf-8")
    return path


def resolve_recording(path: str | os.PathLike[str]) -> Path:
    """The MCAP file of the recording at ``path``: ``path`` itself unless it is a directory,
    else the file its ``metadata.yaml`` names (``relative_file_paths``, read as rosbags reads
    it: the name in the directory).

    Raises :class:`~.errors.BagDirectoryError` for a directory without ``metadata.yaml``, with
    one that is not YAML or not rosbag2's (no ``rosbag2_bagfile_information`` map naming one
    MCAP file), or whose MCAP file is missing. Anything else is left to the reader.
    """
    folder = Path(path)
    if not folder.is_dir():
        return folder
    meta = folder / METADATA_FILE
    if not meta.is_file():
        unclosed = bag_file_of(folder)
        hint = (f" (a recording that was not closed: read {unclosed} itself)"
                if unclosed.is_file() else "")
        raise BagDirectoryError(
            f"{folder} is a directory without {METADATA_FILE}, not a bag directory{hint}")
    try:
        document = safe_load(meta.read_text("utf-8"))
    except (OSError, UnicodeDecodeError) as error:
        raise BagDirectoryError(f"{meta} cannot be read: {error}") from None
    except yaml.YAMLError as error:
        problem = getattr(error, "problem", None) or type(error).__name__
        raise BagDirectoryError(f"{meta} is not YAML ({problem})") from None
    info = document.get(ROOT_KEY) if isinstance(document, dict) else None
    if not isinstance(info, dict):
        raise BagDirectoryError(f"{meta} has no {ROOT_KEY} map: it is not rosbag2's metadata")
    files = info.get("relative_file_paths")
    if not isinstance(files, list) or not files or not all(isinstance(f, str) for f in files):
        raise BagDirectoryError(f"{meta} names no file in relative_file_paths")
    if len(files) > 1:
        raise BagDirectoryError(
            f"{meta} names {len(files)} files; a recording of one MCAP file can be read")
    if (storage := info.get("storage_identifier")) != "mcap":
        raise BagDirectoryError(f"{meta} names the storage {storage!r}, not 'mcap'")
    file = folder / PurePath(files[0]).name
    if not file.is_file():
        raise BagDirectoryError(
            f"{folder}: {file.name}, the file its {METADATA_FILE} names, does not exist")
    return file


__all__ = [
    "FILE_SUFFIX",
    "METADATA_FILE",
    "ROOT_KEY",
    "bag_file_of",
    "is_bag_directory",
    "make_bag_directory",
    "metadata_yaml",
    "resolve_recording",
    "write_metadata_yaml",
]
