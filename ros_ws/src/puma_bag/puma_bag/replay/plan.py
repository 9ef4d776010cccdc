"""What a replay publishes: options, topic selection, remapping, QoS and the time window.

Plain library (no rclpy): :func:`plan_replay` turns a recording's topics
(:attr:`puma_bag.BagReader.topics`) and :class:`ReplayOptions` (``ros2 bag play``'s options)
into a :class:`ReplayPlan`: the topics to publish, each with its output name and the QoS profile
to offer, and the window of log time to play. Topic patterns are matched against the whole name
(``re.fullmatch``); ``clock`` publishes ``/clock`` from the log time and drops the recorded one.

QoS, as rosbag2's player: each topic is offered what its recorded publishers offered (the
channel's ``offered_qos_profiles``): reliable only if every one was, transient-local only if
every one was, the largest keep-last depth, the strictest deadline and liveliness lease (so
readers that matched the original publishers match the replay); lifespan and manual liveliness
are not carried over (rates change in a replay).
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any, Final

from puma_bag import InvalidQosError, TopicInfo, parse_offered_qos
from puma_msgs_py.qos import (
    DURABILITY_POLICIES,
    HISTORY_POLICIES,
    RELIABILITY_POLICIES,
    QosSpec,
)

CLOCK_TOPIC: Final = "/clock"
#: What is offered for a topic whose recording holds no QoS (rosbag2's default, rclcpp's 10).
DEFAULT_QOS: Final = QosSpec(reliability="reliable", durability="volatile", depth=10)
NS_PER_S: Final = 1_000_000_000
_INFINITE_S: Final = 2_147_483_647  # rmw's older "infinite" (INT32_MAX s); v9 writes INT64_MAX ns
#: An absolute ROS name: ``/`` then tokens of letters, digits and ``_`` (not starting with a digit).
_NAME: Final = re.compile(r"(?:/[A-Za-z_][A-Za-z0-9_]*)+")


class ReplayError(ValueError):
    """A replay option, or the recording, does not allow the replay; the message says why."""


MAX_REPLAY_S = 86_400.0
"""s: the longest offset, duration or start-up delay of a replay (a day; a recording's times
are uint64 ns, and a wait longer than this is a typo, not a plan)."""


def check_rate(rate: float) -> float:
    """Return ``rate`` (playback speed, 1 = as recorded) if finite and > 0; else ReplayError."""
    if isinstance(rate, bool) or not isinstance(rate, int | float) or not math.isfinite(rate):
        raise ReplayError(f"rate {rate!r} is not a finite number")
    if rate <= 0.0:
        raise ReplayError(f"rate {rate!r} must be > 0 (1.0 = as recorded)")
    return float(rate)


def _seconds(
    name: str, value: float | None, *, positive: bool = False, high: float = math.inf
) -> None:
    if value is None:
        return
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise ReplayError(f"{name} {value!r} is not a finite number of seconds")
    if value < 0.0 or (positive and value == 0.0):
        raise ReplayError(f"{name} {value!r} s must be {'> 0' if positive else '>= 0'}")
    if value > high:
        raise ReplayError(f"{name} {value!r} s is beyond {high:g} s")


def parse_remap(text: str) -> tuple[str, str]:
    """``"/old:=/new"`` → ``("/old", "/new")``; ReplayError naming the text if malformed."""
    old, sep, new = text.partition(":=")
    if not sep:
        raise ReplayError(f"remap {text!r} is not of the form /old:=/new")
    for name in (old, new):
        if not _NAME.fullmatch(name):
            raise ReplayError(
                f"remap {text!r}: {name!r} is not an absolute topic name (e.g. /joint_states)"
            )
    return old, new


def compile_patterns(kind: str, patterns: Iterable[str]) -> tuple[re.Pattern[str], ...]:
    """Compile topic names / regular expressions; ReplayError naming a bad one and ``kind``."""
    compiled = []
    for pattern in patterns:
        if not isinstance(pattern, str) or not pattern:
            raise ReplayError(f"{kind} pattern {pattern!r} is not a topic name or a regex")
        try:
            compiled.append(re.compile(pattern))
        except re.error as error:
            raise ReplayError(
                f"{kind} pattern {pattern!r} is not a regular expression ({error})"
            ) from None
    return tuple(compiled)


@dataclass(frozen=True)
class ReplayOptions:
    """``ros2 bag play``'s options (see the module docstring); validated on construction."""

    rate: float = 1.0  #: playback speed (> 0); 2.0 plays twice as fast as recorded
    loop: bool = False  #: start again at the window's start after its end
    topics: tuple[str, ...] = ()  #: names or regexes to replay (empty: all)
    exclude: tuple[str, ...] = ()  #: names or regexes not to replay
    start_offset: float = 0.0  #: s of log time after the first message where playing starts
    duration: float | None = None  #: s of log time to play (> 0); None = to the end
    delay: float = 0.0  #: wall s between start-up and the first message (>= 0)
    start_paused: bool = False  #: start paused (resume with the ``paused`` parameter)
    remap: tuple[tuple[str, str], ...] = ()  #: (old, new) topic names
    clock: bool = True  #: publish /clock from the log time (and drop the recorded /clock)
    clock_hz: float = 100.0  #: /clock messages per wall second (> 0)
    include: tuple[re.Pattern[str], ...] = field(init=False, repr=False, compare=False)
    excluded: tuple[re.Pattern[str], ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        check_rate(self.rate)
        _seconds("start_offset", self.start_offset, high=MAX_REPLAY_S)
        _seconds("duration", self.duration, positive=True, high=MAX_REPLAY_S)
        _seconds("delay", self.delay, high=MAX_REPLAY_S)
        _seconds("clock_hz", self.clock_hz, positive=True)
        object.__setattr__(self, "include", compile_patterns("topics", self.topics))
        object.__setattr__(self, "excluded", compile_patterns("exclude", self.exclude))
        olds = [old for old, _ in self.remap]
        for old in olds:
            if olds.count(old) > 1:
                raise ReplayError(f"remap names {old!r} more than once")

    @classmethod
    def with_remap_text(cls, remap: Sequence[str], **kwargs: Any) -> ReplayOptions:
        """Options with ``remap`` given as ``old:=new`` strings (CLI flags, ROS parameters)."""
        return cls(remap=tuple(parse_remap(text) for text in remap), **kwargs)


@dataclass(frozen=True)
class PlannedTopic:
    """One recorded topic the replay publishes."""

    name: str  #: topic in the recording
    output: str  #: topic published (``name`` unless remapped)
    type: str  #: full ROS type, e.g. ``sensor_msgs/msg/JointState``
    qos: QosSpec  #: profile offered
    message_count: int  #: messages of the topic in the whole recording


@dataclass(frozen=True)
class ReplayPlan:
    """The topics to publish and the window ``[start_ns, end_ns)`` of log time to play."""

    topics: tuple[PlannedTopic, ...]
    bag_start_ns: int  #: log time of the recording's first message
    bag_end_ns: int  #: log time of its last message
    start_ns: int  #: first log time played
    end_ns: int  #: log times before this are played
    notes: tuple[str, ...] = ()  #: one sentence per thing the user should know (warnings)
    clock_dropped: bool = False  #: the recording's /clock is not replayed (``clock`` is on)

    @property
    def names(self) -> tuple[str, ...]:
        """Recorded names of the topics played."""
        return tuple(t.name for t in self.topics)

    def without(self, names: Iterable[str], reason: str) -> ReplayPlan:
        """This plan minus the topics ``names`` (a note says why); ReplayError if none is left."""
        gone = set(names)
        kept = tuple(t for t in self.topics if t.name not in gone)
        if not kept:
            raise ReplayError(f"no topic left to replay: {reason}")
        notes = tuple(f"not replaying {name}: {reason}" for name in sorted(gone))
        return replace(self, topics=kept, notes=self.notes + notes)


def _policy(value: Any, table: Mapping[str, int]) -> str:
    """A policy as its name (metadata version 8 stored the rmw enum integer)."""
    if isinstance(value, int) and not isinstance(value, bool):
        return next((name for name, number in table.items() if number == value), "unknown")
    return str(value)


def _duration_ns(value: Mapping[str, Any]) -> int | None:
    """``{sec, nsec}`` → ns; zero and rmw's infinite forms → ``None`` (not set)."""
    sec, nsec = int(value["sec"]), int(value["nsec"])
    if sec >= _INFINITE_S or (sec == 0 and nsec == 0) or sec < 0:
        return None
    return sec * NS_PER_S + nsec


def _strictest(values: Iterable[int | None]) -> int | None:
    finite = [v for v in values if v is not None]
    return min(finite) if finite else None


def playback_qos(topic: str, text: str) -> tuple[QosSpec, list[str]]:
    """The profile to offer on ``topic`` given its recorded ``offered_qos_profiles`` ``text``.

    Returns the profile and notes (sentences) on what could not be carried over.
    """
    try:
        profiles = parse_offered_qos(text)
    except InvalidQosError as error:
        return DEFAULT_QOS, [f"{topic}: unreadable recorded QoS ({error}); offering the default"]
    if not profiles:
        return DEFAULT_QOS, []
    notes: list[str] = []
    reliabilities = {_policy(p["reliability"], RELIABILITY_POLICIES) for p in profiles}
    durabilities = {_policy(p["durability"], DURABILITY_POLICIES) for p in profiles}
    histories = [_policy(p["history"], HISTORY_POLICIES) for p in profiles]
    reliability = "best_effort" if "best_effort" in reliabilities else "reliable"
    if len(reliabilities) > 1:
        notes.append(f"{topic}: recorded publishers offered {sorted(reliabilities)} "
                     "reliability; offering best_effort")
    durability = "transient_local" if durabilities == {"transient_local"} else "volatile"
    if len(durabilities) > 1:
        notes.append(f"{topic}: recorded publishers offered {sorted(durabilities)} "
                     "durability; offering volatile")
    depths = [int(p["depth"]) for p, h in zip(profiles, histories, strict=True)
              if h == "keep_last" and int(p["depth"]) >= 1]
    history = "keep_all" if "keep_all" in histories else "keep_last"
    depth = max(depths) if depths else DEFAULT_QOS.depth
    spec = QosSpec(
        reliability=reliability,
        durability=durability,
        depth=depth,
        history=history,
        deadline_ns=_strictest(_duration_ns(p["deadline"]) for p in profiles),
        liveliness_lease_duration_ns=_strictest(
            _duration_ns(p["liveliness_lease_duration"]) for p in profiles
        ),
    )
    return spec, notes


def _window(
    start_ns: int | None, end_ns: int | None, options: ReplayOptions
) -> tuple[int, int, int, int]:
    if start_ns is None or end_ns is None:
        raise ReplayError("the recording has no messages to replay")
    offset_ns = round(options.start_offset * NS_PER_S)
    first = start_ns + offset_ns
    if first > end_ns:
        raise ReplayError(
            f"start_offset {options.start_offset!r} s is beyond the end of the recording "
            f"({(end_ns - start_ns) / NS_PER_S:.3f} s of messages)"
        )
    last = end_ns + 1
    if options.duration is not None:
        last = min(last, first + max(1, round(options.duration * NS_PER_S)))
    return start_ns, end_ns, first, last


def _selected(name: str, options: ReplayOptions) -> bool:
    if options.include and not any(p.fullmatch(name) for p in options.include):
        return False
    return not any(p.fullmatch(name) for p in options.excluded)


def plan_replay(
    topics: Mapping[str, TopicInfo],
    start_ns: int | None,
    end_ns: int | None,
    options: ReplayOptions,
) -> ReplayPlan:
    """Plan the replay of a recording with ``topics`` whose messages span ``[start, end]`` ns.

    Topics with no message are left out (the recorder opens a channel for every topic of the
    contract). Raises :class:`ReplayError` when nothing would be played, a remap names a topic
    the recording lacks or sends two topics (or one onto the published ``/clock``) to one name,
    or ``start_offset`` lies beyond the last message.
    """
    bag_start, bag_end, first, last = _window(start_ns, end_ns, options)
    notes: list[str] = []
    for kind, patterns, compiled in (
        ("topics", options.topics, options.include),
        ("exclude", options.exclude, options.excluded),
    ):
        for text, pattern in zip(patterns, compiled, strict=True):
            if not any(pattern.fullmatch(name) for name in topics):
                notes.append(f"{kind} pattern {text!r} matches no topic of the recording")
    remap = dict(options.remap)
    for old, new in remap.items():
        if old not in topics:
            raise ReplayError(
                f"remap {old}:={new}: {old} is not a topic of the recording "
                f"(it has {', '.join(sorted(topics)) or 'none'})"
            )
    planned: list[PlannedTopic] = []
    clock_dropped = False
    for name, info in sorted(topics.items()):
        if info.message_count == 0 or not _selected(name, options):
            continue
        if options.clock and name == CLOCK_TOPIC:
            clock_dropped = True
            continue
        qos, qos_notes = playback_qos(name, info.offered_qos_profiles)
        notes.extend(qos_notes)
        planned.append(PlannedTopic(name, remap.get(name, name), info.type, qos,
                                    info.message_count))
    if not planned:
        raise ReplayError(
            "no topic to replay: the recording's topics with messages are "
            f"{', '.join(sorted(n for n, i in topics.items() if i.message_count)) or 'none'}, "
            f"and topics={list(options.topics)}, exclude={list(options.exclude)} leave none"
        )
    outputs: dict[str, str] = {CLOCK_TOPIC: "the published /clock"} if options.clock else {}
    for topic in planned:
        if topic.output in outputs:
            raise ReplayError(
                f"remap sends {topic.name} to {topic.output}, which is also "
                f"{outputs[topic.output]}"
            )
        outputs[topic.output] = f"where {topic.name} is replayed"
    return ReplayPlan(tuple(planned), bag_start, bag_end, first, last, tuple(notes),
                      clock_dropped)


__all__ = [
    "CLOCK_TOPIC",
    "DEFAULT_QOS",
    "PlannedTopic",
    "ReplayError",
    "ReplayOptions",
    "ReplayPlan",
    "check_rate",
    "compile_patterns",
    "parse_remap",
    "plan_replay",
    "playback_qos",
]
