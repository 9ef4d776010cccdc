"""The DSP node on its own, in lockstep: a sample that came too early is answered when its
step comes again."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
import rclpy
from rclpy.context import Context
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.signals import SignalHandlerOptions
from rclpy.utilities import try_shutdown

from puma_dsp.nodes.dsp import DspNode
from puma_msgs_py import topics
from puma_msgs_py.codecs.messages import SensorWords, sensors_to_msg, trajectory_to_msg
from puma_msgs_py.runtime import make_executor, publisher, subscription

pytestmark = pytest.mark.ros


def _spin(executor: Any, seconds: float, until: Callable[[], bool] = lambda: False) -> bool:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline and not until():
        executor.spin_once(timeout_sec=0.01)
    return until()


def test_a_sample_that_came_before_the_board_listened_is_answered_when_the_step_repeats() -> None:
    # The DSP has its move and step 0's sample, but its command writer has not matched the
    # board yet (discovery tells each side on its own): it answers nothing into the void, and
    # answers step 0 when the plant repeats it (the board sending the sample again).
    context = Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    executor = make_executor(context)
    dsp = DspNode("dsp1", context=context, parameter_overrides=[
        Parameter(name, value=value)  # type: ignore[no-untyped-call]
        for name, value in {"joint": 1, "roles": ["dsp1", "board"]}.items()
    ])
    operator = Node("operator", context=context)
    nodes = [dsp, operator]
    try:
        for node in nodes:
            executor.add_node(node)
        t = np.arange(21) * 0.005  # 0.1 s at rest on the 5 ms grid
        publisher(operator, topics.SETPOINTS).publish(
            trajectory_to_msg(0, topics.JOINT_NAMES, t, np.zeros((21, 3))))
        sensors = publisher(operator, topics.sensors_topic(1))
        reader = next(s for s in dsp.subscriptions if s.topic_name == sensors.topic_name)
        assert _spin(executor, 5.0, lambda: (
            sensors.get_subscription_count() == 1 and reader.get_publisher_count() == 1
        ))
        sample = sensors_to_msg(1, SensorWords(0, 0, 2048, False, False, True))
        sensors.publish(sample)
        _spin(executor, 0.3)  # sample and move taken, nobody to answer to yet
        board = Node("board", context=context)
        nodes.append(board)
        executor.add_node(board)
        answers: list[Any] = []
        subscription(board, topics.command_topic(1), answers.append)
        writer = next(p for p in dsp.publishers if p.topic_name == topics.command_topic(1))
        board_reader = next(iter(board.subscriptions))
        assert _spin(executor, 5.0, lambda: (
            writer.get_subscription_count() == 1 and board_reader.get_publisher_count() == 1
        ))
        assert not _spin(executor, 0.2, lambda: len(answers) > 0)
        sensors.publish(sample)  # the step again
        assert _spin(executor, 5.0, lambda: len(answers) > 0)
        assert answers[0].header.stamp.sec == answers[0].header.stamp.nanosec == 0  # step 0
    finally:
        for node in nodes:
            executor.remove_node(node)
            node.destroy_node()  # type: ignore[no-untyped-call]
        executor.shutdown()
        try_shutdown(context=context)
