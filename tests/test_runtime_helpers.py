"""Node-support helpers of the loop nodes: the log throttle, the readiness latch, priority,
spinning."""

from __future__ import annotations

import ast
import os
import subprocess
import sys

import pytest

from graph_harness import node_set
from puma_runtime.node import (
    Matched,
    Throttle,
    once_when,
    spin_for,
)
from puma_runtime.realtime import check_priority, realtime_priority


def test_a_key_passes_once_per_period_and_keys_are_independent() -> None:
    throttle = Throttle(period_s=3600.0)  # an hour: nothing passes twice within this test
    assert throttle.ready("overrun")
    assert not throttle.ready("overrun")
    assert throttle.ready("fault")  # another key has its own period


def test_a_zero_period_lets_every_call_through() -> None:
    throttle = Throttle(period_s=0.0)
    assert all(throttle.ready("overrun") for _ in range(3))


class _Info:
    def __init__(self, node_name: str) -> None:
        self.node_name = node_name


class _FakeGraph:
    """Who is on each topic, by node name (what a node's graph cache answers)."""

    def __init__(self) -> None:
        self.subscribers: dict[str, list[str]] = {}
        self.publishers: dict[str, list[str]] = {}

    def get_subscriptions_info_by_topic(self, topic: str) -> list[_Info]:
        return [_Info(name) for name in self.subscribers.get(topic, [])]

    def get_publishers_info_by_topic(self, topic: str) -> list[_Info]:
        return [_Info(name) for name in self.publishers.get(topic, [])]

    def resolve_topic_name(self, topic: str) -> str:
        return topic if topic.startswith("/") else f"/{topic}"  # the root namespace


class _FakePublisher:
    def __init__(self) -> None:
        self.subscriptions = 0
        self.asked = 0

    def get_subscription_count(self) -> int:
        self.asked += 1
        return self.subscriptions


class _FakeSubscription:
    def __init__(self) -> None:
        self.publishers = 0

    def get_publisher_count(self) -> int:
        return self.publishers


def test_matched_waits_for_every_expected_subscriber_then_stays_true() -> None:
    # /joint_states: board and recorder subscribe; with both roles present both are expected.
    graph, pub = _FakeGraph(), _FakePublisher()
    matched = Matched(graph, [(pub, "/joint_states")], ["plant", "board", "recorder"])
    graph.subscribers["/joint_states"] = ["board"]
    pub.subscriptions = 1
    assert not matched()
    graph.subscribers["/joint_states"] = ["board", "recorder"]
    assert not matched()  # discovered, not yet matched by the publisher
    pub.subscriptions = 2
    assert matched()
    pub.subscriptions = 0  # latched: the publisher is not asked again
    asked = pub.asked
    assert matched() and pub.asked == asked


def test_an_outside_subscriber_never_stands_in_for_a_missing_role() -> None:
    # A user's `ros2 topic echo /joint_states` is matched; the recorder the run expects is not.
    graph, pub = _FakeGraph(), _FakePublisher()
    matched = Matched(graph, [(pub, "/joint_states")], ["plant", "board", "recorder"])
    graph.subscribers["/joint_states"] = ["board", "_ros2cli_echo"]
    pub.subscriptions = 2
    assert not matched()
    assert matched.waiting() == (
        "waiting for discovery: /joint_states 1 of 2 subscribers (no recorder)"
    )
    graph.subscribers["/joint_states"].append("recorder")
    assert matched.waiting() == "waiting for discovery: /joint_states 2 of 3 subscribers matched"
    pub.subscriptions = 3
    assert matched()


def test_roles_outside_the_run_are_not_waited_for() -> None:
    # Without a recorder among the roles, the board alone is expected on /joint_states.
    graph, pub = _FakeGraph(), _FakePublisher()
    matched = Matched(graph, [(pub, "/joint_states")], ["plant", "board"])
    graph.subscribers["/joint_states"] = ["board"]
    pub.subscriptions = 1
    assert matched()


def test_matched_also_waits_for_its_readers_to_match_every_expected_publisher() -> None:
    # /plant/motor_volts: the board publishes. Its writer sees the plant's reader first; the
    # plant's own side of discovery, which best effort needs, may match it later.
    graph, pub, sub = _FakeGraph(), _FakePublisher(), _FakeSubscription()
    matched = Matched(
        graph, [(pub, "/joint_states")], ["plant", "board"], [(sub, "/plant/motor_volts")]
    )
    graph.subscribers["/joint_states"] = ["board"]
    graph.publishers["/plant/motor_volts"] = ["board"]
    pub.subscriptions = 1
    assert not matched()
    sub.publishers = 1
    assert matched()


def test_matched_says_which_endpoints_still_wait_and_nothing_once_matched() -> None:
    # Roles plant, board, recorder: /joint_states expects board and recorder, and
    # /plant/motor_volts the board's publisher; only the board's subscription is there.
    graph, pub, sub = _FakeGraph(), _FakePublisher(), _FakeSubscription()
    roles = ["plant", "board", "recorder"]
    matched = Matched(graph, [(pub, "/joint_states")], roles, [(sub, "/plant/motor_volts")])
    graph.subscribers["/joint_states"] = ["board"]
    pub.subscriptions = 1
    assert matched.waiting() == (
        "waiting for discovery: /joint_states 1 of 2 subscribers (no recorder), "
        "/plant/motor_volts 0 of 1 publishers (no board)"
    )
    graph.subscribers["/joint_states"].append("recorder")
    pub.subscriptions = 2
    graph.publishers["/plant/motor_volts"] = ["board"]
    assert matched.waiting() == (
        "waiting for discovery: /plant/motor_volts 0 of 1 publishers matched"
    )
    sub.publishers = 1
    assert matched.waiting() == ""
    assert matched()


def test_a_priority_outside_sched_fifo_is_refused_naming_it() -> None:
    assert realtime_priority(0) == "thread_priority 0 is not 1..99 (SCHED_FIFO)"
    assert realtime_priority(100) == "thread_priority 100 is not 1..99 (SCHED_FIFO)"


_PRIORITY_PROBE = """
import os, sys, threading
from puma_runtime.realtime import realtime_priority
stop = threading.Event()
before = threading.Thread(target=stop.wait)  # a DDS thread's stand-in: started before
before.start()
refused = realtime_priority(10, every_thread=sys.argv[1] == "every")
after = threading.Thread(target=stop.wait)  # an executor thread's stand-in: started after
after.start()
print(repr(refused))
print([os.sched_getscheduler(t.native_id) for t in (threading.main_thread(), before, after)])
stop.set()
"""
FIFO, OTHER = os.SCHED_FIFO, os.SCHED_OTHER


@pytest.mark.parametrize(("scope", "expected"), [
    # the caller and the threads it starts afterwards; not the threads already running
    ("calling", [FIFO, OTHER, FIFO]),
    # every thread: those already running too (a lockstep loop process's DDS threads)
    ("every", [FIFO, FIFO, FIFO]),
])
def test_realtime_priority_puts_threads_under_sched_fifo_or_says_why_not(
    scope: str, expected: list[int]
) -> None:
    # In a child process: this test process keeps its ordinary scheduling.
    out = subprocess.run([sys.executable, "-c", _PRIORITY_PROBE, scope], capture_output=True,
                         text=True, timeout=60, check=True).stdout.splitlines()
    refused, policies = ast.literal_eval(out[0]), ast.literal_eval(out[1])
    if refused:  # an unprivileged host: the sentence says what to grant, nothing changed
        assert "CAP_SYS_NICE" in refused and policies == [OTHER] * 3
    else:
        assert policies == expected


_REFUSAL_PROBE = """
import os
from puma_runtime.realtime import realtime_refusal
print(repr(realtime_refusal(10)))
print(os.sched_getscheduler(0))
"""


def test_realtime_refusal_asks_the_host_on_a_thread_of_its_own() -> None:
    # The answer is the one realtime_priority gives; the caller's scheduling is unchanged.
    out = subprocess.run([sys.executable, "-c", _REFUSAL_PROBE], capture_output=True,
                         text=True, timeout=60, check=True).stdout.splitlines()
    refused, caller = ast.literal_eval(out[0]), int(out[1])
    assert caller == OTHER
    assert refused == "" or "CAP_SYS_NICE" in refused


@pytest.mark.parametrize("bad", [-1, 100, True, 50.0, "50"])
def test_a_priority_parameter_outside_0_to_99_is_refused_naming_the_parameter(
    bad: object,
) -> None:
    with pytest.raises(ValueError, match=rf"parameter lockstep_priority: {bad!r} is not a "):
        check_priority("lockstep_priority", bad)


def test_priority_0_means_off_and_1_to_99_pass() -> None:
    assert [check_priority("p", p) for p in (0, 1, 99)] == [0, 1, 99]


@pytest.mark.ros
def test_spin_for_runs_every_callback_that_comes_due_not_just_one() -> None:
    # A 2 ms timer over 0.5 s comes due ≈ 250 times; spin_once would run one callback.
    with node_set() as graph:
        ticks: list[int] = []
        graph.operator().create_timer(0.002, lambda: ticks.append(1))
        spin_for(graph.executor, 0.5)
    assert len(ticks) >= 2


@pytest.mark.ros
def test_once_when_acts_once_even_if_a_queued_expiry_runs_after_it_acted() -> None:
    # The EventsExecutor can run an expiry queued before the timer was destroyed: calling the
    # check twice stands in for that. Not ready: nothing; ready: the action, once.
    with node_set() as graph:
        node = graph.operator()
        ready: list[bool] = []
        acted: list[int] = []
        before = set(node.timers)
        once_when(node, lambda: bool(ready), lambda: acted.append(1), 10.0)
        (timer,) = set(node.timers) - before
        timer.callback()
        assert acted == []
        ready.append(True)
        timer.callback()
        timer.callback()
    assert acted == [1]
