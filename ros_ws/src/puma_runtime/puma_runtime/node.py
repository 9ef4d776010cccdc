"""What every node process of the graph shares: its ``main()`` and its endpoint factories.

Imports rclpy (unlike the rest of the contract), so it is only imported by nodes.

* :func:`run_node` is the body of every node's console-script ``main()`` (Jazzy style:
  explicit ``rclpy.init()`` / ``try_shutdown()``; Ctrl-C and SIGTERM exit 0).
* :func:`publisher` / :func:`subscription` build endpoints from the contract's
  :class:`~puma_msgs_py.topics.TopicSpec`, so no node hard-codes a type or a QoS profile.
"""

from __future__ import annotations

import dataclasses
import gc
import math
import signal
import sys
import time
from collections.abc import Callable, Sequence
from typing import Any

import rclpy
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.clock import Clock
from rclpy.clock_type import ClockType
from rclpy.exceptions import (
    InvalidParameterTypeException,
    InvalidParameterValueException,
    ParameterNotDeclaredException,
)
from rclpy.executors import ExternalShutdownException
from rclpy.experimental.events_executor import EventsExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future
from rclpy.utilities import ok, try_shutdown

from puma_msgs_py.codecs.diagnostics import diagnostics_to_msg
from puma_msgs_py.faults import Fault, fault_status
from puma_msgs_py.topics import (
    endpoint_name,
    expected_publisher_roles,
    expected_subscriber_roles,
    topic_spec,
)
from puma_runtime.callback_times import CallbackTimes
from puma_runtime.gc_pauses import process_pauses, untimed_collect
from puma_runtime.realtime import check_priority, realtime_priority


class UndeclaredParameterError(ParameterNotDeclaredException):
    """A parameter the node does not declare, named with those it does of the same group."""

    def __init__(self, node: Node, names: Sequence[str]) -> None:
        group = {name.rpartition(".")[0] for name in names} - {""}
        near = sorted(
            declared for declared in node._parameters
            if declared.rpartition(".")[0] in group
        )
        hint = f" (it declares {', '.join(near)})" if near else ""
        Exception.__init__(
            self,
            f"parameter {', '.join(names)} is not declared by "
            f"{node.get_fully_qualified_name()}{hint}",
        )


class NamedParameterNode(Node):
    """A node that names the undeclared parameters it refuses (``ros2 param set`` shows it).

    rclpy Jazzy's ``Node._check_undeclared_parameters`` tests its generator of undeclared names
    with ``any()``, which consumes it, and then lists what is left: the parameter service
    answers "Invalid access to undeclared parameter(s): []". This check runs first and raises
    the same exception type with the names.
    """

    def _check_undeclared_parameters(self, parameter_list: list[Parameter]) -> None:
        unknown = [
            p.name for p in parameter_list
            if isinstance(p, Parameter) and p.name not in self._parameters
        ]
        if unknown and not self._allow_undeclared_parameters:
            raise UndeclaredParameterError(self, unknown)
        super()._check_undeclared_parameters(parameter_list)


class TimedNode(NamedParameterNode):
    """A node whose every callback (subscriptions by topic, timers and parameter callbacks by
    the callback's name) is timed in :attr:`callback_times`; with its process's garbage
    collections (:attr:`gc_pauses`, :func:`~puma_runtime.gc_pauses.process_pauses`) they
    make its diagnostics' timing figures (:meth:`timing_values`)."""

    def __init__(self, node_name: str, **kwargs: Any) -> None:
        self.callback_times = CallbackTimes()
        self.gc_pauses = process_pauses()
        #: set by the node when its work is done: :func:`run_node` then ends its process
        #: cleanly, exit 0 (the plant's ``exit_when_finished``)
        self.exit_requested = False
        super().__init__(node_name, **kwargs)

    def timing_values(self) -> dict[str, str]:
        """The diagnostic key-values of :attr:`callback_times` and :attr:`gc_pauses`."""
        return {**self.callback_times.as_values(), **self.gc_pauses.as_values()}

    def create_subscription(
        self, msg_type: Any, topic: str, callback: Callable[..., Any], *args: Any, **kwargs: Any
    ) -> Any:
        timed = self.callback_times.timed(topic, callback)
        return super().create_subscription(msg_type, topic, timed, *args, **kwargs)

    def create_timer(
        self, timer_period_sec: float, callback: Callable[..., Any], *args: Any, **kwargs: Any
    ) -> Any:
        timed = self.callback_times.timed(_callback_name(callback), callback)
        return super().create_timer(timer_period_sec, timed, *args, **kwargs)

    def add_on_set_parameters_callback(self, callback: Callable[..., Any]) -> None:
        super().add_on_set_parameters_callback(
            self.callback_times.timed(_callback_name(callback), callback)
        )


def _callback_name(callback: Callable[..., Any]) -> str:
    return getattr(callback, "__name__", type(callback).__name__).lstrip("_")


def publisher(node: Node, topic: str) -> Any:
    """A publisher on ``topic`` with the contract's type and QoS, in the node's namespace
    (:func:`~puma_msgs_py.topics.endpoint_name`)."""
    spec = topic_spec(topic)
    return node.create_publisher(spec.msg_class(), endpoint_name(topic), spec.qos.to_rclpy())


def subscription(
    node: Node,
    topic: str,
    callback: Callable[[Any], None],
    *,
    raw: bool = False,
    min_depth: int = 1,
) -> Any:
    """A subscription to ``topic`` with the contract's type and QoS (``raw``: CDR bytes), in
    the node's namespace (:func:`~puma_msgs_py.topics.endpoint_name`).

    ``min_depth``: keep at least this many samples queued (a reader's depth need not match
    the writer's; a deep queue rides out a busy callback thread without losing messages).
    """
    spec = topic_spec(topic)
    qos = dataclasses.replace(spec.qos, depth=max(spec.qos.depth, min_depth))
    return node.create_subscription(
        spec.msg_class(), endpoint_name(topic), callback, qos.to_rclpy(), raw=raw
    )


def declare(
    node: Node,
    name: str,
    default: Any,
    description: str,
    *,
    read_only: bool = False,
    low: float | None = None,
    high: float | None = None,
) -> Any:
    """Declare parameter ``name`` with a description (units stated) and return its value.

    ``low``/``high``: the range of a number (``ros2 param describe`` shows it, and rclpy
    refuses a value outside it when set): ``FloatingPointRange`` for a float default,
    ``IntegerRange`` for an int, both ends included (a missing end: the type's limit).
    A value of another type than ``default``'s (``-p joint:=one``), or outside the range, is a
    ``ValueError`` naming the parameter, the value and what it must be (the node then refuses
    to start)."""
    descriptor = ParameterDescriptor(description=description, read_only=read_only)
    if low is not None or high is not None:
        _set_range(descriptor, default, low, high)
    try:
        return node.declare_parameter(name, default, descriptor).value
    except InvalidParameterTypeException:
        kind = type(default).__name__
        raise ValueError(
            f"parameter {name}: {_given(node, name)!r} is not of type {kind}, as its default "
            f"{default!r}"
        ) from None
    except InvalidParameterValueException:
        raise ValueError(
            f"parameter {name}: {_given(node, name)!r} is outside its range "
            f"{_bound(low, '-inf')}..{_bound(high, 'inf')}"
        ) from None


def _given(node: Node, name: str) -> Any:
    """What the override of parameter ``name`` gave (None: none)."""
    given = node._parameter_overrides.get(name)
    return given.value if given is not None else None


def _bound(value: float | None, missing: str) -> str:
    return missing if value is None else f"{value:g}"


def _set_range(
    descriptor: ParameterDescriptor, default: Any, low: float | None, high: float | None
) -> None:
    if isinstance(default, bool) or not isinstance(default, int | float):
        raise TypeError(f"a range needs a number as default, not {default!r}")
    if isinstance(default, int):
        descriptor.integer_range = [IntegerRange(
            from_value=int(-(2**63) if low is None else low),
            to_value=int(2**63 - 1 if high is None else high), step=1,
        )]
    else:
        descriptor.floating_point_range = [FloatingPointRange(
            from_value=-math.inf if low is None else float(low),
            to_value=math.inf if high is None else float(high), step=0.0,
        )]


class Matched:
    """Whether publishers have matched every subscriber the run's roles expect on their topics,
    and subscriptions every publisher: both sides of discovery (a best-effort reader drops
    what a writer sends before the reader's own side has matched it).

    ``graph``: the node (its ``get_subscriptions_info_by_topic`` /
    ``get_publishers_info_by_topic`` name who is on a topic); ``pairs``: (publisher, topic) of
    the node; ``readers``: (subscription, topic). An endpoint has matched when every role the
    run expects on the other side is on the topic under its own node name, and the endpoint
    has matched every endpoint seen there: a node of another name (``ros2 topic echo``, a
    user's node) never stands in for a missing role. Latched: once all have matched it stays
    true (a node waits on it to take part in a run; after that it costs nothing, even at
    200 Hz).
    """

    def __init__(
        self,
        graph: Any,
        pairs: Sequence[tuple[Any, str]],
        roles: Sequence[str],
        readers: Sequence[tuple[Any, str]] = (),
    ) -> None:
        self._graph = graph
        self._expected = [
            (pub, topic, expected_subscriber_roles(topic, roles)) for pub, topic in pairs
        ]
        self._heard = [
            (sub, topic, expected_publisher_roles(topic, roles)) for sub, topic in readers
        ]
        self._done = False

    def __call__(self) -> bool:
        return self._done or not self.waiting()

    def waiting(self) -> str:
        """What has not matched yet, e.g. ``"waiting for discovery: /joint_states 1 of 2
        subscribers (no recorder), /plant/motor_volts 0 of 1 publishers (no board)"``; ``""``
        once all have."""
        if self._done:
            return ""
        clauses = [
            clause
            for endpoint, topic, roles in self._expected
            if (clause := self._missing(
                topic, roles, self._graph.get_subscriptions_info_by_topic(self._resolved(topic)),
                endpoint.get_subscription_count(), "subscribers",
            ))
        ] + [
            clause
            for endpoint, topic, roles in self._heard
            if (clause := self._missing(
                topic, roles, self._graph.get_publishers_info_by_topic(self._resolved(topic)),
                endpoint.get_publisher_count(), "publishers",
            ))
        ]
        self._done = not clauses
        return f"waiting for discovery: {', '.join(clauses)}" if clauses else ""

    def _resolved(self, topic: str) -> str:
        return str(self._graph.resolve_topic_name(endpoint_name(topic)))

    @staticmethod
    def _missing(
        topic: str, roles: tuple[str, ...], infos: Sequence[Any], matched: int, side: str
    ) -> str:
        """``""`` if every role is on the topic and every endpoint there has matched; else
        the clause saying which roles are there, or how many endpoints have matched."""
        present = {info.node_name for info in infos}
        missing = [role for role in roles if role not in present]
        if missing:
            return (
                f"{topic} {len(roles) - len(missing)} of {len(roles)} {side} "
                f"(no {' or '.join(missing)})"
            )
        if matched < len(infos):
            return f"{topic} {matched} of {len(infos)} {side} matched"
        return ""


def once_when(
    node: Node, ready: Callable[[], bool], action: Callable[[], None], period_s: float
) -> None:
    """Check ``ready`` every ``period_s`` of steady time and run ``action`` once, the first time
    it holds; then the check stops.

    Destroying a timer from its own callback is not enough for "once": the EventsExecutor may
    already have queued the timer's next expiry, which then still runs; a flag makes that run
    do nothing.
    """
    done = False

    def check() -> None:
        nonlocal done
        if done or not ready():
            return
        done = True
        node.destroy_timer(timer)
        action()

    check.__name__ = f"once {_callback_name(action)}"
    timer = node.create_timer(period_s, check, clock=Clock(clock_type=ClockType.STEADY_TIME))


class Throttle:
    """Lets a log line through at most once per ``period_s`` (wall) per key.

    Decide *before* calling the rclpy logger: its ``throttle_duration_sec`` is checked only
    after it has looked up the caller with ``inspect``, which is slow enough inside a 5 ms
    loop to cause the very overruns being logged.
    """

    def __init__(self, period_s: float = 1.0) -> None:
        self._period_ns = round(period_s * 1e9)
        self._last: dict[str, int] = {}

    def ready(self, key: str) -> bool:
        """True if ``key`` has not been let through in the last period (and marks it now)."""
        now = time.monotonic_ns()
        last = self._last.get(key)
        if last is not None and now - last < self._period_ns:
            return False
        self._last[key] = now
        return True


def publish_faults(
    node: Node,
    diagnostics: Any,
    faults: Sequence[Fault],
    hardware_id: str = "",
    *,
    stamp_ns: int | None = None,
) -> None:
    """Publish each fault at once on ``/diagnostics`` (``diagnostics``: its publisher) under
    ``node``'s name, and log it; a fault is rare by construction (one per episode).

    ``stamp_ns``: the array's header stamp (default: the node's clock now).
    """
    name = node.get_name()
    statuses = [fault_status(dataclasses.replace(f, node=name), hardware_id) for f in faults]
    for fault in faults:
        node.get_logger().error(f"{fault.kind}: {fault.detail}")
    if stamp_ns is None:
        stamp_ns = node.get_clock().now().nanoseconds
    diagnostics.publish(diagnostics_to_msg(stamp_ns, statuses))


def prioritise(node: Node, parameter: str, priority: Any, *, every_thread: bool) -> None:
    """Apply the node's ``parameter`` (checked by :func:`check_priority`; 0 = off) with
    :func:`realtime_priority`, logging the outcome; a refusal by the host is a warning and
    changes nothing else."""
    if check_priority(parameter, priority) == 0:
        return
    refused = realtime_priority(priority, every_thread=every_thread)
    if refused:
        node.get_logger().warning(refused)
    else:
        which = "every thread" if every_thread else "executor thread"
        node.get_logger().info(f"{which} under SCHED_FIFO, priority {priority}")


HARDWARE_PRIORITY = 60
"""The plant's and board's SCHED_FIFO priority in wall time: above the DSPs' 50 (ros2_control's
default), so that the emulated arm and card, like real ones, never wait for a controller."""

CONTROLLER_PRIORITY = 50
"""The DSPs' SCHED_FIFO priority in wall time: ros2_control's controller manager's default."""


def prioritise_wall_time(node: Node, lockstep: bool, default: int) -> None:
    """Declare a loop node's ``thread_priority`` (``default``: :data:`HARDWARE_PRIORITY` or
    :data:`CONTROLLER_PRIORITY`) and, in wall time, put every thread of its process under
    SCHED_FIFO at it (:func:`prioritise`): its samples come and go through its DDS threads as
    well as its executor's. Checked in either mode. Call it at the end of the constructor."""
    priority = check_priority("thread_priority", declare(
        node, "thread_priority", default,
        "SCHED_FIFO priority of every thread in wall time (1..99; 0 = off)", read_only=True,
        low=0, high=99,
    ))
    if not lockstep:
        prioritise(node, "thread_priority", priority, every_thread=True)


def prioritise_lockstep(node: Node, lockstep: bool) -> None:
    """Declare a loop node's (plant, board, DSP) ``lockstep_priority`` and, in a lockstep
    run, put every thread of its process under SCHED_FIFO at it (:func:`prioritise`).

    Opt-in (default 0): a lockstep loop runs as fast as it can, so at a real-time priority
    it takes the cores from everything else on the host, the recorder included. Call it at
    the end of the node's constructor, when its DDS threads are running (the executor's,
    started later, inherit the policy)."""
    priority = check_priority("lockstep_priority", declare(
        node, "lockstep_priority", 0,
        "SCHED_FIFO priority of every thread in a lockstep run (1..99; 0 = off)", read_only=True,
        low=0, high=99,
    ))
    if lockstep:
        prioritise(node, "lockstep_priority", priority, every_thread=True)


def steady_ns() -> int:
    """Monotonic wall time (ns), for timeouts and loop statistics, never for recorded data."""
    return time.monotonic_ns()


def make_executor(context: Any = None) -> Any:
    """The executor of the graph's nodes: rclpy's EventsExecutor (less overhead per callback
    than the default SingleThreadedExecutor).

    ``context``: the rclpy context to run in (default: the global one).
    """
    return EventsExecutor(context=context)


def freeze_startup_objects() -> None:
    """Move every object built so far out of the garbage collector's way (``gc.freeze``):
    the collections during the run scan only what the run allocates, so they pause less."""
    untimed_collect()
    gc.freeze()


def spin_for(executor: Any, seconds: float) -> None:
    """Run ``executor``'s callbacks for ``seconds`` (wall), all in one call into rclpy.

    The EventsExecutor's ``spin_once`` comes back to Python after every callback (Jazzy's
    ``spin`` takes no timeout); waiting on a future that never completes keeps it in C++
    until the timeout, so the loop's nodes spend less CPU per lockstep step.
    """
    executor.spin_until_future_complete(Future(), timeout_sec=seconds)


class StopRequest:
    """SIGINT and SIGTERM as a request to stop, while in its ``with`` block: the handler sets
    :attr:`requested` and returns, so no exception lands in the middle of a callback or a wait
    (rclpy's own handler would shut the context down under running callbacks, whose
    publishers then raise). The previous handlers come back at the block's end."""

    def __init__(self) -> None:
        self.requested = False
        self._previous: list[tuple[int, Any]] = []

    def __enter__(self) -> StopRequest:
        for signum in (signal.SIGINT, signal.SIGTERM):
            self._previous.append((signum, signal.signal(signum, self._handle)))
        return self

    def _handle(self, signum: int, frame: Any) -> None:
        self.requested = True

    def __exit__(self, *exc: object) -> None:
        for signum, handler in self._previous:
            signal.signal(signum, handler)


def run_node(factory: Callable[[], Node], args: Sequence[str] | None = None) -> int:
    """Init rclpy, build the node with ``factory``, spin until Ctrl-C / SIGTERM / shutdown.

    A signal is a :class:`StopRequest`: the spin ends after the callback in hand (within
    0.1 s), then the node, the executor and the context are shut down in that order, so the
    log holds no traceback. A node that sets ``exit_requested`` (:class:`TimedNode`) ends the
    same way. Returns the process exit code: 0 on a clean stop, 2 when the node
    refuses its parameters (a ``ValueError`` from its constructor, printed as one line).
    """
    with StopRequest() as stop:
        rclpy.init(args=list(args) if args is not None else sys.argv,
                   signal_handler_options=SignalHandlerOptions.NO)
        try:
            node = factory()
        except ValueError as error:  # a bad parameter: the node refuses to start
            print(f"error: {error}", file=sys.stderr)
            try_shutdown()
            return 2
        executor = make_executor()
        executor.add_node(node)
        freeze_startup_objects()
        try:
            while ok() and not stop.requested and not getattr(node, "exit_requested", False):
                spin_for(executor, 0.1)
        except ExternalShutdownException:
            pass
        finally:
            executor.remove_node(node)
            node.destroy_node()
            executor.shutdown()
            try_shutdown()
    return 0


__all__ = [
    "CONTROLLER_PRIORITY",
    "HARDWARE_PRIORITY",
    "Matched",
    "NamedParameterNode",
    "StopRequest",
    "Throttle",
    "TimedNode",
    "UndeclaredParameterError",
    "declare",
    "freeze_startup_objects",
    "make_executor",
    "once_when",
    "prioritise",
    "prioritise_lockstep",
    "prioritise_wall_time",
    "publisher",
    "run_node",
    "spin_for",
    "steady_ns",
    "subscription",
]
