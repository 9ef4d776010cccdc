"""Errors raised by the contract package (topics, QoS, codecs).

One small hierarchy rooted at :class:`ContractError`, a ``ValueError``, so a caller can catch
either. Every message names the offending value. Nodes in the 200 Hz loop catch
:class:`ContractError` around a decode, drop the sample, hold the output safe and report it on
``/diagnostics``; nothing here is meant to propagate out of a callback.
"""

from __future__ import annotations


class ContractError(ValueError):
    """Base class of every error raised by :mod:`puma_msgs_py` topics, QoS and codecs."""


class SpecError(ContractError):
    """A hardware or QoS parameter is invalid (e.g. zero states per revolution, negative depth)."""


class NonFiniteError(ContractError):
    """A NaN or infinite value was given where a finite number is required."""


class WordRangeError(ContractError):
    """A hardware word is not an integer, or lies outside its register's range."""


class JointError(ContractError):
    """A joint index is not 1, 2 or 3, or a joint name is not ``joint1`` … ``joint3``."""


class MessageLayoutError(ContractError):
    """A message's names, field lengths or point layout differ from the contract."""


class StampError(ContractError):
    """A header stamp or duration is negative, out of range, or off the step grid."""


class TrajectoryError(MessageLayoutError):
    """A setpoint table or goal is malformed (times not increasing, shapes, non-finite)."""


__all__ = [
    "ContractError",
    "JointError",
    "MessageLayoutError",
    "NonFiniteError",
    "SpecError",
    "StampError",
    "TrajectoryError",
    "WordRangeError",
]
