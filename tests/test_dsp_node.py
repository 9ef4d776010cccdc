"""The DSP node on its own, in lockstep: a sample that came too early is answered when its
step comes again."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from rclpy.node import Node

from graph_harness import node_set, publisher_of
from puma_dsp.nodes.dsp import DspNode
from puma_msgs_py import topics
from puma_msgs_py.codecs.messages import SensorWords, sensors_to_msg, trajectory_to_msg
from puma_msgs_py.runtime import publisher, subscription

pytestmark = pytest.mark.ros


def test_a_sample_that_came_before_the_board_listened_is_answered_when_the_step_repeats() -> None:
    # The DSP has its move and step 0's sample, but its command writer has not matched the
    # board yet (discovery tells each side on its own): it answers nothing into the void, and
    # answers step 0 when the plant repeats it (the board sending the sample again).
    with node_set() as graph:
        dsp = graph.add(DspNode, "dsp1", joint=1, roles=["dsp1", "board"])
        operator = graph.operator()
        t = np.arange(21) * 0.005  # 0.1 s at rest on the 5 ms grid
        publisher(operator, topics.SETPOINTS).publish(
            trajectory_to_msg(0, topics.JOINT_NAMES, t, np.zeros((21, 3))))
        sensors = publisher(operator, topics.sensors_topic(1))
        graph.link(sensors, dsp)
        sample = sensors_to_msg(1, SensorWords(0, 0, 2048, False, False, True))
        sensors.publish(sample)
        graph.spin(0.3)  # sample and move taken, nobody to answer to yet
        board: Node = graph.add(Node, "board")
        answers: list[Any] = []
        subscription(board, topics.command_topic(1), answers.append)
        graph.link(publisher_of(dsp, topics.command_topic(1)), board)
        assert not graph.spin(0.2, lambda: len(answers) > 0)
        sensors.publish(sample)  # the step again
        assert graph.spin(5.0, lambda: len(answers) > 0)
        assert answers[0].header.stamp.sec == answers[0].header.stamp.nanosec == 0  # step 0


def test_a_dsp_listens_for_setpoints_only_once_it_hears_its_card() -> None:
    # The upper level downloads and releases the brakes only when every DSP listens on
    # /upper/setpoints; a DSP joins once its own side of discovery has matched the card's
    # sample writer, so that the run's first (best-effort) samples reach it.
    with node_set() as graph:
        dsp = graph.add(DspNode, "dsp1", joint=1, roles=["dsp1", "board"])
        operator = graph.operator()
        graph.spin(0.3)
        assert operator.count_subscribers(topics.SETPOINTS) == 0  # no card yet
        sensors = publisher(operator, topics.sensors_topic(1))
        graph.link(sensors, dsp)
        assert graph.spin(5.0, lambda: operator.count_subscribers(topics.SETPOINTS) == 1)
