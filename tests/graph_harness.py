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
from rclpy.signals import SignalHandlerOptions
from rclpy.utilities import try_shutdown

from puma_msgs_py.runtime import make_executor, subscription
from puma_upper.run.graph import NodeSpec
from puma_upper.run.launcher import compose


class Probe(Node):
    """Records the messages of some topics, in arrival order, per topic."""

    def __init__(self, topics: Sequence[str], **kwargs: Any) -> None:
        super().__init__("probe", **kwargs)
        self.messages: dict[str, list[Any]] = {name: [] for name in topics}
        for name in topics:
            subscription(self, name, functools.partial(self._record, name))

    def _record(self, topic: str, msg: Any) -> None:
        self.messages[topic].append(msg)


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
