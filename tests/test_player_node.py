"""The player node and ``puma replay`` in a live (per-test-process) DDS domain.

Each test spins its nodes on one executor in a fresh rclpy context; a :class:`RecorderNode`
records what the player publishes, and the new file is compared with the original: the same
CDR bytes in the same order per topic, log times shifted by the start of the replay (and
divided by the rate). The player starts paused, is resumed once every topic has matched its
subscriber (nothing is published into the void), and every wait has a deadline.
"""

from __future__ import annotations

import gc
import os
import random
import re
import selectors
import signal
import statistics
import subprocess
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pytest
import rclpy
from builtin_interfaces.msg import Time
from rclpy.context import Context
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from rclpy.serialization import deserialize_message, serialize_message
from rclpy.signals import SignalHandlerOptions
from rclpy.utilities import try_shutdown
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory

from puma_bag import BagMessage, BagReader, BagWriter, deserialize
from puma_bringup.graph import describe_graph
from puma_bringup.launcher import Outcome, run_composed
from puma_bringup.nodes.player import PlayerNode
from puma_bringup.nodes.recorder import RecorderNode, drain
from puma_bringup.options import RunOptions, plan_run
from puma_msgs_py import topics
from puma_msgs_py.codecs.diagnostics import diagnostics_from_msg
from puma_msgs_py.qos import offered_qos_profiles_yaml
from puma_runtime.node import make_executor, publisher
from puma_tools.cli import main as puma

pytestmark = pytest.mark.ros

S = 1_000_000_000
MS = 1_000_000
T0 = 50 * S  #: the synthetic recording's first log time
CLOCK_OFFSET = 1_000 * S  #: its recorded /clock reads log time + 1000 s (tells it apart)
SENSORS = [topics.sensors_topic(1), topics.sensors_topic(2)]
SYNTHETIC_TOPICS = [topics.JOINT_STATES, *SENSORS, topics.SETPOINTS]
TIMING_TOLERANCE_S = 0.1  #: wall s a replayed message may stray from its schedule (host stalls)
BIN = Path(sys.executable).parent


def param(name: str, value: Any) -> Parameter:
    """A ROS parameter of the type of ``value``."""
    return Parameter(name, value=value)  # type: ignore[no-untyped-call]


# -- recordings ---------------------------------------------------------------------------


def _stamp(ns: int) -> Time:
    return Time(sec=ns // S, nanosec=ns % S)


def write_synthetic(path: Path, seconds: float = 2.0) -> Path:
    """200 Hz on /joint_states and two sensor topics, a recorded /clock, one latched table."""
    with BagWriter(path) as bag:
        for name in [*SYNTHETIC_TOPICS, topics.CLOCK]:
            spec = topics.topic_spec(name)
            bag.add_topic(name, spec.type_name, offered_qos_profiles_yaml(spec.qos))
        for k in range(round(seconds * 200)):
            t = T0 + k * 5 * MS
            bag.write(topics.CLOCK, serialize_message(Clock(clock=_stamp(t + CLOCK_OFFSET))), t, t)
            for name in [topics.JOINT_STATES, *SENSORS]:
                msg = JointState(name=[name], position=[float(k)])
                msg.header.stamp = _stamp(t)
                bag.write(name, serialize_message(msg), t, t)
            if k == 20:
                table = JointTrajectory(joint_names=list(topics.JOINT_NAMES))
                bag.write(topics.SETPOINTS, serialize_message(table), t, t)
    return path


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_synthetic(tmp_path_factory.mktemp("synthetic") / "synthetic.mcap")


@pytest.fixture(scope="module")
def lockstep(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The standard scenario, composed, simulated time: 6 s of log, ≈ 11k messages."""
    path = tmp_path_factory.mktemp("lockstep") / "standard.mcap"
    result = run_composed(describe_graph(plan_run(RunOptions()), path), 90.0, True)
    assert result.outcome is Outcome.OK, result.reason
    return path


def by_topic(messages: Any) -> dict[str, list[tuple[int, bytes]]]:
    """(log time, CDR) per topic, in log-time order."""
    out: dict[str, list[tuple[int, bytes]]] = {}
    for m in messages:
        out.setdefault(m.topic, []).append((m.log_time, m.data))
    return out


# -- the nodes of a test ------------------------------------------------------------------


@dataclass
class Nodes:
    """Nodes on one executor in a fresh context; bounded spinning."""

    context: Context
    executor: Any
    nodes: list[Node] = field(default_factory=list)

    def add(self, node: Any) -> Any:
        self.nodes.append(node)
        self.executor.add_node(node)
        return node

    def player(self, path: Path, **parameters: Any) -> PlayerNode:
        values = {"path": str(path), "progress": False, **parameters}
        node = PlayerNode(context=self.context, parameter_overrides=[
            param(name, value) for name, value in values.items()
        ])
        return self.add(node)  # type: ignore[no-any-return]

    def spin_until(self, condition: Callable[[], bool], timeout_s: float) -> bool:
        """Spin until ``condition()`` or ``timeout_s`` wall seconds; whether it held."""
        deadline = time.monotonic() + timeout_s
        while not condition():
            if time.monotonic() > deadline:
                return False
            self.executor.spin_once(timeout_sec=0.01)
        return True

    def matched(self, player: PlayerNode, outputs: Sequence[str], timeout_s: float = 10.0) -> None:
        """Wait until the player's writer of each of ``outputs`` has matched a subscription."""
        assert self.spin_until(
            lambda: all(player.matched_subscriptions()[t] >= 1 for t in outputs), timeout_s
        ), player.matched_subscriptions()

    def play_to_end(self, player: PlayerNode, timeout_s: float) -> None:
        """Resume (parameter ``paused`` false) and spin until the playback is done."""
        gc.collect()
        gc.freeze()  # as the CLI does: no full collection stalls in the middle
        try:
            player.set_parameters([param("paused", False)])
            assert self.spin_until(player.done.done, timeout_s), player.playback.progress()
        finally:
            gc.unfreeze()


@contextmanager
def nodes() -> Iterator[Nodes]:
    context = Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    s = Nodes(context, make_executor(context))
    try:
        yield s
    finally:
        for node in reversed(s.nodes):
            s.executor.remove_node(node)
            node.destroy_node()  # type: ignore[no-untyped-call]
        s.executor.shutdown()
        try_shutdown(context=context)


def rerecord(
    source: Path, out: Path, record: Sequence[str], timeout_s: float = 30.0, **parameters: Any
) -> PlayerNode:
    """Replay ``source`` (player ``parameters``) while a RecorderNode records ``record``.

    Both on one executor: matching within one participant is immediate on both sides, so
    nothing is lost at the start. The recorder's hand-overs to its writer process run in the
    same thread and can hold the player up; the player then catches up in a burst, which must
    stay within the recorder's subscription queues: fast rates use few topics.
    """
    with nodes() as s:
        recorder = s.add(RecorderNode(context=s.context, parameter_overrides=[
            param("path", str(out)), param("topics", list(record)),
            param("derived", False),  # what was replayed, nothing derived from it
        ]))
        player = s.player(source, start_paused=True, **parameters)
        outputs = [t.output for t in player.playback.plan.topics if t.output in record]
        if topics.CLOCK in record and parameters.get("clock", True):
            outputs.append(topics.CLOCK)
        s.matched(player, outputs)
        s.play_to_end(player, timeout_s)
        drain(s.executor, recorder, quiet_s=0.3, max_s=5.0)
        recorder.close()
        return player


def padded(data: bytes) -> bytes:
    """``data`` with zero bytes up to a multiple of 4 (CDR's alignment of the payload)."""
    return data + b"\0" * (-len(data) % 4)


def last_per_log_time(messages: list[tuple[int, bytes]]) -> list[tuple[int, bytes]]:
    """The last message of each run of equal log times."""
    return [m for i, m in enumerate(messages)
            if i + 1 == len(messages) or messages[i + 1][0] != m[0]]


def assert_same_data(
    got: dict[str, list[tuple[int, bytes]]], want: dict[str, list[tuple[int, bytes]]]
) -> None:
    """Same topics, and per topic the same CDR bytes in the same order (says where not).

    Fast DDS pads a raw-published payload to a multiple of 4 bytes (a Bool's 5 bytes arrive as
    8): the bytes are compared padded so. On a keep-last-1 topic (latched) a message is
    superseded by the next one published right after it: of messages recorded with the same
    log time (a lockstep run stamps a step's messages alike) only the last must arrive, so
    those compare as "the last of each log time" when the replay missed any.
    """
    differ = {}
    for topic in sorted(set(got) | set(want)):
        a = [padded(d) for _, d in got.get(topic, [])]
        b = [padded(d) for _, d in want.get(topic, [])]
        if a != b and topics.TOPICS[topic].qos.depth == 1:
            b = [padded(d) for _, d in last_per_log_time(want[topic])]
            a = [d for d in a if d in b]
        if a != b:
            first = next((i for i, (x, y) in enumerate(zip(a, b, strict=False)) if x != y),
                         min(len(a), len(b)))
            differ[topic] = f"{len(a)} replayed, {len(b)} recorded, first difference at {first}"
    assert not differ, differ


def _own_status(message: BagMessage, path: Path) -> bool:
    """A ``/diagnostics`` message of the recorder writing ``path`` (its ready status, which
    the replay did not send)."""
    if message.topic != topics.DIAGNOSTICS:
        return False
    _, statuses = diagnostics_from_msg(deserialize(message.data, message.type))
    return all(s.name == "recorder" and s.hardware_id == str(path) for s in statuses)


def assert_replayed(
    original: Path, replayed: Path, names: Sequence[str], start_ns: int, end_ns: int, rate: float
) -> None:
    """Same bytes in the same order per topic; times = (log − start) / rate + one shift."""
    with BagReader(original) as a, BagReader(replayed) as b:
        want = by_topic(a.messages(names, start_ns=start_ns, end_ns=end_ns))
        got = by_topic(m for m in b.messages(names) if not _own_status(m, replayed))
    assert_same_data(got, want)
    # Replayed log time (the recorder's wall clock) − scheduled offset = start + latency.
    shifts = [
        got_t - (want_t - start_ns) / rate
        for t in want if len(want[t]) == len(got[t])  # (not a latched topic that lost some)
        for (want_t, _), (got_t, _) in zip(want[t], got[t], strict=True)
    ]
    shift = statistics.median(shifts)
    worst = max(abs(x - shift) for x in shifts) / S
    assert worst < TIMING_TOLERANCE_S, f"a message strayed {worst:.3f} s from its schedule"


# -- round trips --------------------------------------------------------------------------


def test_a_window_of_a_lockstep_run_replays_at_rate_1_as_recorded(
    lockstep: Path, tmp_path: Path
) -> None:
    # (not /robot_description: latched and published once at start-up, before the window, so
    # a re-recorder on this test process's domain could get it from any plant still up)
    record = [t for t in topics.TOPICS if t not in (topics.CLOCK, topics.ROBOT_DESCRIPTION)]
    player = rerecord(lockstep, tmp_path / "again.mcap", record, start_offset=2.0, duration=1.0)
    plan = player.playback.plan
    assert plan.start_ns - plan.bag_start_ns == 2 * S
    assert player.playback.stats.published > 1500  # 1 s of ≈ 1800 messages/s
    # (what the recording derived is replayed too, /hand_path, but not recorded again here)
    replayed = [name for name in plan.names if name in record]
    assert topics.HAND_PATH in plan.names
    assert_replayed(lockstep, tmp_path / "again.mcap", replayed, plan.start_ns, plan.end_ns,
                    rate=1.0)


def test_a_whole_lockstep_run_replays_at_rate_5_as_recorded(
    lockstep: Path, tmp_path: Path
) -> None:
    # Every topic but /clock (the player publishes its own): 13 loop topics at 1 kHz each.
    record = [name for name in topics.TOPICS if name != topics.CLOCK]
    player = rerecord(lockstep, tmp_path / "again.mcap", record, rate=5.0, topics=record)
    plan = player.playback.plan
    with BagReader(lockstep) as reader:
        assert player.playback.stats.published == sum(
            reader.topics[name].message_count for name in plan.names
        )
    assert_replayed(lockstep, tmp_path / "again.mcap", plan.names, plan.start_ns, plan.end_ns,
                    rate=5.0)


def test_latched_topics_are_offered_with_their_recorded_durability(synthetic: Path) -> None:
    with nodes() as s:
        player = s.player(synthetic, start_paused=True)
        qos = {t.name: t.qos for t in player.playback.plan.topics}
    assert qos[topics.SETPOINTS] == topics.topic_spec(topics.SETPOINTS).qos  # transient_local
    assert qos[topics.JOINT_STATES] == topics.topic_spec(topics.JOINT_STATES).qos


# -- /clock -------------------------------------------------------------------------------


def test_clock_is_published_from_the_log_time_instead_of_the_recorded_clock(
    synthetic: Path, tmp_path: Path
) -> None:
    rerecord(synthetic, tmp_path / "clock.mcap", [topics.CLOCK, topics.JOINT_STATES], rate=2.0)
    with BagReader(tmp_path / "clock.mcap") as reader:
        clocks = [deserialize(m.data, "rosgraph_msgs/msg/Clock").clock
                  for m in reader.messages(topics.CLOCK)]
    ns = [c.sec * S + c.nanosec for c in clocks]
    # 1 s of wall at 100 Hz; values from the window [T0, T0 + 1.995 s], never the recorded
    # /clock (log + 1000 s), never going back.
    assert len(ns) > 50
    assert all(T0 <= t <= T0 + 1_995 * MS for t in ns)
    assert ns == sorted(ns)
    assert ns[-1] == T0 + 1_995 * MS  # the last message's time once finished


def test_without_clock_the_recorded_clock_is_replayed(synthetic: Path, tmp_path: Path) -> None:
    rerecord(synthetic, tmp_path / "clock.mcap", [topics.CLOCK], rate=5.0, clock=False,
             topics=[topics.CLOCK])
    with BagReader(synthetic) as a, BagReader(tmp_path / "clock.mcap") as b:
        assert_same_data(by_topic(b.messages()), by_topic(a.messages(topics.CLOCK)))


def test_a_node_on_simulated_time_follows_the_replay(synthetic: Path) -> None:
    with nodes() as s:
        follower = s.add(Node("follower", context=s.context, parameter_overrides=[
            param("use_sim_time", True),
        ]))
        player = s.player(synthetic, start_paused=True, start_offset=1.0)
        s.matched(player, [topics.CLOCK])
        player.set_parameters([param("paused", False)])
        assert s.spin_until(lambda: follower.get_clock().now().nanoseconds >= T0 + 1_500 * MS,
                            10.0)
        assert follower.get_clock().now().nanoseconds <= T0 + 1_995 * MS


# -- selection and remapping ----------------------------------------------------------------


def test_topic_names_and_exclude_regex_choose_what_is_published(
    synthetic: Path, tmp_path: Path
) -> None:
    player = rerecord(synthetic, tmp_path / "some.mcap", SYNTHETIC_TOPICS, rate=5.0,
                      topics=[topics.JOINT_STATES, "/board/joint[0-9]/sensors"],
                      exclude=["/board/joint2/.*"])
    assert player.playback.plan.names == (topics.sensors_topic(1), topics.JOINT_STATES)
    with BagReader(tmp_path / "some.mcap") as reader:
        counts = {name: info.message_count for name, info in reader.topics.items()}
    assert counts == {topics.JOINT_STATES: 400, topics.sensors_topic(1): 400,
                      topics.sensors_topic(2): 0, topics.SETPOINTS: 0}


def test_start_offset_and_duration_replay_exactly_that_window(
    synthetic: Path, tmp_path: Path
) -> None:
    rerecord(synthetic, tmp_path / "window.mcap", [topics.JOINT_STATES], rate=2.0,
             start_offset=0.5, duration=0.25, topics=[topics.JOINT_STATES])
    assert_replayed(synthetic, tmp_path / "window.mcap", [topics.JOINT_STATES],
                    T0 + 500 * MS, T0 + 750 * MS, rate=2.0)
    with BagReader(tmp_path / "window.mcap") as reader:
        assert reader.message_count == 50  # [0.5, 0.75) s at 200 Hz


def test_a_remapped_topic_is_published_under_its_new_name_only(synthetic: Path) -> None:
    received: dict[str, list[bytes]] = {topics.JOINT_STATES: [], "/replay/joint_states": []}
    with nodes() as s:
        probe = s.add(Node("probe", context=s.context))
        qos = topics.topic_spec(topics.JOINT_STATES).qos.to_rclpy()
        for name, got in received.items():
            probe.create_subscription(JointState, name, got.append, qos, raw=True)
        player = s.player(synthetic, start_paused=True, rate=5.0, topics=[topics.JOINT_STATES],
                          remap=["/joint_states:=/replay/joint_states"])
        s.matched(player, ["/replay/joint_states"])
        s.play_to_end(player, 10.0)
        assert s.spin_until(lambda: len(received["/replay/joint_states"]) == 400, 5.0)
    with BagReader(synthetic) as reader:
        assert [padded(d) for d in received["/replay/joint_states"]] == [
            padded(m.data) for m in reader.messages(topics.JOINT_STATES)
        ]
    assert received[topics.JOINT_STATES] == []


def test_a_message_whose_cdr_does_not_decode_is_counted_and_not_republished(
    synthetic: Path, tmp_path: Path
) -> None:
    damaged = tmp_path / "damaged.mcap"
    with BagReader(synthetic) as reader, BagWriter(damaged) as bag:
        for info in reader.topics.values():
            bag.add_topic(info.name, info.type, info.offered_qos_profiles)
        for k, m in enumerate(reader.messages(topics.JOINT_STATES)):
            data = b"\x00\x01\x00\x00" + b"\xff" * 12 if k % 10 == 3 else m.data
            bag.write(m.topic, data, m.log_time, m.publish_time)
    received: list[bytes] = []
    with nodes() as s:
        probe = s.add(Node("probe", context=s.context))
        qos = topics.topic_spec(topics.JOINT_STATES).qos.to_rclpy()
        probe.create_subscription(JointState, topics.JOINT_STATES, received.append, qos, raw=True)
        player = s.player(damaged, start_paused=True, rate=5.0, topics=[topics.JOINT_STATES])
        s.matched(player, [topics.JOINT_STATES])
        s.play_to_end(player, 10.0)
        assert s.spin_until(lambda: len(received) >= 360, 5.0)
        s.executor.spin_once(timeout_sec=0.1)  # a 361st would come now
    assert len(received) == 360  # 400 recorded, 40 garbage
    assert all(deserialize_message(d, JointState).position for d in received)
    assert player.playback.stats.refused == {topics.JOINT_STATES: 40}
    assert player.playback.summary().endswith(
        "; 40 on /joint_states not published (their CDR does not decode)"
    )


def test_a_topic_with_a_live_publisher_is_reported_unless_remapped(synthetic: Path) -> None:
    with nodes() as s:
        live = s.add(Node("plant", context=s.context))
        publisher(live, topics.JOINT_STATES)
        clashing = s.player(synthetic, start_paused=True, clock=False,
                            topics=[topics.JOINT_STATES, topics.sensors_topic(1)])
        assert s.spin_until(lambda: topics.JOINT_STATES in clashing.clashing_topics, 5.0)
        remapped = s.add(PlayerNode("player2", context=s.context, parameter_overrides=[
            param("path", str(synthetic)), param("progress", False),
            param("start_paused", True), param("clock", False),
            param("topics", [topics.JOINT_STATES]),
            param("remap", ["/joint_states:=/replay/joint_states"]),
        ]))
        s.spin_until(lambda: False, 1.5)  # one periodic check (every 1 s) has run
        assert clashing.clashing_topics == {topics.JOINT_STATES}
        assert remapped.clashing_topics == set()


# -- runtime control through parameters ----------------------------------------------------


def test_pause_rate_and_seek_through_the_parameter_services(synthetic: Path) -> None:
    with nodes() as s:
        player = s.player(synthetic, topics=[topics.JOINT_STATES])
        operator = s.add(Node("operator", context=s.context))
        client = AsyncParameterClient(operator, "player")
        assert client.wait_for_services(timeout_sec=10.0)

        def set_(name: str, value: Any) -> Any:
            future = client.set_parameters([param(name, value)])
            assert s.spin_until(future.done, 5.0)
            return future.result().results[0]  # type: ignore[no-untyped-call]

        playback = player.playback
        assert s.spin_until(lambda: playback.stats.published >= 20, 10.0)
        assert set_("paused", True).successful
        held, count = playback.position_ns(), playback.stats.published
        s.spin_until(lambda: False, 0.3)  # paused: nothing moves
        assert (playback.position_ns(), playback.stats.published) == (held, count)

        assert set_("rate", 4.0).successful
        assert set_("seek_s", 1.5).successful
        assert playback.position_ns() == T0 + 1_500 * MS
        assert (playback.rate, playback.paused) == (4.0, True)
        assert set_("paused", False).successful
        assert s.spin_until(player.done.done, 10.0)
        # What was published before the pause, then [1.5, 2.0) s: 100 messages.
        assert playback.stats.published == count + 100


@pytest.mark.parametrize(
    ("name", "value", "reason"),
    [
        ("rate", 0.0, r"^Parameter rate out of range Min: 1e-06, Max: 1000000\.0, value: 0\.0$"),
        ("rate", -1.0, r"^Parameter rate out of range .* value: -1\.0$"),
        ("rate", float("inf"), r"^Parameter rate out of range .* value: inf$"),
        ("rate", float("nan"), r"^Parameter rate out of range .* value: nan$"),
        ("seek_s", 2.5, r"seek position 2\.5 s is outside .*\[0\.000, 1\.995\] s"),
        ("seek_s", -0.5, r"^Parameter seek_s out of range Min: 0\.0, Max: inf, value: -0\.5$"),
    ],
)
def test_bad_runtime_values_are_refused_with_the_reason(
    synthetic: Path, name: str, value: float, reason: str
) -> None:
    with nodes() as s:
        player = s.player(synthetic, start_paused=True)
        before = player.get_parameter(name).value
        result = player.set_parameters([param(name, value)])[0]
        assert not result.successful
        assert pytest.approx(before) == player.get_parameter(name).value
        assert (player.playback.rate, player.playback.position_ns()) == (1.0, T0)
    assert re.search(reason, result.reason), result.reason


def test_start_up_parameters_cannot_change_while_playing(synthetic: Path) -> None:
    with nodes() as s:
        player = s.player(synthetic, start_paused=True)
        result = player.set_parameters([param("topics", ["/x"])])[0]
    assert not result.successful
    assert "read-only" in result.reason


def test_a_bad_start_up_parameter_refuses_to_start(synthetic: Path) -> None:
    with nodes() as s, pytest.raises(
        ValueError, match=r"^parameter rate: -1\.0 is outside its range 1e-06\.\.1e\+06$"
    ):
        s.player(synthetic, rate=-1.0)


# -- truncated recordings -----------------------------------------------------------------


def test_a_truncated_recording_replays_what_is_readable(lockstep: Path, tmp_path: Path) -> None:
    data = lockstep.read_bytes()
    # Inside the chunks (the last one holds the last of 6 s, the summary follows it).
    cut = random.Random(560).randrange(len(data) // 3, len(data) * 4 // 5)
    truncated = tmp_path / "cut.mcap"
    truncated.write_bytes(data[:cut])
    record = [topics.JOINT_STATES, topics.MOTOR_VOLTS]
    player = rerecord(truncated, tmp_path / "again.mcap", record, rate=4.0, topics=record)
    assert player.reader.truncated
    with BagReader(truncated) as reader:
        readable = by_topic(reader.messages(record))
    with BagReader(tmp_path / "again.mcap") as again:
        replayed = by_topic(again.messages(record))
    assert 0 < len(readable[topics.JOINT_STATES]) < 1201
    assert_same_data(replayed, readable)


# -- the command line -----------------------------------------------------------------------


def test_puma_replay_plays_to_the_end_and_exits_0(
    synthetic: Path, capfd: pytest.CaptureFixture[str]
) -> None:
    code = puma(["replay", str(synthetic), "--rate", "10", "--no-progress",
                 "--topics", "/joint_states"])
    assert code == 0
    assert capfd.readouterr().out.startswith(
        f"{synthetic}: published 400 messages on 1 topics; "
    )


def test_puma_replay_of_a_truncated_file_says_so_and_exits_0(
    synthetic: Path, tmp_path: Path, capfd: pytest.CaptureFixture[str]
) -> None:
    data = synthetic.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) * 3 // 4])
    with BagReader(cut) as reader:
        readable = sum(1 for _ in reader.messages(topics.JOINT_STATES))
    code = puma(["replay", str(cut), "--rate", "20", "--no-progress", "--topics",
                 "/joint_states"])
    out, err = capfd.readouterr()
    assert code == 0
    assert "is truncated" in err and "Replaying what is readable" in err
    assert f"published {readable} messages" in out


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--rate", "0"], "argument -r/--rate: must be > 0, got '0'"),
        (["--start-offset", "-1"], "start_offset -1.0 s must be >= 0"),
        (["--start-offset", "5"], "start_offset 5.0 s is beyond the end of the recording"),
        (["--remap", "/nope:=/x"], "remap /nope:=/x: /nope is not a topic of the recording"),
        (["--topics", "/nothing"], "no topic to replay"),
    ],
)
def test_puma_replay_refuses_bad_options_with_one_line_and_exit_2(
    synthetic: Path, capfd: pytest.CaptureFixture[str], argv: list[str], message: str
) -> None:
    assert puma(["replay", str(synthetic), *argv]) == 2
    err = capfd.readouterr().err
    assert message in err and err.count("\n") == 1


def test_puma_replay_of_a_file_that_is_not_mcap_exits_2(
    tmp_path: Path, capfd: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "notes.mcap"
    path.write_text("not a recording\n")
    assert puma(["replay", str(path)]) == 2
    err = capfd.readouterr().err
    assert "is not an MCAP file" in err and err.count("\n") == 1
    assert puma(["replay", str(tmp_path / "missing.mcap")]) == 2
    assert "does not exist" in capfd.readouterr().err


def _wait_for_line(process: subprocess.Popen[bytes], needle: bytes, timeout_s: float) -> bytes:
    """Read the child's stderr until a line holds ``needle`` (or the deadline); all read."""
    assert process.stderr is not None
    seen = b""
    deadline = time.monotonic() + timeout_s
    with selectors.DefaultSelector() as selector:
        selector.register(process.stderr, selectors.EVENT_READ)
        while needle not in seen and time.monotonic() < deadline:
            if selector.select(timeout=0.1):
                chunk = os.read(process.stderr.fileno(), 4096)
                if not chunk:
                    break
                seen += chunk
    return seen


def test_ctrl_c_stops_a_looping_puma_replay_with_exit_130(synthetic: Path) -> None:
    process = subprocess.Popen(
        [str(BIN / "puma"), "replay", str(synthetic), "--loop", "--rate", "4"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE,
    )
    try:
        seen = _wait_for_line(process, b"  playing  ", 30.0)  # the progress line, once a second
        assert b"  playing  " in seen, seen.decode(errors="replace")
        process.send_signal(signal.SIGINT)
        _, err = process.communicate(timeout=15.0)
    finally:
        if process.poll() is None:
            process.kill()
            process.wait(timeout=5.0)
    assert process.returncode == 130, (seen + err).decode(errors="replace")
    assert b"interrupted: published" in err


def test_the_puma_player_console_script_plays_a_file_and_exits_0(synthetic: Path) -> None:
    result = subprocess.run(
        [str(BIN / "puma_player"), "--ros-args", "-p", f"path:={synthetic}",
         "-p", "rate:=10.0", "-p", "progress:=false"],
        capture_output=True, timeout=60.0, check=False,
    )
    assert result.returncode == 0, result.stderr.decode(errors="replace")
    assert b"published 1201 messages on 4 topics" in result.stderr
