"""The plant node on its own: in wall time its run's steps count from the first brake release."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import pytest
from std_msgs.msg import Bool

from graph_harness import NodeSet, node_set
from puma_msgs_py import topics
from puma_msgs_py.codecs.diagnostics import diagnostics_from_msg
from puma_msgs_py.runtime import publisher, subscription
from puma_sim.nodes.plant import PlantNode

pytestmark = pytest.mark.ros

LAST_STEP = 10  # 50 ms of run


@pytest.fixture
def wall_plant() -> Iterator[tuple[NodeSet, Any, list[Any], dict[str, str]]]:
    """A wall-clock plant alone in the run (no subscribers expected), an operator node that
    can release its brakes, the states it publishes and its latest status values."""
    with node_set() as graph:
        graph.add(PlantNode, lockstep=False, last_step=LAST_STEP, roles=["plant"])
        operator = graph.operator()
        states: list[Any] = []
        status: dict[str, str] = {}

        def on_diagnostics(msg: Any) -> None:
            for s in diagnostics_from_msg(msg)[1]:
                if s.name == "plant":
                    status.update(s.values)

        subscription(operator, topics.JOINT_STATES, states.append)
        subscription(operator, topics.DIAGNOSTICS, on_diagnostics)
        yield graph, operator, states, status


def test_a_wall_clock_plant_counts_its_run_from_the_brake_release(wall_plant: Any) -> None:
    graph, operator, states, status = wall_plant
    # 0.3 s braked at 200 Hz ≈ 60 steps, far more than last_step: not finished, still waiting
    # for the arm's run to start (the DSPs may still be loading their moves).
    assert graph.spin(5.0, lambda: len(states) > 3 * LAST_STEP)
    graph.spin(0.3)
    assert status.get("state") == "running"
    release = publisher(operator, topics.PLANT_BRAKE_RELEASE)
    before = len(states)
    release.publish(Bool(data=True))
    assert graph.spin(5.0, lambda: status.get("state") == "finished")
    # last_step states after the release (one more may be in flight as it arrives)
    assert LAST_STEP <= len(states) - before <= LAST_STEP + 2
