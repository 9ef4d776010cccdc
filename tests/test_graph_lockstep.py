"""The node graph in simulated time (lockstep), composed in the test process.

The proof that no sample is stale, lost or reordered: every recorded joint angle equals the
offline loop's (same law objects, codecs and board emulation, no ROS), and two graph runs
record the same messages.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from graph_harness import composed_graph
from puma_analysis.recording import read_run
from puma_bag import BagReader
from puma_bringup.graph import describe_graph
from puma_bringup.launcher import Outcome, run_composed
from puma_bringup.offline import run_offline
from puma_bringup.options import RunOptions, plan_run
from puma_dsp.laws import law_names
from puma_msgs_py import topics
from puma_msgs_py.codecs.wire import joint_state_from_cdr, stamp_from_cdr

pytestmark = pytest.mark.ros

LOOP_TOPICS = sorted(topics.STEP_TOPICS)


def _graph_run(options: RunOptions, path: Path) -> None:
    plan = plan_run(options)
    result = run_composed(describe_graph(plan, path), timeout_s=90.0, sim=True)
    assert result.outcome is Outcome.OK, result.reason


GRAPH_CASES = [
    *((law, False) for law in law_names()),  # every registered law, counters preset
    ("pd", True),  # and with the startup homing
    ("pid", True),
]


@pytest.mark.parametrize(
    ("law", "homing"), GRAPH_CASES,
    ids=[f"{law}-{'homing' if homing else 'preset'}" for law, homing in GRAPH_CASES],
)
def test_lockstep_graph_reproduces_the_offline_loop(law: str, homing: bool, tmp_path: Path) -> None:
    options = RunOptions(law=law, homing=homing)
    path = tmp_path / "run.mcap"
    _graph_run(options, path)
    recorded = read_run(path)
    offline = run_offline(options)
    # One /joint_states per step k = 0 … last_step, stamped k·h, nothing missing or repeated.
    expected_stamps = np.arange(offline.plan.last_step + 1) * offline.plan.h_ns
    np.testing.assert_array_equal(recorded.stamp_ns, expected_stamps)
    np.testing.assert_allclose(recorded.q, offline.q, rtol=0.0, atol=1e-9)


def test_steps_the_plant_repeats_change_neither_the_loop_nor_the_recording(
    tmp_path: Path,
) -> None:
    # A retry period far below the plant's 10 ms watch: each watch tick finds a step waiting
    # and publishes it again. Board, DSPs and recorder answer or drop each repeat.
    options = RunOptions(law="pid")
    path = tmp_path / "run.mcap"
    specs = describe_graph(plan_run(options), path)
    next(s for s in specs if s.name == "plant").parameters["retry_period_s"] = 1e-6
    with composed_graph(specs, [topics.JOINT_STATES]) as graph:
        states = graph.probe.messages[topics.JOINT_STATES]
        last = plan_run(options).last_step
        assert graph.spin_until(lambda: len(states) == last + 1, timeout_s=90.0)
        graph.spin_until(lambda: False, timeout_s=0.3)  # the recorder's last messages
        repeats = graph.nodes["plant"].repeats
    assert repeats > 0
    offline = run_offline(options)
    recorded = read_run(path)
    np.testing.assert_array_equal(
        recorded.stamp_ns, np.arange(offline.plan.last_step + 1) * offline.plan.h_ns)
    np.testing.assert_allclose(recorded.q, offline.q, rtol=0.0, atol=1e-9)


def test_lockstep_graph_adds_the_payload_at_the_same_step_as_the_offline_loop(
    tmp_path: Path,
) -> None:
    # The payload scenario: 2.5 kg at the wrist centre from t = 3 s (step 600) on.
    options = RunOptions(scenario="payload", law="pid")
    path = tmp_path / "payload.mcap"
    _graph_run(options, path)
    offline = run_offline(options)
    np.testing.assert_allclose(read_run(path).q, offline.q, rtol=0.0, atol=1e-9)
    without = run_offline(RunOptions(scenario="standard", law="pid"))
    # Identical up to step 600, where the mass is added before integrating to 601.
    np.testing.assert_array_equal(offline.q[:601], without.q[:601])
    assert np.abs(offline.q[602:] - without.q[602:]).max() > 1e-6


def _loop_messages(path: Path) -> dict[str, list[bytes]]:
    with BagReader(path) as bag:
        out: dict[str, list[bytes]] = {name: [] for name in LOOP_TOPICS}
        for message in bag.messages(LOOP_TOPICS):
            out[message.topic].append(message.data)
    return out


def test_two_lockstep_runs_record_the_same_loop_messages(tmp_path: Path) -> None:
    first, second = tmp_path / "a.mcap", tmp_path / "b.mcap"
    _graph_run(RunOptions(law="pid"), first)
    _graph_run(RunOptions(law="pid"), second)
    a, b = _loop_messages(first), _loop_messages(second)
    for name in LOOP_TOPICS:
        # 6 s at h = 5 ms: steps 0 … 1200, one message of each loop topic per step; /clock
        # on every 4th (50 Hz): steps 0, 4, …, 1200.
        assert len(a[name]) == (301 if name == topics.CLOCK else 1201), name
        assert a[name] == b[name], f"{name} differs between two runs"


def _stamp_ns(topic: str, data: bytes) -> int:
    return stamp_from_cdr(data) if topic == topics.CLOCK else joint_state_from_cdr(data).stamp_ns


def test_every_loop_message_is_logged_at_its_own_step(tmp_path: Path) -> None:
    # The lockstep recorder logs a step topic's message at its stamp (k·h), whichever
    # /clock it received last (tests/test_recorder_node.py).
    path = tmp_path / "run.mcap"
    _graph_run(RunOptions(law="pid"), path)
    with BagReader(path) as bag:
        off = [(m.topic, m.log_time) for m in bag.messages(LOOP_TOPICS)
               if m.log_time != _stamp_ns(m.topic, m.data)]
    assert off == []


def test_in_lockstep_only_the_upper_level_and_the_recorder_take_the_clock(
    tmp_path: Path,
) -> None:
    # The DSPs and the board answer the stamped message of each step; they need no /clock.
    specs = describe_graph(plan_run(RunOptions()), tmp_path / "run.mcap")
    with composed_graph(specs, []) as graph:
        plant = graph.nodes["plant"]
        assert plant.count_subscribers(topics.CLOCK) == 2
        names = {info.node_name for info in plant.get_subscriptions_info_by_topic(topics.CLOCK)}
        assert names == {"upper", "recorder"}
