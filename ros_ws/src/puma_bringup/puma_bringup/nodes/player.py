"""The player node: republishes a recording with its original timing, types and QoS.

A thin adapter around :mod:`puma_bag.replay` (what to publish, and when). Every selected topic
is republished **raw** (the recorded CDR bytes), under its recorded type, offering the QoS its
recorded publishers offered, optionally remapped; a message whose bytes do not decode as its
type (a damaged file) is not published, but warned about and counted. A message logged at
``t`` is published at ``start + (t − t0) / rate`` on the steady clock by a 1 ms timer; messages
more than 5 ms late are counted and reported. With ``clock`` (default) ``/clock`` carries the
log time being played (as ``ros2 bag play --clock``) and the recording's own ``/clock`` is not
replayed. A topic that another node already publishes is warned about once.

Control at runtime is through ROS parameters (``paused``, ``rate``, ``seek_s``, ``loop``,
``progress``; ``ros2 param set /player rate 2.0``), checked in an on-set callback: a bad value
is refused with the reason. ``ros2 bag play``'s services (``rosbag2_interfaces``) are not on
PyPI; the parameter services every node has are the standard interface available here.
"""

from __future__ import annotations

import gc
import importlib
import signal
import sys
import threading
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from types import TracebackType
from typing import Any, Final

import rclpy
from builtin_interfaces.msg import Time
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock
from rclpy.clock_type import ClockType
from rclpy.context import Context
from rclpy.parameter import Parameter
from rclpy.serialization import deserialize_message
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future
from rclpy.utilities import try_shutdown
from rosgraph_msgs.msg import Clock as ClockMsg

from puma_bag import BagReader
from puma_bag.replay import (
    CLOCK_TOPIC,
    Playback,
    ReplayError,
    ReplayOptions,
    ReplayStats,
    check_rate,
    plan_replay,
)
from puma_msgs_py import topics
from puma_runtime.node import NamedParameterNode, declare, make_executor, publisher, steady_ns

NAME: Final = "player"
TICK_S: Final = 0.001
"""Wall s between the scheduler's polls (1 ms: a message is at most ~1 ms late from this)."""
STATUS_S: Final = 0.25
"""Wall s between progress updates on a terminal (elsewhere: every 4th, 1 s)."""
_NS_PER_S: Final = 1_000_000_000


@dataclass(frozen=True)
class _Parameter:
    default: Any
    description: str
    read_only: bool = True
    low: float | None = None  #: the range of a number (its descriptor's)
    high: float | None = None


PARAMETERS: Final = {
    "path": _Parameter("", "the recording to play (.mcap file or bag directory)"),
    "rate": _Parameter(1.0, "playback speed, > 0 (1.0 = as recorded; runtime)", False,
                       low=1e-6, high=1e6),
    "loop": _Parameter(False, "start again at the window's start after its end (runtime)", False),
    "topics": _Parameter(
        Parameter.Type.STRING_ARRAY, "topic names or regexes to replay (unset: all)"
    ),
    "exclude": _Parameter(Parameter.Type.STRING_ARRAY, "topic names or regexes not to replay"),
    "start_offset": _Parameter(
        0.0, "s of log time after the first message to start at (>= 0)", low=0.0
    ),
    "duration": _Parameter(0.0, "s of log time to play (> 0); 0 = to the end", low=0.0),
    "delay": _Parameter(0.0, "wall s before the first message is published (>= 0)", low=0.0),
    "start_paused": _Parameter(False, "start paused (then set paused false)"),
    "paused": _Parameter(False, "pause (true) / resume (false) (runtime)", False),
    "seek_s": _Parameter(
        0.0, "setting it jumps to this many s after the recording's first message (runtime; "
        "its start-up value is ignored)", False, low=0.0,
    ),
    "remap": _Parameter(Parameter.Type.STRING_ARRAY, "old:=new topic remappings"),
    "clock": _Parameter(True, "publish /clock from the log time (and drop the recorded /clock)"),
    "clock_hz": _Parameter(100.0, "/clock messages per wall s (> 0)", low=1e-3, high=1e4),
    "progress": _Parameter(True, "print a progress line on stderr (runtime)", False),
}


def _message_class(type_name: str) -> Any:
    """The message class of ``pkg/msg/Type``; ValueError naming the type if not importable."""
    package, _, name = type_name.rpartition("/")
    try:
        return getattr(importlib.import_module(package.replace("/", ".")), name)
    except (ImportError, AttributeError, ValueError):
        raise ValueError(f"message type {type_name!r} is not installed") from None


def options_of(values: dict[str, Any]) -> ReplayOptions:
    """:class:`ReplayOptions` from parameter values; ReplayError naming a bad one."""
    return ReplayOptions.with_remap_text(
        values["remap"] or (),
        rate=values["rate"],
        loop=bool(values["loop"]),
        topics=tuple(values["topics"] or ()),
        exclude=tuple(values["exclude"] or ()),
        start_offset=values["start_offset"],
        duration=values["duration"] or None,
        delay=values["delay"],
        start_paused=bool(values["start_paused"] or values["paused"]),
        clock=bool(values["clock"]),
        clock_hz=values["clock_hz"],
    )


class PlayerNode(NamedParameterNode):
    """Replays ``path`` (or the given open ``reader``); see the module docstring.

    Raises ``ValueError`` (a :class:`ReplayError`, a ``NotMcapError``) for a bad parameter or
    a file that is not MCAP, and ``OSError`` for a file that cannot be opened.
    """

    def __init__(
        self, node_name: str = NAME, *, reader: BagReader | None = None, **kwargs: Any
    ) -> None:
        super().__init__(node_name, **kwargs)
        values = {
            name: declare(self, name, p.default, p.description, read_only=p.read_only,
                          low=p.low, high=p.high)
            for name, p in PARAMETERS.items()
        }
        options = options_of(values)
        if reader is None and not values["path"]:
            raise ReplayError(
                "player parameter path is empty; give the .mcap file or bag directory to play")
        self._own_reader = reader is None
        self.reader = reader if reader is not None else BagReader(values["path"])
        log = self.get_logger()
        if self.reader.truncated:
            log.warning(f"{self.reader.status} Replaying what is readable.")
        else:
            log.info(self.reader.status)
        try:
            plan = plan_replay(
                self.reader.topics, self.reader.start_time_ns, self.reader.end_time_ns, options
            )
            classes: dict[str, Any] = {}
            for topic in plan.topics:
                try:
                    classes[topic.name] = _message_class(topic.type)
                except ValueError as error:
                    plan = plan.without([topic.name], str(error))
        except ReplayError:
            if self._own_reader:
                self.reader.close()
            raise
        for note in plan.notes:
            log.warning(note)
        if plan.clock_dropped:
            log.info("the recording's /clock is not replayed: /clock is published from the "
                     "log time (clock false replays the recorded one)")
        self._topic_publishers = {
            t.name: self.create_publisher(classes[t.name], t.output, t.qos.to_rclpy())
            for t in plan.topics
        }
        self._classes = classes
        self._types = {t.name: t.type for t in plan.topics}
        self._refused_topics: set[str] = set()  #: topics with a message that did not decode
        self._outputs = [t.output for t in plan.topics]
        self._clock_pub = publisher(self, topics.CLOCK) if options.clock else None
        if self._clock_pub is not None:
            self._outputs.append(CLOCK_TOPIC)
        #: Output topics found to have another node publishing too (warned about once each).
        self.clashing_topics: set[str] = set()
        self._progress = bool(values["progress"])
        self._tty = sys.stderr.isatty()
        self._status_ticks = 0
        names = plan.names
        end_ns = plan.end_ns
        reader_ = self.reader
        self.playback = Playback(
            lambda start: reader_.messages(names, start_ns=start, end_ns=end_ns),
            plan, options, steady_ns,
        )
        if self.playback.paused and not values["paused"]:
            self.set_parameters([Parameter("paused", value=True)])  # start_paused: show it
        #: Done (result: the :class:`ReplayStats`) once the window has been played to its end.
        self.done = Future()
        self.add_on_set_parameters_callback(self._check_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(TICK_S, self._on_tick, clock=steady)
        if self._clock_pub is not None:
            self.create_timer(1.0 / options.clock_hz, self._on_clock_timer, clock=steady)
        self.create_timer(STATUS_S, self._on_status, clock=steady)
        self._check_clashes()
        window = (plan.end_ns - plan.start_ns) / _NS_PER_S
        log.info(
            f"replaying {len(plan.topics)} topics, {window:.3f} s of log time from "
            f"{(plan.start_ns - plan.bag_start_ns) / _NS_PER_S:.3f} s, at rate {options.rate:g}"
            + (", paused" if self.playback.paused else "")
        )

    def matched_subscriptions(self) -> dict[str, int]:
        """Subscriptions matched by each published topic's writer (``get_subscription_count``).

        Wait for these (not the graph's ``count_subscribers``, which discovery reports before
        the writer has matched) before resuming a ``start_paused`` replay into a new subscriber.
        """
        counts = {
            topic.output: self._topic_publishers[topic.name].get_subscription_count()
            for topic in self.playback.plan.topics
        }
        if self._clock_pub is not None:
            counts[CLOCK_TOPIC] = self._clock_pub.get_subscription_count()
        return counts

    # -- parameters ---------------------------------------------------------------------
    def _check_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        """Refuse a bad rate or seek position with the reason (nothing changes then)."""
        for p in parameters:
            try:
                if p.name == "rate":
                    check_rate(p.value)
                elif p.name == "seek_s":
                    self.playback.check_seek(p.value)
            except ReplayError as error:
                return SetParametersResult(successful=False, reason=str(error))
        return SetParametersResult(successful=True)

    def _apply_parameters(self, parameters: list[Parameter]) -> None:
        """Act on accepted runtime parameters: rate, paused, seek_s, loop, progress."""
        playback = self.playback
        for p in parameters:
            if p.name == "rate":
                playback.set_rate(p.value)
            elif p.name == "paused":
                if p.value:
                    playback.pause()
                else:
                    playback.resume()
            elif p.name == "seek_s":
                playback.seek(p.value)
            elif p.name == "loop":
                playback.loop = bool(p.value)
            elif p.name == "progress":
                self._progress = bool(p.value)

    # -- timers -------------------------------------------------------------------------
    def _emit(self, topic: str, data: bytes) -> bool:
        """Publish ``data`` on ``topic``'s output if it decodes as the topic's type (False, and
        a warning the first time on each topic, if it does not: garbage is not republished)."""
        try:
            deserialize_message(data, self._classes[topic])
        except Exception as error:  # rclpy raises RMWError (and others) on bad CDR
            if topic not in self._refused_topics:
                self._refused_topics.add(topic)
                self.get_logger().warning(
                    f"{topic}: a recorded message does not decode as {self._types[topic]} "
                    f"({type(error).__name__}); such messages are not published (the summary "
                    "counts them)"
                )
            return False
        self._topic_publishers[topic].publish(data)
        return True

    def _on_tick(self) -> None:
        if not self.playback.finished and self.playback.poll(self._emit):
            self._finish()

    def _on_clock_timer(self) -> None:
        if not self.playback.finished:  # the end's /clock was the last (see _finish)
            self._publish_clock()

    def _publish_clock(self) -> None:
        if self._clock_pub is None:
            return
        ns = self.playback.position_ns()
        msg = ClockMsg()
        msg.clock = Time(sec=ns // _NS_PER_S, nanosec=ns % _NS_PER_S)
        self._clock_pub.publish(msg)

    def _on_status(self) -> None:
        self._status_ticks += 1
        every_second = self._status_ticks % round(1.0 / STATUS_S) == 0
        if every_second and not self.playback.finished:
            self._check_clashes()
        if self._progress and not self.playback.finished and (self._tty or every_second):
            self._show(self.playback.progress())

    def _show(self, line: str) -> None:
        if self._tty:
            sys.stderr.write(f"\r{line}\x1b[K")
        else:
            sys.stderr.write(f"{line}\n")
        sys.stderr.flush()

    def _check_clashes(self) -> None:
        """Warn once per topic that another node publishes too (replay mixes with live data)."""
        me = (self.get_name(), self.get_namespace())
        for output in self._outputs:
            if output in self.clashing_topics:
                continue
            others = [
                info for info in self.get_publishers_info_by_topic(output)
                if (info.node_name, info.node_namespace) != me
            ]
            if others:
                self.clashing_topics.add(output)
                who = ", ".join(sorted({info.node_name for info in others}))
                self.get_logger().warning(
                    f"{output} already has {len(others)} other publisher(s) in the graph "
                    f"({who}): the replay mixes with them; remap it (remap "
                    f"'{output}:=/replay{output}') or stop them"
                )

    def _finish(self) -> None:
        """The end of the window: the last /clock (its end), the summary, ``done``."""
        self._publish_clock()
        if self._progress:
            self._show(self.playback.progress())
            if self._tty:
                sys.stderr.write("\n")
        self.get_logger().info(self.playback.summary())
        if not self.done.done():  # a seek after the end plays again, and ends again
            self.done.set_result(self.playback.stats)

    def destroy_node(self) -> None:
        """Close the recording (if this node opened it), then the node."""
        if self._own_reader:
            self.reader.close()
        super().destroy_node()


def spin_until_done(executor: Any, player: PlayerNode, stop: Callable[[], bool]) -> bool:
    """Spin until the playback ends (True) or ``stop()`` (False); waits of 0.1 s at most."""
    while not player.done.done():
        if stop():
            return False
        executor.spin_until_future_complete(player.done, timeout_sec=0.1)
    return True


class _StopOnSignal:
    """SIGINT / SIGTERM set a flag (read between bounded waits) instead of raising."""

    def __init__(self) -> None:
        self.received = False
        self._previous: list[tuple[int, Any]] = []

    def __enter__(self) -> _StopOnSignal:
        if threading.current_thread() is threading.main_thread():
            for signum in (signal.SIGINT, signal.SIGTERM):
                self._previous.append((signum, signal.signal(signum, self._handle)))
        return self

    def _handle(self, signum: int, frame: Any) -> None:
        self.received = True

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        for signum, handler in self._previous:
            signal.signal(signum, handler)


@dataclass(frozen=True)
class ReplayResult:
    """How an in-process replay ended."""

    finished: bool  #: played to the end (False: interrupted by SIGINT / SIGTERM)
    summary: str  #: :meth:`Playback.summary`
    stats: ReplayStats


def replay(
    parameters: dict[str, Any],
    *,
    reader: BagReader | None = None,
    args: Sequence[str] | None = None,
) -> ReplayResult:
    """Run a :class:`PlayerNode` in this process (own rclpy context) until the end or a signal.

    ``parameters``: name → value overrides; ``args``: ROS command-line arguments
    (``--ros-args …``). Raises what :class:`PlayerNode` raises for bad parameters.
    """
    with _StopOnSignal() as stop:  # from the start: a Ctrl-C during start-up stops too
        context = Context()
        rclpy.init(args=list(args or []), context=context,
                   signal_handler_options=SignalHandlerOptions.NO)
        try:
            overrides = [Parameter(name, value=value) for name, value in parameters.items()]
            player = PlayerNode(reader=reader, context=context, parameter_overrides=overrides)
            executor = make_executor(context)
            executor.add_node(player)
            # Start-up objects out of the collector's way: full collections (the reader makes
            # many small tuples) would otherwise stall the playback at high rates.
            gc.collect()
            gc.freeze()
            try:
                finished = spin_until_done(executor, player, lambda: stop.received)
                return ReplayResult(finished, player.playback.summary(), player.playback.stats)
            finally:
                gc.unfreeze()
                executor.remove_node(player)
                player.destroy_node()
                executor.shutdown()
        finally:
            try_shutdown(context=context)


def main() -> int:
    """Console script ``puma_player``: play ``-p path:=BAG`` (an .mcap file or a bag
    directory); Ctrl-C / SIGTERM exit 0."""
    try:
        replay({}, args=sys.argv)
    except (ValueError, OSError) as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    return 0


__all__ = [
    "NAME",
    "PARAMETERS",
    "PlayerNode",
    "ReplayResult",
    "main",
    "options_of",
    "replay",
    "spin_until_done",
]
