"""Helpers for integration tests that compose the node graph in the test process.

Every wait is bounded (a deadline in wall seconds); the graph runs on the test process's own
DDS domain (tests/conftest.py).
"""

from __future__ import annotations

import functools
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

import rclpy
from rclpy.context import Context
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.signals import SignalHandlerOptions
from rclpy.utilities import try_shutdown

from puma_bringup.graph import NodeSpec
from puma_bringup.launcher import compose
from puma_msgs_py.topics import STEP_TOPICS
from puma_runtime.node import make_executor, subscription


class Probe(Node):
    """Records the messages of some topics, in arrival order, per topic.

    As the lockstep recorder does, a step the plant published again (no reply in time: a
    loss on the best-effort buses, or a host stall) is kept once: a message of a
    :data:`~puma_msgs_py.topics.STEP_TOPICS` topic equal to its predecessor is a repeat.
    """

    def __init__(self, topics: Sequence[str], **kwargs: Any) -> None:
        super().__init__("probe", **kwargs)
        self.messages: dict[str, list[Any]] = {name: [] for name in topics}
        for name in topics:
            subscription(self, name, functools.partial(self._record, name))

    def _record(self, topic: str, msg: Any) -> None:
        kept = self.messages[topic]
        if topic in STEP_TOPICS and kept and kept[-1] == msg:
            return
        kept.append(msg)


@dataclass
class ComposedGraph:
    """A composed graph: its nodes by name, the probe, and the executor to spin."""

    executor: Any
    nodes: dict[str, Any]
    probe: Probe
    context: Context
    removed: set[str] = field(default_factory=set)

    def spin_until(self, condition: Callable[[], bool], timeout_s: float) -> bool:
        """Spin until ``condition()`` holds or ``timeout_s`` wall seconds pass; the result."""
        deadline = time.monotonic() + timeout_s
        while not condition():
            if time.monotonic() > deadline:
                return False
            self.executor.spin_once(timeout_sec=0.02)
        return True

    def remove(self, name: str) -> None:
        """Take node ``name`` off the executor (it stops answering, as if it had died)."""
        self.executor.remove_node(self.nodes[name])
        self.removed.add(name)


@contextmanager
def composed_graph(
    specs: Sequence[NodeSpec], probe_topics: Sequence[str]
) -> Iterator[ComposedGraph]:
    """Build the nodes of ``specs`` and a :class:`Probe` in a fresh context; clean up after."""
    context = Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    executor = make_executor(context)
    nodes: list[Any] = []
    graph: ComposedGraph | None = None
    try:
        nodes.extend(compose(specs, context, executor))
        probe = Probe(probe_topics, context=context)
        nodes.append(probe)
        executor.add_node(probe)
        graph = ComposedGraph(executor, {n.get_name(): n for n in nodes}, probe, context)
        yield graph
    finally:
        removed = graph.removed if graph is not None else set()
        for node in nodes:
            if node.get_name() not in removed:
                executor.remove_node(node)
            node.destroy_node()
        executor.shutdown()
        try_shutdown(context=context)


class NodeSet:
    """Nodes spun by one EventsExecutor in a context of their own (a node tested alone, with
    an ``operator`` node playing its neighbours)."""

    def __init__(self) -> None:
        self.context = Context()
        rclpy.init(context=self.context, signal_handler_options=SignalHandlerOptions.NO)
        self.executor = make_executor(self.context)
        self.nodes: list[Node] = []

    def add(self, factory: Callable[..., Node], *args: Any, **parameters: Any) -> Any:
        """Build ``factory(*args)`` with ``parameters`` as overrides and spin it; a wall-time
        loop node's ``thread_priority`` is 0 unless given, so that the test process keeps its
        ordinary scheduling (and the processes it starts later with it)."""
        parameters.setdefault("thread_priority", 0)
        node = factory(*args, context=self.context, parameter_overrides=[
            Parameter(name, value=value)  # type: ignore[no-untyped-call]
            for name, value in parameters.items()
        ])
        self.nodes.append(node)
        self.executor.add_node(node)
        return node

    def operator(self) -> Node:
        """A plain node named ``operator``."""
        return self.stand_in("operator")

    def stand_in(self, role: str) -> Node:
        """A plain node named ``role``: it stands in for that node of the graph (a node of
        another name never counts towards a role's start gate)."""
        node: Node = self.add(Node, role)
        return node

    def spin(self, seconds: float, until: Callable[[], bool] = lambda: False) -> bool:
        """Spin until ``until()`` holds or ``seconds`` (wall) pass; ``until()`` at the end."""
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline and not until():
            self.executor.spin_once(timeout_sec=0.01)
        return until()

    def link(self, pub: Any, node: Node) -> None:
        """Spin until ``pub`` and ``node``'s subscription to its topic have matched each other
        (best effort drops what comes before the reader's side has matched)."""
        sub = next(s for s in node.subscriptions if s.topic_name == pub.topic_name)
        assert self.spin(5.0, lambda: (
            pub.get_subscription_count() >= 1 and sub.get_publisher_count() >= 1
        )), f"{pub.topic_name} did not match both ways"

    def close(self) -> None:
        """Destroy the nodes, the executor and the context."""
        for node in self.nodes:
            self.executor.remove_node(node)
            node.destroy_node()  # type: ignore[no-untyped-call]
        self.executor.shutdown()
        try_shutdown(context=self.context)


@contextmanager
def node_set() -> Iterator[NodeSet]:
    """A :class:`NodeSet`, closed afterwards."""
    nodes = NodeSet()
    try:
        yield nodes
    finally:
        nodes.close()


def publisher_of(node: Node, topic: str) -> Any:
    """``node``'s publisher on ``topic``."""
    return next(p for p in node.publishers if p.topic_name == topic)
