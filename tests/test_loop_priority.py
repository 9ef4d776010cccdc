"""The graph processes' real-time priorities, and how they stop.

``lockstep_priority``: opt-in SCHED_FIFO for every thread of the plant, the board, the DSPs
and the recorder in a lockstep run; refused when out of range, absent by default and in wall
time. In wall time every thread of the plant, board and DSPs runs at its ``thread_priority``.
A wall-time loop process ends on SIGINT or SIGTERM with exit 0 and no traceback.

Each process case starts a node's console script as ``puma run`` does and reads the policy of
every thread from ``/proc``. On a host that does not grant real-time priorities the node
says so and runs as before; the test then checks that sentence instead.
"""

from __future__ import annotations

import os
import queue
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pytest

from graph_harness import node_set
from puma_bringup.graph import describe_graph
from puma_bringup.launcher import compose
from puma_bringup.nodes.recorder import RecorderNode
from puma_bringup.options import RunOptions, plan_run
from puma_dsp.nodes.dsp import DspNode
from puma_sim.nodes.board import BoardNode
from puma_sim.nodes.plant import PlantNode

pytestmark = pytest.mark.ros

PRIORITISED = "every thread under SCHED_FIFO, priority 10"
REFUSED = "SCHED_FIFO priority 10 refused"
STARTED = "watchdog on"  # the board's start-up line, logged just before its priority is set


@contextmanager
def _node_process(
    executable: str, stop: signal.Signals = signal.SIGINT, **parameters: Any
) -> Iterator[tuple[subprocess.Popen[str], queue.Queue[str | None]]]:
    """The node's console script running with ``parameters``, and its output lines; ``stop``
    ends it (then SIGKILL after 10 s)."""
    args = [str(Path(sys.executable).with_name(executable)), "--ros-args"]
    for name, value in parameters.items():
        args += ["-p", f"{name}:={value}"]
    process = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    lines: queue.Queue[str | None] = queue.Queue()  # None: the output has ended
    output = process.stdout
    assert output is not None

    def read() -> None:
        for line in output:
            lines.put(line)
        lines.put(None)

    threading.Thread(target=read, daemon=True).start()
    try:
        yield process, lines
    finally:
        process.send_signal(stop)
        try:
            process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait(timeout=10)


def _rest(lines: queue.Queue[str | None], timeout_s: float = 10.0) -> list[str]:
    """The output lines still queued, up to its end."""
    rest = []
    while (line := lines.get(timeout=timeout_s)) is not None:
        rest.append(line)
    return rest


def _wait_for(lines: queue.Queue[str | None], *markers: str, timeout_s: float = 30.0) -> str:
    """The first output line holding one of ``markers``; fails after ``timeout_s``."""
    deadline = time.monotonic() + timeout_s
    while (left := deadline - time.monotonic()) > 0:
        try:
            line = lines.get(timeout=left)
        except queue.Empty:
            break
        if line is None:
            break
        if any(m in line for m in markers):
            return line
    pytest.fail(f"none of {markers} within {timeout_s} s")


def _policies(pid: int) -> set[int]:
    """The scheduling policy of every thread of process ``pid``."""
    policies = set()
    for tid in os.listdir(f"/proc/{pid}/task"):
        try:
            policies.add(os.sched_getscheduler(int(tid)))
        except ProcessLookupError:
            continue  # a thread that has just ended
    return policies


@pytest.mark.parametrize("executable", ["puma_plant", "puma_board", "puma_dsp", "puma_recorder"])
def test_a_lockstep_graph_process_runs_every_thread_under_sched_fifo_when_asked(
    executable: str, tmp_path: Path,
) -> None:
    # The loop's three nodes, and the recorder (which puma run gives one below them).
    recorder = executable == "puma_recorder"
    extra: dict[str, Any] = {"path": str(tmp_path / "run.mcap")} if recorder else {}
    with _node_process(executable, lockstep=True, lockstep_priority=10, **extra) as (node, lines):
        _assert_every_thread_prioritised(node.pid, lines)


def _assert_every_thread_prioritised(pid: int, lines: queue.Queue[str | None]) -> None:
    line = _wait_for(lines, PRIORITISED, REFUSED)
    if REFUSED in line:  # an unprivileged host: the node says what to grant
        assert "CAP_SYS_NICE" in line and _policies(pid) == {os.SCHED_OTHER}
    else:  # the DDS threads started with the node, and the executor's started after it
        time.sleep(0.2)
        assert _policies(pid) == {os.SCHED_FIFO}


@pytest.mark.parametrize("executable", ["puma_plant", "puma_board", "puma_dsp"])
def test_in_wall_time_the_loop_processes_run_every_thread_at_their_thread_priority(
    executable: str,
) -> None:
    # The plant and board (default 60) above the DSPs (default 50): the emulated hardware
    # never waits for a controller; every thread, for samples arrive through DDS threads.
    with _node_process(executable, lockstep=False, thread_priority=10) as (node, lines):
        _assert_every_thread_prioritised(node.pid, lines)


@pytest.mark.parametrize("stop", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
@pytest.mark.parametrize("executable", ["puma_plant", "puma_board", "puma_dsp"])
def test_a_wall_time_loop_process_stops_on_a_signal_with_exit_0_and_no_traceback(
    executable: str, stop: signal.Signals,
) -> None:
    with _node_process(executable, stop, lockstep=False, thread_priority=0) as (node, lines):
        _wait_for(lines, "[INFO]")
        time.sleep(0.5)  # its timers running
    assert node.returncode == 0
    output = "".join(_rest(lines))
    assert "Traceback" not in output and "Exception in" not in output, output


@pytest.mark.parametrize(("lockstep", "priority"), [(True, 0), (False, 10)],
                         ids=["lockstep-default-0", "wall-clock"])
def test_without_the_priority_or_in_wall_time_the_loop_keeps_ordinary_scheduling(
    lockstep: bool, priority: int,
) -> None:
    with _node_process("puma_board", lockstep=lockstep, lockstep_priority=priority,
                       thread_priority=0) as (node, lines):
        _wait_for(lines, STARTED)
        time.sleep(0.2)
        assert _policies(node.pid) == {os.SCHED_OTHER}


@pytest.mark.parametrize("factory", [PlantNode, BoardNode, DspNode, RecorderNode],
                         ids=lambda f: f.__name__)
def test_a_priority_outside_0_to_99_refuses_to_start_naming_the_parameter(
    factory: Any, tmp_path: Path,
) -> None:
    refused = r"^parameter lockstep_priority: 100 is outside its range 0\.\.99$"
    extra = {"path": str(tmp_path / "run.mcap")} if factory is RecorderNode else {}
    with node_set() as graph, pytest.raises(ValueError, match=refused):
        graph.add(factory, lockstep_priority=100, **extra)


@pytest.mark.parametrize(("bad", "refused"), [
    (100, r"^parameter thread_priority: 100 is outside its range 0\.\.99$"),
    (-1, r"^parameter thread_priority: -1 is outside its range 0\.\.99$"),
    ("high", r"^parameter thread_priority: 'high' is not of type int, as its default (50|60)$"),
    (2.5, r"^parameter thread_priority: 2\.5 is not of type int, as its default (50|60)$"),
])
@pytest.mark.parametrize("factory", [PlantNode, BoardNode, DspNode], ids=lambda f: f.__name__)
def test_a_thread_priority_outside_0_to_99_refuses_to_start_in_either_clock_mode(
    factory: Any, bad: object, refused: str,
) -> None:
    with node_set() as graph, pytest.raises(ValueError, match=refused):
        graph.add(factory, thread_priority=bad)  # refused before anything is applied


def test_composed_nodes_refuse_a_lockstep_priority() -> None:
    # Composed nodes share this process: SCHED_FIFO would take the test process with them.
    specs = describe_graph(plan_run(RunOptions(lockstep_priority=50)), None)
    with node_set() as graph, pytest.raises(ValueError, match="node plant: lockstep_priority"):
        compose(specs, graph.context, graph.executor)


def test_composed_wall_time_nodes_leave_this_process_unprioritised() -> None:
    # Their thread_priority is 0: the plant's and board's 60 would take this process (the test
    # runner, puma run --composed) and every process it starts under SCHED_FIFO.
    specs = describe_graph(plan_run(RunOptions(clock="wall")), None)
    with node_set() as graph:
        nodes = compose(specs, graph.context, graph.executor)
        assert {n.get_parameter("thread_priority").value for n in nodes
                if n.has_parameter("thread_priority")} == {0}
        assert _policies(os.getpid()) == {os.SCHED_OTHER}
