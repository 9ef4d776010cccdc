"""The lockstep recorder's log time (a step message at its own step, anything else at the
latest ``/clock``, whatever order the two arrive in), its ready status, and a recording that
stops without stopping the node."""

from __future__ import annotations

import functools
import os
import signal
from pathlib import Path

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node

from graph_harness import node_set
from puma_bag import BagReader
from puma_bringup.nodes.recorder import RecorderNode
from puma_msgs_py import topics
from puma_msgs_py.codecs.diagnostics import ERROR, Status, diagnostics_from_msg
from puma_msgs_py.codecs.messages import joint_states_to_cdr
from puma_msgs_py.codecs.wire import clock_to_cdr
from puma_runtime.node import publisher, subscription

pytestmark = pytest.mark.ros

H_NS = 5_000_000  # h = 5 ms


def _has_written(recorder: RecorderNode, count: int) -> bool:
    return bool(recorder.message_count == count)


def test_a_step_message_is_logged_at_its_stamp_even_before_its_clock(tmp_path: Path) -> None:
    # /clock says step 0 when the state of step 1 and then a diagnostics array arrive: the
    # state is logged at its own stamp (1·h), the diagnostics at the latest /clock (0).
    path = tmp_path / "run.mcap"
    with node_set() as graph:
        recorder = graph.add(RecorderNode, path=str(path), lockstep=True,
                             topics=[topics.CLOCK, topics.JOINT_STATES, topics.DIAGNOSTICS])
        operator = graph.operator()
        sent = [(publisher(operator, name), data) for name, data in (
            (topics.CLOCK, clock_to_cdr(0)),
            (topics.JOINT_STATES, joint_states_to_cdr(H_NS, [0.0] * 3, [0.0] * 3, [0.0] * 3)),
            (topics.DIAGNOSTICS, DiagnosticArray()),
        )]
        for pub, _ in sent:
            graph.link(pub, recorder)
        for count, (pub, data) in enumerate(sent, start=1):  # one at a time, in this order
            pub.publish(data)
            assert graph.spin(5.0, functools.partial(_has_written, recorder, count))
        recorder.close()
    with BagReader(path) as bag:
        logged = {m.topic: m.log_time for m in bag.messages()}
    # The transforms derived from the state are written at the state's log time.
    assert logged == {topics.CLOCK: 0, topics.JOINT_STATES: H_NS, topics.DIAGNOSTICS: 0,
                      topics.TF_STATIC: H_NS, topics.TF: H_NS}


def _recorder_ready(statuses: list[Status]) -> list[str]:
    return [s.values["ready"] for s in statuses if s.name == "recorder"]


def test_the_recorder_says_ready_once_every_loop_publisher_has_matched(tmp_path: Path) -> None:
    # Roles plant + recorder: of the loop topics only /clock and /joint_states have an
    # expected publisher (the plant's), and /diagnostics one expected subscriber besides the
    # recorder's own (none: no upper). Until a node named plant publishes both, it is not ready
    # (its 1-s status says so); once both have matched on its side it says so at once.
    with node_set() as graph:
        graph.add(RecorderNode, path=str(tmp_path / "run.mcap"), lockstep=True,
                  roles=["plant", "recorder"])
        operator = graph.operator()
        statuses: list[Status] = []
        subscription(operator, topics.DIAGNOSTICS,
                     lambda msg: statuses.extend(diagnostics_from_msg(msg)[1]))
        assert graph.spin(5.0, lambda: bool(_recorder_ready(statuses)))
        assert _recorder_ready(statuses) == ["False"]
        waiting = next(s.message for s in statuses if s.name == "recorder")
        assert waiting.startswith("waiting for discovery: ")
        assert set(waiting.removeprefix("waiting for discovery: ").split(", ")) == {
            "/clock 0 of 1 publishers (no plant)", "/joint_states 0 of 1 publishers (no plant)"
        }
        plant = graph.add(Node, "plant")  # a stand-in: only a node of the role's name counts
        publishers = [publisher(plant, name) for name in (topics.CLOCK, topics.JOINT_STATES)]
        assert graph.spin(5.0, lambda: "True" in _recorder_ready(statuses))
        assert all(p.get_subscription_count() >= 1 for p in publishers)


def test_a_dead_writer_process_stops_the_recording_reported_and_the_node_goes_on(
    tmp_path: Path,
) -> None:
    # The writer process (its pid in the recorder's status) is killed: the next hand-over
    # (every 0.1 s of queue or 0.5 s) finds it gone; the node reports ERROR, naming it, and
    # keeps answering; closing does not raise into the caller.
    with node_set() as graph:
        recorder = graph.add(RecorderNode, path=str(tmp_path / "run.mcap"),
                             roles=["plant", "recorder"])
        operator = graph.operator()
        statuses: list[Status] = []
        subscription(operator, topics.DIAGNOSTICS,
                     lambda msg: statuses.extend(diagnostics_from_msg(msg)[1]))
        assert graph.spin(5.0, lambda: any(s.name == "recorder" for s in statuses))
        pid = int(next(s for s in statuses if s.name == "recorder").values["writer_pid"])
        os.kill(pid, signal.SIGKILL)
        states = publisher(operator, topics.JOINT_STATES)
        graph.link(states, recorder)
        states.publish(joint_states_to_cdr(H_NS, [0.0] * 3, [0.0] * 3, [0.0] * 3))
        assert graph.spin(5.0, lambda: any(s.level == ERROR for s in statuses))
        failed = next(s for s in statuses if s.level == ERROR)
        assert failed.message.startswith(f"recording stopped: the writer process (pid {pid}) of ")
        assert "exited with code -9" in failed.message
        count = len(statuses)
        assert graph.spin(5.0, lambda: len(statuses) > count)  # still reporting, every second
        recorder.close()


@pytest.mark.parametrize(("where", "sentence"), [
    ("{d}/taken.mcap", "recorder parameter path: {d}/taken.mcap exists already, not overwriting."),
    ("/proc/puma/run.mcap",
     "recorder parameter path: /proc/puma/run.mcap: cannot write in /proc/puma (No such file or "
     "directory)"),
])
def test_a_path_that_cannot_be_recorded_to_refuses_to_start_naming_it(
    tmp_path: Path, where: str, sentence: str
) -> None:
    (tmp_path / "taken.mcap").write_bytes(b"")
    with node_set() as graph, pytest.raises(ValueError) as refused:
        graph.add(RecorderNode, path=where.format(d=tmp_path))
    assert str(refused.value) == sentence.format(d=tmp_path)
