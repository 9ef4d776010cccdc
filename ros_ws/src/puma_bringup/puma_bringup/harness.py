"""The arm in a user's integration test: composed in the caller's process, in simulated time.

    from puma_bringup.harness import running_arm

    def test_my_node_moves_the_arm():
        with running_arm() as arm:
            node = arm.node("my_node")            # an rclpy Node, spun with the arm
            ...                                   # publishers, subscriptions, services
            assert arm.spin_until(lambda: ...)    # spin until a condition (wall timeout)
            arm.advance(3.0)                      # let 3 s of simulated time pass
            print(arm.position)                   # the arm's joint angles, rad

Every node of ``puma bringup`` (plant, board, three DSPs, upper level) is built in one rclpy
context on one executor, lockstep: the loop runs as fast as the host allows (``rate`` 0) or
at most ``rate`` simulated s per wall s, and each step is the offline loop's. The arm is ready
(brakes released, holding where it is) when the ``with`` block starts. The caller's nodes share
the executor, so their callbacks run while the test waits in :meth:`Arm.spin_until` or
:meth:`Arm.advance`. Use a fresh DDS domain per test process (``tests/conftest.py`` does).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

import numpy as np
import numpy.typing as npt
import rclpy
from rclpy.context import Context
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from rclpy.utilities import try_shutdown

from puma_bringup.arm import ArmOptions, H, describe_arm
from puma_bringup.launcher import compose
from puma_runtime.node import make_executor

READY_TIMEOUT_S = 60.0
"""Wall s the arm may take to come up (discovery, then the brakes' release)."""


class ArmTimeoutError(TimeoutError):
    """A wait on the arm ran out of wall time; the message says what was awaited."""


class Arm:
    """The running arm of :func:`running_arm`: its context, executor and nodes."""

    def __init__(self, context: Context, executor: Any, nodes: dict[str, Any]) -> None:
        self.context = context
        self.executor = executor
        self.nodes = nodes  #: the arm's nodes by name (plant, board, dsp1..3, upper)
        self._own: list[Node] = []

    def node(self, name: str, **kwargs: Any) -> Node:
        """A new rclpy node in the arm's context, spun with the arm (destroyed at the end)."""
        node = Node(name, context=self.context, **kwargs)
        self.add_node(node)
        return node

    def add_node(self, node: Node) -> None:
        """Spin the caller's ``node`` (built with ``context=arm.context``) with the arm."""
        self._own.append(node)
        self.executor.add_node(node)

    def spin_until(self, condition: Callable[[], bool], timeout_s: float = 30.0) -> bool:
        """Run callbacks until ``condition()`` holds or ``timeout_s`` wall s pass; the result."""
        deadline = time.monotonic() + timeout_s
        while not condition():
            if time.monotonic() > deadline:
                return False
            self.executor.spin_once(timeout_sec=0.01)
        return True

    @property
    def time_s(self) -> float:
        """Simulated time, s: the plant's latest step (k·h)."""
        return float(self.nodes["plant"].step * H)

    def advance(self, seconds: float, timeout_s: float = 120.0) -> None:
        """Run until ``seconds`` of simulated time have passed (:class:`ArmTimeoutError` if the
        loop does not get there within ``timeout_s`` wall s)."""
        until = self.time_s + seconds
        if not self.spin_until(lambda: self.time_s >= until, timeout_s):
            raise ArmTimeoutError(
                f"simulated time reached {self.time_s:.3f} s, not {until:.3f} s, in "
                f"{timeout_s:g} s of wall time"
            )

    @property
    def position(self) -> npt.NDArray[np.float64]:
        """The arm's joint angles q1..q3 (rad): the plant's state."""
        return np.array(self.nodes["plant"].plant.state[0, :3], dtype=np.float64)

    def _destroy_own(self) -> None:
        for node in self._own:
            self.executor.remove_node(node)
            node.destroy_node()
        self._own.clear()


@contextmanager
def running_arm(rate: float = 0.0, namespace: str = "", **options: Any) -> Iterator[Arm]:
    """The arm composed in this process, in lockstep simulated time, ready and holding.

    ``rate``: most simulated s per wall s (0: as fast as the host allows). ``namespace``: the
    arm's (``"arm2"``: its goals on ``/arm2/upper/goal``, its clock on ``/arm2/clock``; two
    arms in one test each need one). ``options``: the
    other fields of :class:`~puma_bringup.arm.ArmOptions` (``law``, ``start_q``, ``homing``,
    ``start_tolerance``, ``path_tolerance``, ``abort_action``); a bad one raises
    :class:`~puma_bringup.options.RunOptionsError` naming it. Waits up to
    :data:`READY_TIMEOUT_S` for the brakes' release (:class:`ArmTimeoutError`).
    """
    specs = describe_arm(ArmOptions(clock="sim", rate=rate, **options), None, namespace)
    context = Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    executor = make_executor(context)
    nodes: list[Any] = []
    arm: Arm | None = None
    try:
        nodes = compose(specs, context, executor)
        arm = Arm(context, executor, {spec.name: node for spec, node in zip(specs, nodes,
                                                                            strict=True)})
        plant = arm.nodes["plant"]
        if not arm.spin_until(lambda: plant.brakes_released and plant.step > 0, READY_TIMEOUT_S):
            raise ArmTimeoutError(f"the arm did not come up within {READY_TIMEOUT_S:g} s")
        yield arm
    finally:
        if arm is not None:
            arm._destroy_own()
        for node in nodes:
            executor.remove_node(node)
            node.destroy_node()
        executor.shutdown()
        try_shutdown(context=context)


__all__ = ["READY_TIMEOUT_S", "Arm", "ArmTimeoutError", "running_arm"]
