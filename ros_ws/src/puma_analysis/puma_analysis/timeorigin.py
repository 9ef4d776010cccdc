"""The instant a recording's times are counted from: the first move's start.

Every time ``puma report`` prints and every figure's time axis is seconds from that instant, in
either clock: a lockstep run's simulated time starts near 0, a wall-clock run's ROS time is Unix
epoch seconds, and only the difference tells when in the move something happened (``puma run``
gives its fault times the same way). The move's start is the upper level's: the ``"start"``
value of the first ``/upper/status`` that has one, the move's start on the run's clock as
exact decimal seconds (:func:`puma_msgs_py.codecs.stamps.exact_seconds_to_ns`). A recording
without it counts from its first ``/joint_states`` stamp, and says so in :attr:`label`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Final

import numpy as np
import numpy.typing as npt

from puma_bag import BagMessage, deserialize
from puma_msgs_py import topics
from puma_msgs_py.codecs.stamps import exact_seconds_to_ns, ns_to_exact_seconds
from puma_msgs_py.errors import StampError

FloatArray = npt.NDArray[np.float64]
_NS_PER_S: Final = 1e9
#: What the origin is, by :attr:`TimeOrigin.source`: the axis label and the report's sentence.
_LABELS: Final = {
    "move start": "t from the move's start (s)",
    "first state": "t from the first /joint_states (s; no move start recorded)",
    "clock zero": "t on the run's clock (s; no move start, no /joint_states recorded)",
}
_SENTENCES: Final = {
    "move start": "the move's start",
    "first state": "the first /joint_states stamp (the recording has no move start on "
                   "/upper/status)",
    "clock zero": "the run's clock zero (the recording has no move start and no /joint_states)",
}


@dataclass(frozen=True, slots=True)
class TimeOrigin:
    """``ns``: the origin on the run's clock (ns); ``source``: ``"move start"`` (from
    ``/upper/status``), ``"first state"`` (the first ``/joint_states`` stamp) or
    ``"clock zero"`` (neither was recorded)."""

    ns: int
    source: str

    @property
    def label(self) -> str:
        """The time axis label: ``t from the move's start (s)``, or what the origin is instead."""
        return _LABELS[self.source]

    @property
    def sentence(self) -> str:
        """The origin in words, for the report's text."""
        return _SENTENCES[self.source]

    def seconds(self, ns: npt.ArrayLike) -> FloatArray:
        """Times ``ns`` on the run's clock (ns) as s from the origin (the subtraction in
        integer ns first, so epoch stamps keep their ns)."""
        return (np.asarray(ns, dtype=np.int64) - np.int64(self.ns)).astype(np.float64) / _NS_PER_S

    def second(self, ns: int) -> float:
        """One time ``ns`` on the run's clock as s from the origin."""
        return (ns - self.ns) / _NS_PER_S

    def as_dict(self) -> dict[str, Any]:
        """JSON form: ``clock_s`` (float) and ``clock`` (exact decimal text) on the run's
        clock, and ``source``."""
        return {"clock_s": self.ns / _NS_PER_S, "clock": ns_to_exact_seconds(self.ns),
                "source": self.source}


def move_start_ns(message: BagMessage) -> int | None:
    """The move's start (ns) an ``/upper/status`` message carries, ``None`` if it has none
    (no move yet: an empty ``"start"``) or one that does not parse."""
    status = deserialize(message.data, message.type)
    text = next((kv.value for kv in status.values if kv.key == "start"), "")
    if not text:
        return None
    try:
        return exact_seconds_to_ns(text)
    except StampError:
        return None


class OriginCollector:
    """Keeps the first move's start of the ``/upper/status`` messages fed to :meth:`add` (in
    log-time order); :attr:`move_start_ns` is ``None`` until one carries a start."""

    #: The topics an origin is read from.
    TOPICS: Final = (topics.STATUS,)

    def __init__(self) -> None:
        self.move_start_ns: int | None = None

    def add(self, message: BagMessage) -> None:
        """Take one recorded message (topics other than :data:`TOPICS` are ignored)."""
        if self.move_start_ns is None and message.topic == topics.STATUS:
            self.move_start_ns = move_start_ns(message)


def time_origin(start_ns: int | None, state_stamp_ns: Sequence[int] | npt.ArrayLike) -> TimeOrigin:
    """A recording's time origin: the first move's start ``start_ns`` (ns on the run's clock,
    from :class:`OriginCollector`), else the earliest ``/joint_states`` stamp (ns), else 0."""
    if start_ns is not None:
        return TimeOrigin(int(start_ns), "move start")
    stamps = np.asarray(state_stamp_ns, dtype=np.int64)
    if stamps.size:
        return TimeOrigin(int(stamps.min()), "first state")
    return TimeOrigin(0, "clock zero")


__all__ = ["OriginCollector", "TimeOrigin", "move_start_ns", "time_origin"]
