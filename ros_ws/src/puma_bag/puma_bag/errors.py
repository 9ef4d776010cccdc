"""Errors raised by :mod:`puma_bag`.

One small hierarchy, rooted at :class:`BagError`. Each class also subclasses the builtin
exception a caller would naturally catch (``ValueError`` for bad input, ``LookupError`` for a
missing name, ...), and every message names the offending value.
"""

from __future__ import annotations


class BagError(Exception):
    """Base class of every error raised by the bag package."""


class NotMcapError(BagError, ValueError):
    """The input is not an MCAP file (wrong magic bytes)."""


class CorruptBagError(BagError, ValueError):
    """An MCAP file with an intact summary has a record that cannot be decoded."""


class InvalidTimestampError(BagError, ValueError):
    """A log or publish time is not a non-negative integer number of nanoseconds."""


class UnknownTopicError(BagError, LookupError):
    """A message was written to a topic that was never registered with ``add_topic``."""


class TopicConflictError(BagError, ValueError):
    """A topic was registered twice with different types or QoS."""


class InvalidQosError(BagError, ValueError):
    """An ``offered_qos_profiles`` YAML text is not a list of QoS profile maps."""


class TypeNameError(BagError, ValueError):
    """A ROS type name is not of the form ``pkg/msg/Type`` (or ``pkg/Type``)."""


class DefinitionNotFoundError(BagError, LookupError):
    """No ``.msg`` (nor ``.idl``) file for a type was found in the share directories."""


class BagClosedError(BagError, RuntimeError):
    """The writer or reader was used after ``close()``."""


class BagDirectoryError(BagError, ValueError):
    """A directory that is not a readable bag directory (``metadata.yaml`` and its MCAP file)."""


class OutputExistsError(BagError, FileExistsError):
    """The output path exists and overwriting was not requested."""


class OutputUnwritableError(BagError, PermissionError):
    """The output's directory cannot be created or written in."""


class WriterProcessError(BagError, RuntimeError):
    """The process of a :class:`~.background.BackgroundBagWriter` failed, exited or did not
    answer in time."""


__all__ = [
    "BagClosedError",
    "BagDirectoryError",
    "BagError",
    "CorruptBagError",
    "DefinitionNotFoundError",
    "InvalidQosError",
    "InvalidTimestampError",
    "NotMcapError",
    "OutputExistsError",
    "OutputUnwritableError",
    "TopicConflictError",
    "TypeNameError",
    "UnknownTopicError",
    "WriterProcessError",
]
