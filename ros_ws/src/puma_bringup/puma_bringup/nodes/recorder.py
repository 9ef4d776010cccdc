"""The recorder node: every topic of the graph into one MCAP file in rosbag2's layout.

Raw subscriptions hand over the CDR bytes as they came off the wire; each channel's
``offered_qos_profiles`` is the contract's profile of the topic. Log time (= publish time) is
the receive time on the node's clock; in ``lockstep``, a message of a
:data:`~puma_msgs_py.topics.STEP_TOPICS` topic is logged at the step it carries, any other at
the latest recorded ``/clock``, and a repeated step (a reply lost on the best-effort buses) is
written once (:attr:`RecorderNode.repeats`).

Beside what it records, it writes the channels it derives (:mod:`puma_bringup.derived`): from
each recorded ``/joint_states`` message, ``/tf_static`` (once), ``/tf`` and ``/hand_path``
when due, at the state's log time; the planned hand path from each recorded
``/upper/setpoints`` table. The URDF is the one the plant publishes
(:func:`~puma_description.urdf.puma560_urdf`), as robot_state_publisher takes it in its
``robot_description`` parameter. ``derived`` false leaves them out.

The file is written by a child process (:class:`~puma_bag.BackgroundBagWriter`): the callbacks
only queue. A failed child is reported at ERROR and the node goes on without recording. The
node reports ``ready`` on ``/diagnostics`` once every loop topic has matched, on its own side,
the publishers the run's ``roles`` expect; the upper level waits for it before releasing the
brakes, so the recording holds the run from its first step. Ctrl-C / SIGTERM drains first
(until ``drain_quiet_s`` without a message, at most ``drain_max_s``), then closes the file.
"""

from __future__ import annotations

import functools
import signal
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import rclpy
from rclpy.clock import Clock
from rclpy.clock_type import ClockType
from rclpy.signals import SignalHandlerOptions
from rclpy.utilities import try_shutdown

from puma_bag import BackgroundBagWriter, BagError, WriterProcessError, check_output
from puma_bringup.derived import HAND_PATH_HZ, TF_HZ, DerivedChannels, channels
from puma_description.urdf import puma560_urdf
from puma_msgs_py import topics
from puma_msgs_py.codecs.diagnostics import ERROR, OK, Status, diagnostics_to_msg
from puma_msgs_py.codecs.wire import stamp_from_cdr
from puma_msgs_py.errors import ContractError
from puma_msgs_py.qos import offered_qos_profiles_yaml
from puma_runtime.node import (
    Matched,
    Throttle,
    TimedNode,
    declare,
    freeze_startup_objects,
    make_executor,
    prioritise_lockstep,
    publisher,
    spin_for,
    subscription,
)

QUEUE_DEPTH = 1000
"""Samples each subscription queues. A hand-over to the writer process waits while its pipe is
full (the child compressing a chunk), and a host stall holds the node up as well: at a 5×
replay of the loop topics (1 kHz each) either outlasts a depth of 10."""
HAND_OVER_PERIOD_S = 0.5
"""Steady s: the queue goes to the writer process at least this often, also when idle."""


class RecorderNode(TimedNode):
    """Records ``topics`` (default: every topic of the contract) to ``path``."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("recorder", **kwargs)
        path = declare(self, "path", "", "output FILE.mcap, or a bag directory for any other "
                       "path (must not exist)", read_only=True)
        names = declare(self, "topics", list(topics.TOPICS), "topics to record", read_only=True)
        roles = declare(self, "roles", list(topics.GRAPH_ROLES), "roles taking part in the run",
                        read_only=True)
        self._lockstep = bool(declare(
            self, "lockstep", False,
            "log time = stamp of the latest /clock (simulated time); false: the node's clock",
            read_only=True,
        ))
        derive = bool(declare(
            self, "derived", True, "also write /tf, /tf_static and /hand_path, derived from "
            "/joint_states and /upper/setpoints", read_only=True,
        ))
        tf_hz = declare(self, "tf_hz", TF_HZ, "/tf rate (Hz of the joint states' stamps)",
                        read_only=True, low=0.01, high=1000.0)
        hand_path_hz = declare(self, "hand_path_hz", HAND_PATH_HZ,
                               "/hand_path rate (Hz of the joint states' stamps)",
                               read_only=True, low=0.01, high=1000.0)
        # (before the file is opened: a bad value refuses to start and leaves no file)
        prioritise_lockstep(self, self._lockstep)  # puma run gives it one below the loop's
        if not path:
            raise ValueError(
                "recorder parameter path is empty; give the output .mcap file or bag directory")
        self.path = Path(path)
        try:  # refused in one line at start (exit 2), not once the writer process fails
            check_output(self.path)
        except BagError as error:
            raise ValueError(f"recorder parameter path: {error}") from None
        #: what the recorder derives, if it records /joint_states (else None)
        self.derived = (DerivedChannels(puma560_urdf(), tf_hz=tf_hz, hand_path_hz=hand_path_hz)
                        if derive and topics.JOINT_STATES in names else None)
        self._derived_count = 0
        self._bag = BackgroundBagWriter(self.path)
        self._failure = ""  # why the recording stopped, once it has
        self.last_message_ns = time.monotonic_ns()  #: steady time of the latest message
        self._clock_ns = 0  # lockstep: stamp of the latest /clock
        self._previous: dict[str, bytes] = {}  # lockstep: each step topic's latest message
        self.repeats = 0  #: lockstep: repeated step messages not written again
        self._throttle = Throttle()
        #: each topic's name in the file: resolved in this node's namespace (rosbag2's names)
        self._bag_names = {
            name: str(self.resolve_topic_name(topics.endpoint_name(name))) for name in names
        }
        for name in names:
            spec = topics.topic_spec(name)
            self._bag.add_topic(
                self._bag_names[name], spec.type_name, offered_qos_profiles_yaml(spec.qos)
            )
        if self.derived is not None:
            for channel in channels():
                self._bag_names[channel.name] = str(
                    self.resolve_topic_name(topics.endpoint_name(channel.name)))
                self._bag.add_topic(self._bag_names[channel.name], channel.type_name,
                                    channel.qos_yaml, definition=channel.definition)
        if self._lockstep and topics.CLOCK not in names:
            subscription(self, topics.CLOCK, self._on_clock, raw=True, min_depth=QUEUE_DEPTH)
        readers = []
        for name in names:
            callback: Callable[[bytes], None] = functools.partial(self._write, name)
            if self._lockstep and name in topics.STEP_TOPICS:  # /clock among them
                callback = functools.partial(self._write_step, name)
            reader = subscription(self, name, callback, raw=True, min_depth=QUEUE_DEPTH)
            if name in topics.STEP_TOPICS and (self._lockstep or name != topics.CLOCK):
                readers.append((reader, name))  # (no /clock in wall time)
        self._diag_pub = publisher(self, topics.DIAGNOSTICS)
        self._ready = Matched(self, [(self._diag_pub, topics.DIAGNOSTICS)], roles, readers)
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._until_ready = self.create_timer(0.01, self._watch, clock=steady)
        self.create_timer(1.0, self._publish_diagnostics, clock=steady)
        self.create_timer(
            HAND_OVER_PERIOD_S, functools.partial(self._to_writer, self._bag.hand_over),
            clock=steady,
        )

    def _watch(self) -> None:
        """Until ready: report it the moment every loop topic's publisher has matched."""
        if self._ready():
            self._until_ready.cancel()
            self._publish_diagnostics()

    def _publish_diagnostics(self) -> None:
        waiting = self._ready.waiting()  # latched: free once matched
        message = self._failure or waiting or "ready: every loop publisher matched"
        values = {"ready": str(not waiting), "messages": str(self.message_count),
                  "derived": str(self._derived_count),
                  "repeats": str(self.repeats), "writer_pid": str(self._bag.pid),
                  **self.timing_values()}
        level = ERROR if self._failure else OK
        self._diag_pub.publish(diagnostics_to_msg(
            self._now_ns(),  # lockstep: simulated time, as every node's in the recording
            [Status("recorder", level, message, values, hardware_id=str(self.path))],
        ))

    def _to_writer(self, call: Callable[..., None], *args: Any) -> None:
        """``call(*args)`` on the writer (a write, a hand-over) unless the recording has
        stopped; a failure stops it (:meth:`_stop_recording`)."""
        if not self._failure:
            try:
                call(*args)
            except WriterProcessError as error:
                self._stop_recording(error)

    def _stop_recording(self, error: WriterProcessError) -> None:
        """A failed writer process ends the recording, logged and reported at level ERROR,
        instead of raising into the executor that runs the graph (reported once)."""
        if self._failure:
            return
        self._failure = f"recording stopped: {error}"
        self.get_logger().error(self._failure)
        self._publish_diagnostics()

    def _now_ns(self) -> int:
        return self._clock_ns if self._lockstep else self.get_clock().now().nanoseconds

    def _stamp_ns(self, topic: str, data: bytes) -> int | None:
        """The leading stamp of ``data`` (ns); None, logged, if it has none."""
        try:
            return stamp_from_cdr(data)
        except ContractError as error:
            if self._throttle.ready(topic):
                self.get_logger().error(f"{topic} message without a stamp: {error}")
            return None

    def _on_clock(self, data: bytes) -> None:
        stamp = self._stamp_ns(topics.CLOCK, data)
        if stamp is not None:  # otherwise the log time stays where it was
            self._clock_ns = stamp

    def _write_step(self, topic: str, data: bytes) -> None:
        """Lockstep: write a step topic's message at its stamp, unless it repeats the
        topic's last one (a message without a stamp: at the latest /clock). A /clock
        message also sets the log time of everything else."""
        if data == self._previous.get(topic):
            self.repeats += 1
            return
        self._previous[topic] = data
        stamp = self._stamp_ns(topic, data)
        if stamp is None:
            stamp = self._clock_ns
        elif topic == topics.CLOCK:
            self._clock_ns = stamp
        self._write(topic, data, stamp)

    def _write(self, topic: str, data: bytes, log_ns: int | None = None) -> None:
        """Write ``data`` at ``log_ns`` (default: now on the clock in use), then what it
        derives, at the same time."""
        now = self._now_ns() if log_ns is None else log_ns
        self.last_message_ns = time.monotonic_ns()
        self._to_writer(self._bag.write, self._bag_names[topic], data, now, now)
        if self.derived is not None and topic in (topics.JOINT_STATES, topics.SETPOINTS):
            self._derive(topic, data, now)

    def _derive(self, topic: str, data: bytes, log_ns: int) -> None:
        """Feed a recorded state or table to :attr:`derived`; write what it gives at
        ``log_ns``. A message it cannot use is logged (throttled) and derives nothing."""
        assert self.derived is not None
        try:
            if topic == topics.SETPOINTS:
                self.derived.setpoints(data)
                return
            derived = self.derived.joint_state(data)
        except ContractError as error:
            if self._throttle.ready(f"derive {topic}"):
                self.get_logger().error(f"{topic} message derives nothing: {error}")
            return
        for name, cdr in derived:
            self._derived_count += 1
            self._to_writer(self._bag.write, self._bag_names[name], cdr, log_ns, log_ns)

    @property
    def message_count(self) -> int:
        """Messages recorded so far (not counting those derived from them)."""
        return self._bag.message_count - self._derived_count

    @property
    def derived_count(self) -> int:
        """Derived messages written so far (:mod:`puma_bringup.derived`)."""
        return self._derived_count

    def close(self) -> None:
        """Finish the file (summary, statistics, metadata); idempotent."""
        if not self._bag.closed:
            try:
                self._bag.close()
            except WriterProcessError as error:
                self._stop_recording(error)

    def destroy_node(self) -> None:
        """Close the file, then the node."""
        self.close()
        super().destroy_node()


def drain(executor: Any, recorder: RecorderNode, quiet_s: float, max_s: float) -> None:
    """Spin until no message has come for ``quiet_s`` (wall s), for at most ``max_s``."""
    deadline = time.monotonic() + max_s
    while time.monotonic() < deadline:
        if time.monotonic_ns() - recorder.last_message_ns > quiet_s * 1e9:
            return
        spin_for(executor, 0.01)


def main() -> int:
    """Console script ``puma_recorder``: record until Ctrl-C / SIGTERM, drain, close."""
    rclpy.init(args=sys.argv, signal_handler_options=SignalHandlerOptions.NO)
    stop = []
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, lambda *_: stop.append(True))
    try:
        recorder = RecorderNode()
    except ValueError as error:
        print(f"error: {error}", file=sys.stderr)
        try_shutdown()
        return 2
    quiet = declare(recorder, "drain_quiet_s", 0.3, "stop once quiet this long (wall s)",
                    low=0.0, high=60.0)
    longest = declare(recorder, "drain_max_s", 5.0, "drain at most this long (wall s)",
                      low=0.0, high=600.0)
    executor = make_executor()
    executor.add_node(recorder)
    freeze_startup_objects()
    try:
        while not stop:
            spin_for(executor, 0.05)
        drain(executor, recorder, quiet, longest)
    finally:
        executor.remove_node(recorder)
        recorder.destroy_node()
        executor.shutdown()
        try_shutdown()
    return 0


__all__ = ["RecorderNode", "drain", "main"]
