"""The arm as an open robot: nodes from their entry points, ``puma bringup``, the harness.

The entry-point test starts the six console scripts as a user would, each in its own process
with its default parameters (wall time), and commands the arm from this process's own node.
The bringup test runs ``puma bringup`` and stops it with Ctrl-C. The harness test is the
example integration test's pattern with the harness's guarantees pinned.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

from puma_bag import BagReader
from puma_bringup.arm import ArmOptions
from puma_bringup.harness import running_arm
from puma_bringup.options import RunOptionsError
from puma_msgs_py import topics
from puma_msgs_py.codecs.diagnostics import status_from_msg
from puma_msgs_py.codecs.messages import joint_state_from_msg, trajectory_to_msg
from puma_msgs_py.qos import QosSpec
from puma_runtime.node import publisher, subscription
from puma_runtime.shm import zombie_segments

pytestmark = pytest.mark.ros

BIN = Path(sys.executable).parent
ENTRY_POINTS = [
    ["puma_plant"], ["puma_board"], ["puma_upper"],
    *(["puma_dsp", "--ros-args", "-p", f"joint:={j}"] for j in topics.JOINTS),
]
TARGET = [0.3, -0.4, 0.5]  # rad


def _values(msg: Any) -> dict[str, str]:
    status = status_from_msg(msg)
    return {**status.values, "message": status.message}


class User(Node):
    """A user's node: the arm's position, the upper level's statuses, goals."""

    def __init__(self, context: Context) -> None:
        super().__init__("user", context=context)
        self.position: list[float] = []
        self.statuses: list[dict[str, str]] = []
        self.goals = publisher(self, topics.GOAL)
        subscription(self, topics.JOINT_STATES, self._on_state)
        every = QosSpec(reliability="reliable", durability="transient_local", depth=100)
        self.create_subscription(
            topics.topic_spec(topics.STATUS).msg_class(), topics.STATUS,
            lambda msg: self.statuses.append(_values(msg)), every.to_rclpy(),
        )

    def _on_state(self, msg: Any) -> None:
        self.position = joint_state_from_msg(msg, topics.JOINT_NAMES).position.tolist()

    def outcomes(self) -> list[str]:
        return [s["outcome"] for s in self.statuses if s["outcome"]]

    def release(self, executor: SingleThreadedExecutor) -> bool:
        """Call /upper/release; True once it answered success."""
        client = self.create_client(topics.SERVICES[topics.RELEASE].srv_class(), topics.RELEASE)
        if not spin_until(executor, client.service_is_ready, 10.0):
            return False
        future = client.call_async(client.srv_type.Request())  # type: ignore[attr-defined]
        answered = spin_until(executor, future.done, 10.0)
        return answered and bool(future.result().success)  # type: ignore[no-untyped-call]


@pytest.fixture
def user() -> Iterator[tuple[User, SingleThreadedExecutor]]:
    context = Context()
    rclpy.init(context=context)
    executor = SingleThreadedExecutor(context=context)
    node = User(context)
    executor.add_node(node)
    try:
        yield node, executor
    finally:
        executor.remove_node(node)
        node.destroy_node()  # type: ignore[no-untyped-call]
        executor.shutdown()
        rclpy.shutdown(context=context)


def spin_until(executor: SingleThreadedExecutor, done: Any, timeout_s: float) -> bool:
    deadline = time.monotonic() + timeout_s
    while not done() and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)
    return bool(done())


def stop(processes: list[subprocess.Popen[bytes]]) -> list[int | None]:
    """SIGINT every process, then SIGKILL what is left after 10 s; the exit codes."""
    for process in processes:
        process.send_signal(signal.SIGINT)
    deadline = time.monotonic() + 10.0
    for process in processes:
        try:
            process.wait(timeout=max(0.1, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait(timeout=5.0)
    return [process.returncode for process in processes]


def test_the_six_entry_points_with_their_defaults_are_an_arm_that_takes_a_goal(
    user: tuple[User, SingleThreadedExecutor], tmp_path: Path,
) -> None:
    node, executor = user  # up first: its discovery is over before the arm's loop runs
    logs = [(tmp_path / f"{i}.log").open("wb") for i in range(len(ENTRY_POINTS))]
    processes = [
        subprocess.Popen([str(BIN / command[0]), *command[1:]], stdout=log,
                         stderr=subprocess.STDOUT, env=os.environ.copy())
        for command, log in zip(ENTRY_POINTS, logs, strict=True)
    ]
    try:
        # ready: every DSP listens, the brakes are off, the arm holds (and publishes its state)
        assert spin_until(executor, lambda: any(s["state"] == "ready" for s in node.statuses)
                          and len(node.position) == 3, 60.0)
        np.testing.assert_allclose(node.position, [0.0, 0.0, 0.0], atol=0.02)  # gravity's sag

        def said() -> list[str]:
            logs = [line for path in sorted(tmp_path.glob("*.log"))
                    for line in path.read_text().splitlines() if "[INFO]" not in line]
            return [s["message"] for s in node.statuses] + logs

        # A transport stall of the host can trip the card's 15 ms watchdog in wall time (see
        # docs/performance.md); the operator's answer is /upper/release and the goal again
        # (a loaded shared host has tripped it twice in a row).
        for _attempt in range(3):
            seen = len(node.outcomes())
            node.goals.publish(trajectory_to_msg(
                0, topics.JOINT_NAMES, [0.0, 2.0], [list(node.position), TARGET]))
            assert spin_until(executor, lambda n=seen: len(node.outcomes()) > n, 10.0), said()
            if node.outcomes()[seen] == "accepted":
                assert spin_until(executor, lambda n=seen: len(node.outcomes()) > n + 1, 20.0)
                if node.outcomes()[seen + 1] == "done":
                    break
            last = node.statuses[-1]["message"]
            assert "brakes are applied" in last or "aborted" in last, said()
            assert node.release(executor), said()
        assert node.outcomes()[-2:] == ["accepted", "done"], said()
        np.testing.assert_allclose(node.position, TARGET, atol=0.01)
    finally:
        codes = stop(processes)
        for log in logs:
            log.close()
    assert codes == [0] * len(processes), [p.read_text() for p in tmp_path.glob("*.log")]
    for log_file in tmp_path.glob("*.log"):
        assert "Traceback" not in log_file.read_text(), log_file.read_text()


@pytest.mark.parametrize("mode", [[], ["--composed"]], ids=["processes", "composed"])
def test_ctrl_c_of_puma_bringup_finishes_the_recording_and_leaves_nothing(
    tmp_path: Path, mode: list[str],
) -> None:
    started_s = time.time()
    temp = Path(tempfile.gettempdir())
    before = set(temp.glob("puma-bringup-*"))
    record = tmp_path / "arm.mcap"
    process = subprocess.Popen(
        [str(BIN / "puma"), "bringup", "--clock", "sim", "--record", str(record), *mode],
        stderr=subprocess.PIPE, text=True, env=os.environ.copy(),
    )
    lines: list[str] = []
    assert process.stderr is not None
    for line in process.stderr:  # ends when the process does: bounded by pytest's timeout
        lines.append(line)
        if "the arm is ready" in line:
            break
    assert any("the arm is ready" in line for line in lines), lines
    time.sleep(1.0)  # a second of holding in simulated time
    process.send_signal(signal.SIGINT)
    _, rest = process.communicate(timeout=60)
    assert process.returncode == 0, rest
    assert rest.strip().endswith(f"stopped; recording: {record}")
    assert "Traceback" not in "".join(lines) + rest
    with BagReader(record) as reader:
        assert not reader.truncated
        assert reader.message_count > 0
    assert set(temp.glob("puma-bringup-*")) == before
    assert zombie_segments(since_s=started_s) == []
    found = subprocess.run(["pgrep", "-f", "puma_bringup.forkserver"],  # its nodes' command line
                           capture_output=True, text=True, check=False)
    assert found.stdout.strip() == ""


def test_the_harness_brings_the_arm_up_holding_in_simulated_time() -> None:
    with running_arm(start_q=(0.2, -0.1, 0.3)) as arm:
        start = arm.time_s
        arm.advance(0.5)
        assert arm.time_s >= start + 0.5
        # holding, after the sag under gravity as the brakes release (joint 2: a few mrad)
        np.testing.assert_allclose(arm.position, [0.2, -0.1, 0.3], atol=0.01)


@pytest.mark.parametrize(("options", "sentence"), [
    ({"clock": "lunar"}, "unknown clock 'lunar'; valid: sim, wall"),
    ({"rate": -1.0}, "rate -1.0 must be a finite number >= 0"),
    ({"start_tolerance": float("nan")}, "start tolerance nan must be a finite number >= 0"),
    ({"start_q": (0.0, 1.0, 0.0)}, "start position of joint 2 is 1.0 rad, outside its range"),
    ({"law": "magic"}, "unknown law 'magic'"),
    ({"watchdog_periods": 0}, "watchdog periods 0 must be >= 1"),
])
def test_bad_arm_options_are_refused_naming_them(options: dict[str, Any], sentence: str) -> None:
    with pytest.raises(RunOptionsError, match=sentence.replace("(", r"\(").replace(")", r"\)")):
        ArmOptions(**options)


def _goal_of(arm: Any, node: Node, namespace: str, target: list[float]) -> list[str]:
    """Publish a 1-s goal to the arm of ``namespace`` from ``node``; its outcomes, live."""
    outcomes: list[str] = []
    every = QosSpec(reliability="reliable", durability="transient_local", depth=100)
    node.create_subscription(
        topics.topic_spec(topics.STATUS).msg_class(), f"/{namespace}{topics.STATUS}",
        lambda msg: outcomes.extend([o] if (o := status_from_msg(msg).values["outcome"]) else []),
        every.to_rclpy(),
    )
    goals = node.create_publisher(topics.topic_spec(topics.GOAL).msg_class(),
                                  f"/{namespace}{topics.GOAL}", 10)
    assert arm.spin_until(lambda: goals.get_subscription_count() > 0)
    goals.publish(trajectory_to_msg(0, topics.JOINT_NAMES, [0.0, 1.0],
                                    [arm.position.tolist(), target]))
    assert arm.spin_until(lambda: "accepted" in outcomes), outcomes
    return outcomes


def test_two_namespaced_arms_on_one_domain_each_take_their_own_goal() -> None:
    with running_arm(namespace="arm1") as arm1, running_arm(namespace="arm2") as arm2:
        got1 = _goal_of(arm1, arm1.node("user1"), "arm1", [0.2, -0.2, 0.2])
        got2 = _goal_of(arm2, arm2.node("user2"), "arm2", [-0.3, -0.5, 0.4])
        arm1.advance(3.5)
        arm2.advance(3.5)
        assert (got1, got2) == (["accepted", "done"], ["accepted", "done"])
        np.testing.assert_allclose(arm1.position, [0.2, -0.2, 0.2], atol=0.005)
        np.testing.assert_allclose(arm2.position, [-0.3, -0.5, 0.4], atol=0.005)
        names = arm1.nodes["upper"].get_topic_names_and_types()
        assert ("/arm2/upper/goal", ["trajectory_msgs/msg/JointTrajectory"]) in names
        assert not any(name == "/upper/goal" for name, _ in names)
