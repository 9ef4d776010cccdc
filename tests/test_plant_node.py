"""The plant node on its own: in wall time its run's steps count from the first brake release;
in lockstep ``/clock`` comes every n-th step at ``clock_hz``; with ``exit_when_finished`` its
process ends after the run."""

from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Iterator
from typing import Any

import pytest
from std_msgs.msg import Bool

from graph_harness import NodeSet, node_set
from puma_msgs_py import topics
from puma_msgs_py.codecs.diagnostics import diagnostics_from_msg
from puma_msgs_py.codecs.messages import joint_states_from_cdr, motor_volts_to_cdr
from puma_msgs_py.codecs.wire import stamp_from_cdr
from puma_msgs_py.errors import StampError
from puma_runtime.node import publisher, subscription
from puma_sim.nodes.plant import PlantNode

pytestmark = pytest.mark.ros

LAST_STEP = 10  # 50 ms of run
H_NS = 5_000_000  # h = 5 ms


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


def test_a_lockstep_plant_publishes_the_clock_every_fourth_step_at_50_hz() -> None:
    # clock_hz = 50 at h = 5 ms: /clock every 1/(50 · 0.005) = 4 steps. An operator answers
    # steps 0 … 11 with 0 V, so the plant publishes states 0 … 12 and /clock at steps 0, 4,
    # 8, 12 (repeats of a step, if any, carry the same stamps).
    with node_set() as graph:
        plant = graph.add(PlantNode, roles=["plant"], clock_hz=50.0, lockstep=True)
        operator = graph.operator()
        volts = publisher(operator, topics.MOTOR_VOLTS)
        states: list[int] = []
        clocks: list[int] = []

        def answer(data: bytes) -> None:
            stamp = joint_states_from_cdr(data).stamp_ns
            states.append(stamp)
            if stamp < 12 * H_NS:
                volts.publish(motor_volts_to_cdr(stamp, (0.0, 0.0, 0.0)))

        readers = [
            subscription(operator, topics.JOINT_STATES, answer, raw=True),
            subscription(operator, topics.CLOCK, lambda d: clocks.append(stamp_from_cdr(d)),
                         raw=True),
        ]
        graph.link(volts, plant)
        release = publisher(operator, topics.PLANT_BRAKE_RELEASE)
        graph.link(release, plant)
        assert graph.spin(5.0, lambda: all(r.get_publisher_count() >= 1 for r in readers)
                          and plant.count_subscribers(topics.CLOCK) >= 1
                          and plant.count_subscribers(topics.JOINT_STATES) >= 1)
        release.publish(Bool(data=True))
        assert graph.spin(5.0, lambda: bool(states) and states[-1] == 12 * H_NS)
        graph.spin(0.1)  # the step-12 /clock, published just before its state
    assert sorted(set(states)) == [k * H_NS for k in range(13)]
    assert sorted(set(clocks)) == [0, 4 * H_NS, 8 * H_NS, 12 * H_NS]


def test_a_clock_rate_off_the_step_grid_refuses_to_start() -> None:
    # 30 Hz at h = 5 ms would be every 6.67 steps: refused, naming the parameter and rate.
    refused = r"^parameter clock_hz: rate 30\.0 Hz"
    with node_set() as graph, pytest.raises(StampError, match=refused):
        graph.add(PlantNode, clock_hz=30.0)


@pytest.mark.parametrize("exit_when_finished", [True, False])
def test_a_plant_told_to_exit_when_finished_ends_its_process_a_second_after_the_run(
    exit_when_finished: bool,
) -> None:
    with node_set() as graph:
        plant = graph.add(PlantNode, lockstep=False, last_step=LAST_STEP, roles=["plant"],
                          exit_when_finished=exit_when_finished)
        operator = graph.operator()
        release = publisher(operator, topics.PLANT_BRAKE_RELEASE)
        graph.link(release, plant)
        release.publish(Bool(data=True))
        assert graph.spin(5.0, lambda: plant._state == "finished")
        assert not plant.exit_requested  # the others' final reports still to come
        assert graph.spin(3.0, lambda: plant.exit_requested) is exit_when_finished


_EXITING_NODE = """
import sys
from puma_runtime.node import TimedNode, run_node

class Done(TimedNode):
    def __init__(self):
        super().__init__("done")
        self.create_timer(0.2, self._finish)

    def _finish(self):
        self.exit_requested = True

sys.exit(run_node(Done, []))
"""


def test_a_node_that_requests_exit_ends_its_process_with_code_0() -> None:
    out = subprocess.run([sys.executable, "-c", _EXITING_NODE], capture_output=True,
                         text=True, timeout=60, env=os.environ.copy(), check=False)
    assert out.returncode == 0, out.stderr
    assert "Traceback" not in out.stderr
