"""The wall-time schedule of a replay: when each recorded message is published.

Plain library (no rclpy, no clock of its own): the caller hands in a monotonic clock (ns) and a
function that publishes, so tests drive it with made-up time.

:class:`Scheduler` maps log time to wall time through an anchor that moves on pause, resume,
rate changes and seeks, so none of them makes later messages look late::

    wall(t_log) = anchor_wall + (t_log - anchor_log) / rate

:class:`Playback` walks a plan's messages in log-time order and, on each :meth:`Playback.poll`,
publishes every message that is due, counting those more than :data:`LATE_NS` late. After a
stall the backlog goes out in bursts of about half a topic's QoS depth (:data:`CATCH_UP_NS`), so
a subscriber with the recorded keep-last depth takes it instead of having its queue overrun.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from typing import Final

from puma_bag import BagMessage

from .plan import NS_PER_S, ReplayError, ReplayOptions, ReplayPlan, check_rate

#: A message published more than this after its due wall time counts as late (5 ms).
LATE_NS: Final = 5_000_000
#: At most this much wall time of publishing per poll (10 ms), so other callbacks still run.
POLL_BUDGET_NS: Final = 10_000_000
#: A message this late (2 ms) starts a catch-up: a poll that is behind publishes at most half
#: a topic's QoS depth on that topic (or twice what CATCH_UP_TICK_NS of playing brings, for a
#: topic faster than that), then nothing for CATCH_UP_GAP_NS, so that subscribers (with the
#: recorded keep-last depth) take a burst after a stall before the next one comes, instead of
#: losing the oldest. (A gap, not just the end of the poll: timer events an executor queued
#: during the stall would otherwise run the next polls back to back.)
CATCH_UP_NS: Final = 2_000_000
CATCH_UP_GAP_NS: Final = 500_000
#: The polling period the catch-up bursts are sized for (the player node's 1 ms timer).
CATCH_UP_TICK_NS: Final = 1_000_000
#: Start reading a message ahead only while the next one is due more than this later (4 ms:
#: more than a chunk's decoding takes, so reading ahead never makes a message late).
READ_AHEAD_SLACK_NS: Final = 4_000_000
#: While paused, read ahead for this long per poll (2 ms).
PAUSED_READ_NS: Final = 2_000_000
#: Read at most this much log time (2 s, two chunks) and this many messages ahead.
READ_AHEAD_NS: Final = 2_000_000_000
READ_AHEAD_MAX: Final = 50_000

Clock = Callable[[], int]
"""A monotonic wall clock in ns (``time.monotonic_ns``)."""
Emit = Callable[[str, bytes], "bool | None"]
"""Publishes CDR bytes on a recorded topic (the caller maps it to the output name); returns
False when it refused the message instead (its bytes do not decode as the topic's type)."""
Source = Callable[[int], Iterable[BagMessage]]
"""Messages of the plan's topics from a log time (ns) to the end of the window, in order."""


class Scheduler:
    """Log time ↔ wall time at ``rate``: ``wall = anchor_wall + (log - anchor_log) / rate``.

    ``wall_ns`` None: not started; nothing is due and the position stays at ``log_ns`` until
    :meth:`start` (pause, resume, rate and seek apply meanwhile). While paused the position
    stays where it was and nothing is due. Before ``anchor_wall`` (a start delay) the position
    is ``anchor_log``.
    """

    def __init__(
        self, log_ns: int, wall_ns: int | None, rate: float, *, paused: bool = False
    ) -> None:
        self._log = log_ns
        self._wall = wall_ns
        self._rate = check_rate(rate)
        self._paused = paused

    @property
    def rate(self) -> float:
        """Playback speed (1 = as recorded)."""
        return self._rate

    @property
    def paused(self) -> bool:
        """True while paused."""
        return self._paused

    def position(self, wall_ns: int) -> int:
        """Log time (ns) being played at ``wall_ns``."""
        if self._paused or self._wall is None or wall_ns <= self._wall:
            return self._log
        return self._log + round((wall_ns - self._wall) * self._rate)

    def due(self, log_ns: int) -> int | None:
        """Wall time (ns) the message logged at ``log_ns`` is due; None if paused / not started."""
        if self._paused or self._wall is None:
            return None
        return self._wall + round((log_ns - self._log) / self._rate)

    def start(self, wall_ns: int) -> None:
        """Start: the current position is played at ``wall_ns`` (no effect once started)."""
        if self._wall is None:
            self._wall = wall_ns

    def _anchor(self, wall_ns: int) -> None:
        """Move the anchor to (position now, now), unless a start delay is still pending."""
        if self._wall is not None and wall_ns > self._wall:
            self._log, self._wall = self.position(wall_ns), wall_ns

    def set_rate(self, rate: float, wall_ns: int) -> None:
        """Play at ``rate`` from ``wall_ns`` on (a pending start delay is kept)."""
        rate = check_rate(rate)
        self._anchor(wall_ns)
        self._rate = rate

    def pause(self, wall_ns: int) -> None:
        """Stop the position where it is at ``wall_ns``."""
        if not self._paused:
            self._anchor(wall_ns)
            self._paused = True

    def resume(self, wall_ns: int) -> None:
        """Go on from the paused position at ``wall_ns`` (a pending start delay is kept).

        Nothing becomes late by having been paused: the anchor moves to the resume time.
        """
        if self._paused:
            if self._wall is not None:
                self._wall = max(wall_ns, self._wall)
            self._paused = False

    def seek(self, log_ns: int, wall_ns: int) -> None:
        """Jump to ``log_ns`` at ``wall_ns`` (paused stays paused; before the start: on start)."""
        self._log = log_ns
        if self._wall is not None:
            self._wall = wall_ns


@dataclass
class ReplayStats:
    """What has been published: counts per recorded topic, lateness, loops."""

    published: int = 0
    late: int = 0  #: published more than LATE_NS after the due time
    worst_late_ns: int = 0  #: largest (publish − due) seen, ns (0 if never late at all)
    loops: int = 0  #: times the window was started again (loop)
    per_topic: dict[str, int] = field(default_factory=dict)
    #: messages refused by the publisher (CDR that does not decode), per recorded topic
    refused: dict[str, int] = field(default_factory=dict)

    @property
    def late_fraction(self) -> float:
        """``late / published`` (0 with nothing published)."""
        return self.late / self.published if self.published else 0.0


class Playback:
    """Publishes a :class:`ReplayPlan`'s messages on time (see the module docstring).

    Parameters
    ----------
    source:
        ``source(log_ns)`` yields the plan's messages from ``log_ns`` to ``plan.end_ns``
        (``BagReader.messages(plan.names, start_ns=log_ns, end_ns=plan.end_ns)``).
    plan, options:
        What to play; ``options`` gives rate, loop, delay and start_paused.
    clock:
        Monotonic wall clock, ns. The first message is due ``options.delay`` s after the first
        :meth:`poll` (not after construction: an executor may take a while to start spinning).
    """

    def __init__(
        self, source: Source, plan: ReplayPlan, options: ReplayOptions, clock: Clock
    ) -> None:
        self._source = source
        self.plan = plan
        self.loop = options.loop  #: start again at the window's start after its end
        self._clock = clock
        self._delay_ns = round(options.delay * NS_PER_S)
        self._scheduler = Scheduler(plan.start_ns, None, options.rate,
                                    paused=options.start_paused)
        self.stats = ReplayStats(per_topic=dict.fromkeys(plan.names, 0))
        span_ns = max(1, plan.bag_end_ns - plan.bag_start_ns)
        self._half_depth = {t.name: max(1, t.qos.depth // 2) for t in plan.topics}
        #: messages per ns of log time, per topic (for the catch-up burst size)
        self._frequency = {t.name: t.message_count / span_ns for t in plan.topics}
        self._held_until = 0  # wall ns: no publishing before (catch-up gap)
        self.finished = False  #: the window has been played to its end (never with loop)
        self._restart(plan.start_ns)

    # -- state --------------------------------------------------------------------------

    @property
    def rate(self) -> float:
        """Playback speed."""
        return self._scheduler.rate

    @property
    def paused(self) -> bool:
        """True while paused."""
        return self._scheduler.paused

    def position_ns(self) -> int:
        """Log time being played now (ns), within the window (the end once finished)."""
        if self.finished:
            return self.plan.end_ns - 1
        return min(max(self._scheduler.position(self._clock()), self.plan.start_ns),
                   self.plan.end_ns - 1)

    # -- control ------------------------------------------------------------------------

    def set_rate(self, rate: float) -> None:
        """Play at ``rate`` (> 0) from now on; ReplayError naming a bad rate."""
        self._scheduler.set_rate(rate, self._clock())

    def pause(self) -> None:
        """Hold the position (nothing is published until :meth:`resume`)."""
        self._scheduler.pause(self._clock())

    def resume(self) -> None:
        """Go on from where it was paused."""
        self._scheduler.resume(self._clock())

    def check_seek(self, position_s: float) -> int:
        """Log time (ns) of ``position_s`` s after the recording's first message, if in the window.

        ReplayError naming the value and the window otherwise.
        """
        plan = self.plan
        window = (f"[{(plan.start_ns - plan.bag_start_ns) / NS_PER_S:.3f}, "
                  f"{(plan.end_ns - 1 - plan.bag_start_ns) / NS_PER_S:.3f}] s")
        if isinstance(position_s, bool) or not isinstance(position_s, int | float):
            raise ReplayError(f"seek position {position_s!r} is not a number of seconds")
        target = plan.bag_start_ns + round(position_s * NS_PER_S)
        if not plan.start_ns <= target < plan.end_ns:
            raise ReplayError(
                f"seek position {position_s!r} s is outside the replayed part of the recording "
                f"{window} (s after its first message)"
            )
        return target

    def seek(self, position_s: float) -> None:
        """Play on from ``position_s`` s after the recording's first message (see check_seek).

        A finished playback starts again (it was at the end).
        """
        target = self.check_seek(position_s)
        self._scheduler.seek(target, self._clock())
        self.finished = False
        self._restart(target)

    # -- publishing ---------------------------------------------------------------------

    def _restart(self, log_ns: int) -> None:
        self._messages: Iterator[BagMessage] = iter(self._source(log_ns))
        self._ahead: deque[BagMessage] = deque()
        self._next: BagMessage | None = next(self._messages, None)

    def _take(self) -> BagMessage | None:
        """The message after ``_next``: read ahead already, or from the source."""
        if self._ahead:
            return self._ahead.popleft()
        return next(self._messages, None)

    def _read_ahead(self, until_ns: int) -> None:
        """Read messages ahead while there is time: start no read after wall ``until_ns``.

        The source decodes a whole chunk (≈ 1 s of log) on the ``next()`` that reaches it.
        Done here, in the slack before the next due message, that cost is not added to any
        message's lateness; it helps when messages come in bursts with gaps of more than
        READ_AHEAD_SLACK_NS (a lockstep recording played at rate <= 1) and while paused.
        """
        nxt, ahead, clock = self._next, self._ahead, self._clock
        if nxt is None:
            return
        while (clock() < until_ns and len(ahead) < READ_AHEAD_MAX
               and (not ahead or ahead[-1].log_time - nxt.log_time < READ_AHEAD_NS)):
            message = next(self._messages, None)
            if message is None:
                return
            ahead.append(message)

    def next_due_ns(self) -> int | None:
        """Wall time (ns) the next message is due; None when paused or finished."""
        if self.finished or self._next is None:
            return None
        return self._scheduler.due(self._next.log_time)

    def poll(self, emit: Emit) -> bool:
        """Publish every message due by now (for at most POLL_BUDGET_NS); True once finished."""
        clock, stats, per_topic = self._clock, self.stats, self.stats.per_topic
        now = clock()
        self._scheduler.start(now + self._delay_ns)  # at the first poll, not at construction
        if now < self._held_until:  # a catch-up gap: subscribers take the last burst first
            return False
        budget_end = now + POLL_BUDGET_NS
        burst: dict[str, int] = {}  # messages published per topic in this poll
        behind = False  # a message of this poll was more than CATCH_UP_NS late
        while not self.finished:
            message = self._next
            if message is None:
                self._end_of_window()  # finished, or the window starts again (loop)
                now = clock()
                continue
            due = self._scheduler.due(message.log_time)
            if due is None or due > now:
                self._read_ahead(now + PAUSED_READ_NS if due is None else due - READ_AHEAD_SLACK_NS)
                return False
            if emit(message.topic, message.data) is False:
                stats.refused[message.topic] = stats.refused.get(message.topic, 0) + 1
                self._next = self._take()
                continue
            late = clock() - due
            stats.published += 1
            per_topic[message.topic] += 1
            if late > LATE_NS:
                stats.late += 1
            stats.worst_late_ns = max(stats.worst_late_ns, late)
            self._next = self._take()
            burst[message.topic] = sent = burst.get(message.topic, 0) + 1
            behind = behind or late > CATCH_UP_NS
            if behind and sent >= self._burst_size(message.topic):  # catching up: a gap
                self._held_until = clock() + CATCH_UP_GAP_NS
                return False
            now = clock()
            if now > budget_end:
                return False
        return True

    def _burst_size(self, topic: str) -> int:
        """Messages of ``topic`` per catch-up burst: half its QoS depth, or twice what one
        CATCH_UP_TICK_NS of playing brings, if more (a fast topic still catches up)."""
        per_tick = self._frequency[topic] * self.rate * CATCH_UP_TICK_NS
        return max(self._half_depth[topic], math.ceil(2.0 * per_tick))

    def _end_of_window(self) -> None:
        if not self.loop:
            self.finished = True
            return
        self.stats.loops += 1
        self._scheduler.seek(self.plan.start_ns, self._clock())
        self._restart(self.plan.start_ns)
        if self._next is None:  # an empty window: nothing to loop over
            self.finished = True

    # -- reports ------------------------------------------------------------------------

    def progress(self) -> str:
        """One line: position / end of the window (s after the first message), rate, state."""
        plan = self.plan
        at = (self.position_ns() - plan.bag_start_ns) / NS_PER_S
        end = (plan.end_ns - 1 - plan.bag_start_ns) / NS_PER_S
        state = "finished" if self.finished else "paused" if self.paused else "playing"
        return (f"replay {at:8.3f} / {end:.3f} s  rate {self.rate:g}  {state}  "
                f"{self.stats.published} published, {self.stats.late} late")

    def summary(self) -> str:
        """One sentence: messages published, topics, loops, late messages and the worst."""
        s = self.stats
        loops = f" ({s.loops} loops)" if s.loops else ""
        refused = "".join(
            f"; {n} on {topic} not published (their CDR does not decode)"
            for topic, n in sorted(s.refused.items())
        )
        return (
            f"published {s.published} messages on {sum(1 for n in s.per_topic.values() if n)} "
            f"topics{loops}; {s.late} ({100.0 * s.late_fraction:.2f} %) more than "
            f"{LATE_NS / 1e6:g} ms late, worst {max(s.worst_late_ns, 0) / 1e6:.3f} ms{refused}"
        )


__all__ = [
    "CATCH_UP_GAP_NS",
    "CATCH_UP_NS",
    "CATCH_UP_TICK_NS",
    "LATE_NS",
    "POLL_BUDGET_NS",
    "Playback",
    "ReplayStats",
    "Scheduler",
]
