"""A DSP killed mid-move and restarted: the watchdog brakes the arm, the new DSP re-homes from
the card's running counters, and the arm takes the next move.

Composed in the test process (lockstep): "killing" a node is taking it off the executor and
destroying it; the restart is a fresh :class:`DspNode` under the same name and parameters.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from rclpy.parameter import Parameter

from graph_harness import composed_graph
from puma_bringup.graph import describe_graph
from puma_bringup.options import RunOptions, plan_run
from puma_dsp.nodes.dsp import DspNode
from puma_msgs_py import topics
from puma_msgs_py.codecs.messages import joint_state_from_msg, trajectory_to_msg
from puma_runtime.node import publisher

pytestmark = pytest.mark.ros

GOAL = (0.3, -0.6, 0.4)  # rad: the next move's end, from wherever the arm was braked


def latest_q(probe_messages: list[Any]) -> np.ndarray:
    return joint_state_from_msg(probe_messages[-1], topics.JOINT_NAMES).position


def test_a_restarted_dsp_rehomes_and_the_arm_takes_the_next_move() -> None:
    plan = plan_run(RunOptions(homing=True, run_length=60.0))
    specs = describe_graph(plan, None)
    dsp2 = next(s for s in specs if s.name == "dsp2")
    probe_topics = [topics.JOINT_STATES, topics.PLANT_BRAKE_RELEASE, topics.STATUS]
    with composed_graph(specs, probe_topics) as graph:
        states = graph.probe.messages[topics.JOINT_STATES]
        first = graph.nodes["dsp2"].controller
        assert graph.spin_until(lambda: first.homed and len(states) > 1600, 120.0)

        # Kill dsp2 mid-move (off the executor: it answers nothing more); the card's watchdog
        # trips and the brakes go on.
        graph.remove("dsp2")
        board = graph.nodes["board"].board
        assert graph.spin_until(lambda: board.tripped, 30.0)
        assert not board.brake_release

        # Restart it: same parameters, a fresh node; it re-homes once the brakes are off.
        overrides = [
            Parameter(k, value=v)  # type: ignore[no-untyped-call]
            for k, v in dsp2.parameters.items()
        ]
        restarted = DspNode(context=graph.context, parameter_overrides=overrides,
                            cli_args=["--ros-args", "-r", "__node:=dsp2"])
        graph.executor.add_node(restarted)
        try:
            rehome_and_move(graph, restarted, states)
        finally:
            graph.executor.remove_node(restarted)
            restarted.destroy_node()


def rehome_and_move(graph: Any, restarted: DspNode, states: list[Any]) -> None:
    """The restarted DSP re-homes after the operator's brake reset, then the next move runs."""
    board = graph.nodes["board"].board
    controller = restarted.controller
    assert not controller.homed
    # The upper level braked after the trip (its line is off); the operator's release turns
    # it on again, which clears the tripped watchdog (the card's rule) once every DSP answers.
    operator = graph.probe
    assert graph.spin_until(lambda: board.missed[1] == 0 and not board.brake_enable, 60.0)
    release = operator.create_client(topics.SERVICES[topics.RELEASE].srv_class(), topics.RELEASE)
    assert graph.spin_until(release.service_is_ready, 10.0)
    answer = release.call_async(release.srv_type.Request())
    assert graph.spin_until(answer.done, 10.0) and answer.result().success
    assert graph.spin_until(lambda: board.brake_release, 10.0)
    assert graph.spin_until(lambda: controller.homed, 60.0)

    # The next move: from where the arm stands to GOAL in 2 s.
    goal = publisher(operator, topics.GOAL)
    here = latest_q(states).tolist()
    goal.publish(trajectory_to_msg(0, topics.JOINT_NAMES, [0.0, 2.0], [here, list(GOAL)]))
    assert graph.spin_until(
        lambda: controller.table is not None and controller.table.q[-1] == GOAL[1], 30.0
    )
    table = controller.table
    assert table is not None
    end_ns = table.end_ns
    assert graph.spin_until(
        lambda: joint_state_from_msg(states[-1], topics.JOINT_NAMES).stamp_ns > end_ns + 5e8,
        120.0,
    )
    np.testing.assert_allclose(latest_q(states), GOAL, atol=0.01)
