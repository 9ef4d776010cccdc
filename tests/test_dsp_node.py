"""The DSP node on its own, in lockstep: it joins the run (listens for setpoints) once it
hears its card and is heard, and answers a sample that came before then."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from rclpy.node import Node

from graph_harness import node_set
from puma_dsp.nodes.dsp import DspNode
from puma_msgs_py import topics
from puma_msgs_py.codecs.messages import SensorWords, sensors_to_msg, trajectory_to_msg
from puma_runtime.node import publisher, subscription

pytestmark = pytest.mark.ros


def test_a_sample_that_came_before_the_board_listened_is_answered_once_it_listens() -> None:
    # The DSP has step 0's sample, but its command writer has not matched the board yet
    # (discovery tells each side on its own): it answers nothing into the void and does not
    # join the run (no setpoints). Once the board listens it joins, takes the latched move
    # and answers step 0.
    with node_set() as graph:
        dsp = graph.add(DspNode, "dsp1", joint=1, roles=["dsp1", "board"])
        operator = graph.operator()
        t = np.arange(21) * 0.005  # 0.1 s at rest on the 5 ms grid
        publisher(operator, topics.SETPOINTS).publish(
            trajectory_to_msg(0, topics.JOINT_NAMES, t, np.zeros((21, 3))))
        sensors = publisher(operator, topics.sensors_topic(1))
        graph.link(sensors, dsp)
        sensors.publish(sensors_to_msg(1, SensorWords(0, 0, 2048, False, False, True)))
        graph.spin(0.3)  # the sample taken, nobody to answer to yet
        assert dsp.controller.table is None  # not joined: no move
        board: Node = graph.add(Node, "board")
        answers: list[Any] = []
        subscription(board, topics.command_topic(1), answers.append)
        assert graph.spin(5.0, lambda: len(answers) > 0)
        assert answers[0].header.stamp.sec == answers[0].header.stamp.nanosec == 0  # step 0


def test_a_dsp_listens_for_setpoints_only_once_it_hears_its_card_and_is_heard() -> None:
    # The upper level downloads and releases the brakes only when every DSP listens on
    # /upper/setpoints; a DSP joins once its own side of discovery has matched the card's
    # sample writer and its word writer has matched the card's reader, so that the run's
    # first (best-effort) samples and words are not dropped.
    with node_set() as graph:
        dsp = graph.add(DspNode, "dsp1", joint=1, roles=["dsp1", "board"])
        operator = graph.operator()
        graph.spin(0.3)
        assert operator.count_subscribers(topics.SETPOINTS) == 0  # no card yet
        sensors = publisher(operator, topics.sensors_topic(1))
        graph.link(sensors, dsp)
        graph.spin(0.3)
        assert operator.count_subscribers(topics.SETPOINTS) == 0  # the card does not listen
        board: Node = graph.add(Node, "board")
        subscription(board, topics.command_topic(1), lambda _: None)
        assert graph.spin(5.0, lambda: operator.count_subscribers(topics.SETPOINTS) == 1)
