"""A graph run's recording opens in readers nobody here wrote (rosbag2's MCAP layout)."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import pytest
from mcap_ros2.reader import read_ros2_messages
from rosbags.highlevel import AnyReader

from puma_bringup.graph import describe_graph
from puma_bringup.launcher import Outcome, run_composed
from puma_bringup.options import RunOptions, plan_run
from puma_msgs_py import topics

pytestmark = pytest.mark.ros

# The standard run: 6 s at h = 5 ms, steps 0 … 1200 → 1201 messages on each loop topic
# (≈ 200 per second) and /clock on every 4th step (50 Hz: steps 0, 4, …, 1200 → 301), one
# latched setpoint table, one brake release request, the plant's URDF. (The board's line,
# /plant/brake_release, reads "applied" first if the board is ready before the request
# arrives: one or two messages, the last one "released".)
LOOP_COUNTS = {
    topics.CLOCK: 301,
    topics.JOINT_STATES: 1201,
    topics.MOTOR_VOLTS: 1201,
    **{topics.sensors_topic(j): 1201 for j in topics.JOINTS},
    **{topics.command_topic(j): 1201 for j in topics.JOINTS},
    topics.SETPOINTS: 1,
    topics.BOARD_BRAKE_RELEASE: 1,
    topics.ROBOT_DESCRIPTION: 1,
}


@pytest.fixture(scope="module")
def recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("rec") / "standard-pid.mcap"
    result = run_composed(
        describe_graph(plan_run(RunOptions(law="pid")), path), timeout_s=90.0, sim=True
    )
    assert result.outcome is Outcome.OK, result.reason
    return path


def test_mcap_ros2_decodes_every_message_with_one_channel_per_topic(recording: Path) -> None:
    counts: Counter[str] = Counter()
    channels: dict[str, set[int]] = {}
    lines: list[bool] = []
    for item in read_ros2_messages(str(recording)):
        counts[item.channel.topic] += 1
        if item.channel.topic == topics.PLANT_BRAKE_RELEASE:
            lines.append(bool(item.ros_msg.data))
        channels.setdefault(item.channel.topic, set()).add(item.channel.id)
        assert item.schema is not None
        assert item.schema.name == topics.topic_spec(item.channel.topic).type_name
    assert {t: counts[t] for t in LOOP_COUNTS} == LOOP_COUNTS
    assert counts[topics.PLANT_BRAKE_RELEASE] in (1, 2)
    assert lines[-1] is True
    assert all(len(ids) == 1 for ids in channels.values())


def test_rosbags_reads_every_topic_of_the_graph_with_the_contract_types(recording: Path) -> None:
    with AnyReader([recording]) as reader:
        connections = {c.topic: c for c in reader.connections}
        # The recorder opens a channel for every topic of the contract, messages or not.
        assert {t: c.msgtype for t, c in connections.items()} == {
            name: spec.type_name for name, spec in topics.TOPICS.items()
        }
        assert {t: connections[t].msgcount for t in LOOP_COUNTS} == LOOP_COUNTS
        decoded = 0
        for connection, _, raw in reader.messages():
            reader.deserialize(raw, connection.msgtype)
            decoded += 1
    assert decoded == sum(c.msgcount for c in connections.values())


def test_every_nodes_diagnostics_are_stamped_in_the_runs_simulated_time(recording: Path) -> None:
    # Lockstep: the plant owns simulated time (k·h), the board answers its states, the
    # recorder follows /clock; none stamps wall time (1.8e9 s) beside the others' 0 … 6 s.
    stamps: dict[str, list[float]] = {}
    for item in read_ros2_messages(str(recording), topics=[topics.DIAGNOSTICS]):
        stamp = item.ros_msg.header.stamp.sec + item.ros_msg.header.stamp.nanosec * 1e-9
        for status in item.ros_msg.status:
            stamps.setdefault(status.name, []).append(stamp)
    # (the board reports on a 1-s wall timer: a 6-s lockstep run may end before it fires)
    assert {"plant", "recorder", "upper", "dsp1", "dsp2", "dsp3"} <= set(stamps)
    assert {name: all(0.0 <= s <= 6.0 for s in found) for name, found in stamps.items()} == {
        name: True for name in stamps}
