"""The plant node on its own: in wall time its run's steps count from the first brake release."""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from typing import Any

import pytest
import rclpy
from rclpy.context import Context
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.signals import SignalHandlerOptions
from rclpy.utilities import try_shutdown
from std_msgs.msg import Bool

from puma_msgs_py import topics
from puma_msgs_py.codecs.diagnostics import diagnostics_from_msg
from puma_msgs_py.runtime import make_executor, publisher, subscription
from puma_sim.nodes.plant import PlantNode

pytestmark = pytest.mark.ros

LAST_STEP = 10  # 50 ms of run


@pytest.fixture
def wall_plant() -> Iterator[tuple[Any, Any, Node, list[Any], dict[str, str]]]:
    """A wall-clock plant alone in the run (no subscribers expected), an operator node that
    can release its brakes, the states it publishes and its latest status values."""
    context = Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    executor = make_executor(context)
    overrides = {"lockstep": False, "last_step": LAST_STEP, "roles": ["plant"]}
    plant = PlantNode(context=context, parameter_overrides=[
        Parameter(name, value=value)  # type: ignore[no-untyped-call]
        for name, value in overrides.items()
    ])
    operator = Node("operator", context=context)
    states: list[Any] = []
    status: dict[str, str] = {}

    def on_diagnostics(msg: Any) -> None:
        for s in diagnostics_from_msg(msg)[1]:
            if s.name == "plant":
                status.update(s.values)

    subscription(operator, topics.JOINT_STATES, states.append)
    subscription(operator, topics.DIAGNOSTICS, on_diagnostics)
    for node in (plant, operator):
        executor.add_node(node)
    try:
        yield executor, plant, operator, states, status
    finally:
        for node in (plant, operator):
            executor.remove_node(node)
            node.destroy_node()  # type: ignore[no-untyped-call]
        executor.shutdown()
        try_shutdown(context=context)


def _spin(executor: Any, seconds: float, until: Callable[[], bool] = lambda: False) -> bool:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if until():
            return True
        executor.spin_once(timeout_sec=0.01)
    return until()


def test_a_wall_clock_plant_counts_its_run_from_the_brake_release(wall_plant: Any) -> None:
    executor, _, operator, states, status = wall_plant
    # 0.3 s braked at 200 Hz ≈ 60 steps, far more than last_step: not finished, still waiting
    # for the arm's run to start (the DSPs may still be loading their moves).
    assert _spin(executor, 5.0, lambda: len(states) > 3 * LAST_STEP)
    _spin(executor, 0.3)
    assert status.get("state") == "running"
    release = publisher(operator, topics.PLANT_BRAKE_RELEASE)
    before = len(states)
    release.publish(Bool(data=True))
    assert _spin(executor, 5.0, lambda: status.get("state") == "finished")
    # last_step states after the release (one more may be in flight as it arrives)
    assert LAST_STEP <= len(states) - before <= LAST_STEP + 2
