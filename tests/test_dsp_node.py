"""The DSP node on its own, in lockstep: it joins the run (listens for setpoints) once it
hears its card and is heard, and answers a sample that came before then."""

from __future__ import annotations

import threading
from typing import Any

import numpy as np
import pytest
from builtin_interfaces.msg import Time
from rclpy.node import Node
from rosgraph_msgs.msg import Clock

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
        dsp = graph.add(DspNode, "dsp1", joint=1, roles=["dsp1", "board"], lockstep=True,
                        wait_for_setpoints=True)
        card = graph.stand_in("board")
        t = np.arange(21) * 0.005  # 0.1 s at rest on the 5 ms grid
        publisher(card, topics.SETPOINTS).publish(
            trajectory_to_msg(0, topics.JOINT_NAMES, t, np.zeros((21, 3))))
        sensors = publisher(card, topics.sensors_topic(1))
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
        dsp = graph.add(DspNode, "dsp1", joint=1, roles=["dsp1", "board"], lockstep=True,
                        wait_for_setpoints=True)
        card = graph.stand_in("board")
        graph.spin(0.3)
        assert card.count_subscribers(topics.SETPOINTS) == 0  # no card yet
        sensors = publisher(card, topics.sensors_topic(1))
        graph.link(sensors, dsp)
        graph.spin(0.3)
        assert card.count_subscribers(topics.SETPOINTS) == 0  # the card does not listen
        board: Node = graph.add(Node, "board")
        subscription(board, topics.command_topic(1), lambda _: None)
        assert graph.spin(5.0, lambda: card.count_subscribers(topics.SETPOINTS) == 1)


def test_in_timer_mode_a_download_being_decoded_never_holds_the_loop(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # Timer mode on simulated time: the card plays the card and the plant's clock, one
    # sample and one /clock step of h at a time, and waits for each answer. While a second
    # download's decode is held, every sample is still answered with the first table; once
    # released, the new table is taken whole at the start of a sample. (Decoded on the loop's
    # thread, the held decode would stop every answer until it ended.)
    release = threading.Event()
    release.set()
    held_since = threading.Event()
    decode = DspNode._decode

    def held(self: DspNode, data: bytes) -> Any:
        if not release.is_set():
            held_since.set()
        assert release.wait(10.0)
        return decode(self, data)

    monkeypatch.setattr(DspNode, "_decode", held)
    h_ns = 5_000_000
    with node_set() as graph:
        dsp = graph.add(DspNode, "dsp1", joint=1, roles=["dsp1", "board"], lockstep=False,
                        use_sim_time=True, thread_priority=0, wait_for_setpoints=True)
        operator = graph.operator()
        board: Node = graph.add(Node, "board")
        answers: list[int] = []
        subscription(board, topics.command_topic(1), lambda msg: answers.append(
            msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec))
        sensors = publisher(board, topics.sensors_topic(1))  # the card's words
        clock = publisher(operator, topics.CLOCK)
        graph.link(sensors, dsp)
        graph.link(clock, dsp)
        setpoints = publisher(operator, topics.SETPOINTS)
        t = np.arange(201) * 0.005
        setpoints.publish(trajectory_to_msg(0, topics.JOINT_NAMES, t, np.zeros((201, 3))))

        def tick(k: int, timeout_s: float = 5.0) -> bool:
            """Sample k and the clock at k·h; True once sample k is answered."""
            sensors.publish(sensors_to_msg(1, SensorWords(k * h_ns, 0, 2048, False, False, True)))
            assert graph.spin(5.0, lambda: dsp._sample is not None
                              and dsp._sample.stamp_ns == k * h_ns)
            clock.publish(Clock(clock=Time(sec=0, nanosec=k * h_ns)))
            return graph.spin(timeout_s, lambda: k * h_ns in answers)

        def step(k: int) -> None:
            assert tick(k), f"sample {k} not answered"

        start = next(k for k in range(1, 100) if tick(k, 0.2))  # the first table is in
        step(start + 1)
        first = dsp.controller.table
        release.clear()
        setpoints.publish(trajectory_to_msg(0, topics.JOINT_NAMES, t, np.full((201, 3), 0.05)))
        assert graph.spin(5.0, held_since.is_set)
        for k in range(start + 2, start + 12):  # the second download is being decoded all along
            step(k)
            assert dsp.controller.table is first
        release.set()
        k = start + 12
        while dsp.controller.table is first and k < 200:
            step(k)
            k += 1
        table = dsp.controller.table
        assert table is not first and table is not None and table.q[0] == 0.05
        assert answers == [i * h_ns for i in range(start, k)]  # every sample answered, once


def test_a_lockstep_dsp_reports_once_each_time_its_loop_goes_quiet() -> None:
    # The plant stepping ends a run: the DSP's final figures go out after QUIET_S without a
    # tick, not at the next 1-s report; never while it ticks, never twice for one quiet spell.
    with node_set() as graph:
        dsp = graph.add(DspNode, "dsp1", joint=1, roles=["dsp1"], lockstep=True)
        reported: list[int] = []
        dsp._publish_diagnostics = lambda: reported.append(dsp._stats.ticks)
        for ticks in (0, 0, 3, 5, 5, 5, 5, 8, 8, 8):  # the tick count at successive checks
            dsp._stats.ticks = ticks
            dsp._report_when_quiet()
        assert reported == [5, 8]
