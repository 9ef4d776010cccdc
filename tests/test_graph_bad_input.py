"""Bad input thrown at every node of a running lockstep graph: each refused with a sentence
naming it, and the motion unharmed — the run still equals the offline loop to the last step.

docs/safety-and-faults.md ("Bad input") lists these rows (topics and parameters); the CLI's
rows are in tests/test_bad_input_cli.py, the files' in the loaders' own tests.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from std_msgs.msg import Float64
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from graph_harness import ComposedGraph, composed_graph
from puma_bringup.graph import describe_graph
from puma_bringup.offline import run_offline
from puma_bringup.options import RunOptions, plan_run
from puma_msgs_py import topics
from puma_msgs_py.codecs.messages import (
    CommandWords,
    SensorWords,
    command_to_msg,
    make_duration,
    motor_volts_to_msg,
    sensors_to_msg,
)
from puma_runtime.node import publisher

pytestmark = pytest.mark.ros

FAR_STAMP = 10**15  # ns: a step the lockstep run never reaches


def parameter(name: str, value: object) -> Any:
    """An rclpy Parameter (its constructor is unannotated)."""
    from rclpy.parameter import Parameter  # noqa: PLC0415

    make: Any = Parameter
    return make(name, value=value)


def bad_goal(q: float, points: int = 2) -> JointTrajectory:
    msg = JointTrajectory(joint_names=list(topics.JOINT_NAMES))
    for k in range(points):
        msg.points.append(JointTrajectoryPoint(
            positions=[q, 0.0, 0.0], time_from_start=make_duration(k * 1_000_000_000)
        ))
    return msg


def nan_volts() -> Any:
    """Motor volts with a NaN on joint 1."""
    msg = motor_volts_to_msg(FAR_STAMP, (0.0, 0.0, 0.0))
    msg.effort = [math.nan, 0.0, 0.0]
    return msg


def word_out_of_range() -> Any:
    """DSP 2's command with DAC word 5000 (12 bits hold −2048 … 2047)."""
    msg = command_to_msg(2, CommandWords(FAR_STAMP, 0, False))
    msg.position = [5000.0, 0.0]
    return msg


def encoder_out_of_range() -> Any:
    """Joint 1's sample with counter word 70000 (16 bits hold 0 … 65535)."""
    msg = sensors_to_msg(1, SensorWords(FAR_STAMP, 0, 2048, False, False, True))
    msg.position = [70000.0, 2048.0, 0.0, 0.0, 1.0]
    return msg


def refused_by(graph: ComposedGraph, node: str) -> Callable[[], tuple[int, str]]:
    """(refusals, last sentence) of ``node``: DSPs keep them public, plant and board private."""
    n = graph.nodes[node]
    if node.startswith("dsp"):
        return lambda: (n.rejected, n.last_rejection)
    return lambda: (n._rejected, n._last_rejection)  # the nodes keep these private


def _grew(count: Callable[[], tuple[int, str]], before: int) -> bool:
    return count()[0] > before


def _longer(items: list[Any], length: int) -> bool:
    return len(items) > length


def test_bad_messages_and_parameters_are_refused_and_the_run_equals_the_offline_loop() -> None:
    options = RunOptions(law="pid")
    plan = plan_run(options)
    with composed_graph(describe_graph(plan, None), [topics.JOINT_STATES, topics.STATUS]) as graph:
        probe = graph.probe
        states = probe.messages[topics.JOINT_STATES]
        assert graph.spin_until(lambda: len(states) > 100, timeout_s=30.0)
        volts = publisher(probe, topics.MOTOR_VOLTS)
        command2 = publisher(probe, topics.command_topic(2))
        sensors1 = publisher(probe, topics.sensors_topic(1))
        payload = publisher(probe, topics.PAYLOAD)
        goal = publisher(probe, topics.GOAL)
        cases: list[tuple[str, Callable[[], None], str, str]] = [
            ("plant", lambda: volts.publish(nan_volts()), "refused motor volts", "nan"),
            ("plant", lambda: payload.publish(Float64(data=-2.5)),
             "refused payload -2.5 kg", "-2.5"),
            ("plant", lambda: payload.publish(Float64(data=1e300)),  # once a silent NaN arm
             "refused payload 1e+300 kg: not a finite mass in 0 … 100 kg", "1e+300"),
            ("board", lambda: command2.publish(word_out_of_range()),
             "refused joint 2 command", "5000"),
            ("dsp1", lambda: sensors1.publish(encoder_out_of_range()),
             "refused sensor sample", "70000"),
        ]
        for node, send, sentence, value in cases:
            count = refused_by(graph, node)
            before = count()[0]
            send()
            assert graph.spin_until(functools.partial(_grew, count, before), 10.0), sentence
            assert sentence in count()[1] and value in count()[1], count()[1]
        # Goals the upper level refuses, one sentence each (the move in progress goes on).
        upper_statuses = probe.messages[topics.STATUS]
        for msg, named in [(bad_goal(math.nan), "nan"), (bad_goal(9.0), "9.0"),
                           (bad_goal(0.1, points=1), "got 1")]:
            shown = len(upper_statuses)
            goal.publish(msg)
            assert graph.spin_until(functools.partial(_longer, upper_statuses, shown), 10.0)
            rejection = upper_statuses[-1]
            assert named in rejection.message, rejection.message
            assert {kv.key: kv.value for kv in rejection.values}["state"] == "rejected"
        # Parameters with a wrong type, NaN, out of range or an unknown law: refused with the
        # reason (an undeclared name rclpy refuses itself: "parameter not declared").
        dsp = graph.nodes["dsp2"]
        bad_parameters: list[tuple[str, object]] = [
            ("gains.kg", math.nan), ("gains.kg", -800.0), ("law", "lqr"), ("gains.kg", "fast"),
            ("path_tolerance", 0.1),
        ]
        for name, bad in bad_parameters:
            (result,) = dsp.set_parameters([parameter(name, bad)])
            assert not result.successful, (name, bad)
            assert result.reason
        assert dsp.controller.law.name == "pid"
        assert graph.spin_until(lambda: len(states) == plan.last_step + 1, timeout_s=90.0)
        q = np.array([list(m.position) for m in states])
    np.testing.assert_allclose(q, run_offline(options).q, rtol=0.0, atol=1e-9)
