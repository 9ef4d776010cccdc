"""Lockstep over best-effort buses: a step whose reply was lost is published again, and each
node answers the repeat with the bytes it sent the first time, without acting twice.

Each node runs alone with an ``operator`` node playing its neighbours. Best-effort samples are
sent only once both sides have matched (each side of discovery learns of the other on its
own; a sample sent before the reader's side has matched is dropped, the loss repaired here).
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from std_msgs.msg import Bool

from graph_harness import NodeSet, node_set, publisher_of
from puma_bringup.nodes.recorder import RecorderNode
from puma_dsp.nodes.dsp import DspNode
from puma_msgs_py import topics
from puma_msgs_py.codecs.messages import (
    CommandWords,
    SensorWords,
    command_from_cdr,
    command_to_cdr,
    joint_states_from_cdr,
    joint_states_to_cdr,
    motor_volts_from_cdr,
    motor_volts_to_cdr,
    sensors_to_cdr,
    trajectory_to_msg,
)
from puma_runtime.node import publisher, subscription
from puma_sim.nodes.board import BoardNode
from puma_sim.nodes.plant import PlantNode

pytestmark = pytest.mark.ros

H_NS = 5_000_000  # h = 5 ms


@pytest.fixture
def graph() -> Iterator[NodeSet]:
    with node_set() as nodes:
        yield nodes


def test_the_plant_repeats_a_step_without_reply_until_its_volts_come(graph: NodeSet) -> None:
    graph.add(PlantNode, roles=["plant"], retry_period_s=0.05, lockstep=True)
    operator = graph.operator()
    states: list[bytes] = []
    subscription(operator, topics.JOINT_STATES, states.append, raw=True)
    publisher(operator, topics.PLANT_BRAKE_RELEASE).publish(Bool(data=True))
    # 0.4 s with no reply at one repeat per 50 ms: step 0 about 8 times, never step 1
    assert graph.spin(5.0, lambda: len(states) >= 4)
    assert len(set(states)) == 1
    assert joint_states_from_cdr(states[0]).stamp_ns == 0
    volts = publisher(operator, topics.MOTOR_VOLTS)
    graph.link(volts, graph.nodes[0])
    volts.publish(motor_volts_to_cdr(0, (0.0, 0.0, 0.0)))
    assert graph.spin(5.0, lambda: joint_states_from_cdr(states[-1]).stamp_ns == H_NS)


def test_the_board_answers_a_repeated_state_with_what_it_sent_not_a_second_reading(
    graph: NodeSet,
) -> None:
    board = graph.add(BoardNode, roles=["board"], lockstep=True)
    operator = graph.operator()
    samples: dict[int, list[bytes]] = {j: [] for j in topics.JOINTS}
    volts: list[bytes] = []
    for j in topics.JOINTS:
        subscription(operator, topics.sensors_topic(j), samples[j].append, raw=True)
    subscription(operator, topics.MOTOR_VOLTS, volts.append, raw=True)
    commands = {j: publisher(operator, topics.command_topic(j)) for j in topics.JOINTS}
    state = publisher(operator, topics.JOINT_STATES)
    for pub in (*commands.values(), state):
        graph.link(pub, board)
    for topic in (*map(topics.sensors_topic, topics.JOINTS), topics.MOTOR_VOLTS):
        graph.link(publisher_of(board, topic), operator)
    step0 = joint_states_to_cdr(0, [0.1, 0.2, 0.3], [0.0] * 3, [0.0] * 3)

    def counts() -> list[int]:
        return [len(samples[j]) for j in topics.JOINTS]

    state.publish(step0)
    assert graph.spin(5.0, lambda: counts() == [1, 1, 1])
    state.publish(step0)  # the plant repeats step 0: every sample again, the same bytes
    assert graph.spin(5.0, lambda: counts() == [2, 2, 2])
    assert all(samples[j][0] == samples[j][1] for j in topics.JOINTS)
    for j in (1, 2):
        commands[j].publish(command_to_cdr(j, CommandWords(0, 0, False)))
    graph.spin(0.2)
    state.publish(step0)  # joints 1 and 2 have answered: only joint 3's sample again
    assert graph.spin(5.0, lambda: counts() == [2, 2, 3])
    commands[3].publish(command_to_cdr(3, CommandWords(0, 0, False)))
    assert graph.spin(5.0, lambda: len(volts) == 1)
    state.publish(step0)  # step 0 is done: its volts again, no sample
    assert graph.spin(5.0, lambda: len(volts) == 2)
    graph.spin(0.1)
    assert volts[0] == volts[1] and motor_volts_from_cdr(volts[1])[0] == 0
    assert counts() == [2, 2, 3]


def test_the_dsp_answers_a_repeated_sample_again_with_one_law_step(graph: NodeSet) -> None:
    dsp = graph.add(DspNode, "dsp1", joint=1, roles=["dsp1", "board"], lockstep=True,
                    wait_for_setpoints=True)
    card = graph.stand_in("board")
    steps: list[int] = []
    controller_step = dsp.controller.step

    def counted_step(now_ns: int, sample: SensorWords) -> Any:
        steps.append(now_ns)
        return controller_step(now_ns, sample)

    dsp.controller.step = counted_step
    answers: list[bytes] = []
    subscription(card, topics.command_topic(1), answers.append, raw=True)
    t = np.arange(21) * 0.005  # 0.1 s at rest on the 5 ms grid
    publisher(card, topics.SETPOINTS).publish(
        trajectory_to_msg(0, topics.JOINT_NAMES, t, np.zeros((21, 3))))
    sensors = publisher(card, topics.sensors_topic(1))
    graph.link(sensors, dsp)
    graph.link(publisher_of(dsp, topics.command_topic(1)), card)

    def sample(stamp_ns: int) -> bytes:
        return sensors_to_cdr(1, SensorWords(stamp_ns, 0, 2048, False, False, True))

    sensors.publish(sample(0))
    assert graph.spin(5.0, lambda: len(answers) == 1)
    sensors.publish(sample(0))  # the same step again: the same answer, no second law step
    assert graph.spin(5.0, lambda: len(answers) == 2)
    assert answers[0] == answers[1] and steps == [0]
    sensors.publish(sample(H_NS))
    assert graph.spin(5.0, lambda: len(answers) == 3)
    assert command_from_cdr(1, answers[2]).stamp_ns == H_NS and steps == [0, H_NS]


def test_the_lockstep_recorder_writes_a_repeated_step_message_once(
    graph: NodeSet, tmp_path: Path
) -> None:
    recorder = graph.add(RecorderNode, path=str(tmp_path / "run.mcap"), lockstep=True,
                         topics=[topics.JOINT_STATES])
    operator = graph.operator()
    state = publisher(operator, topics.JOINT_STATES)
    graph.link(state, recorder)
    step0 = joint_states_to_cdr(0, [0.0] * 3, [0.0] * 3, [0.0] * 3)
    step1 = joint_states_to_cdr(H_NS, [0.0] * 3, [0.0] * 3, [0.0] * 3)
    for data in (step0, step0, step1):  # step 0, its repeat, step 1
        state.publish(data)
    assert graph.spin(5.0, lambda: recorder.message_count + recorder.repeats == 3)
    assert (recorder.message_count, recorder.repeats) == (2, 1)
