"""Soak (``make soak`` only): 10 minutes of goals in wall-clock time, recorded, with the card's
default watchdog (3 periods).

Goals: zero faults, no memory growth beyond 10 %, missed periods within the node graph's bound
(0.2 % per node), a complete and consistent MCAP. ``puma run --clock wall`` runs as a user
starts it; this test process plays the operator: every ``GOAL_EVERY_S`` it sends a goal of a
random length (``GOAL_S``) from where the arm is to a random pose (seeded), which preempts the
move in progress, and it samples each node process's resident memory and its peak. Figures
(the longest callback per node among them) are printed and kept in the benchmark's extra info
(``make soak`` writes them to .bench/soak.json); nothing about time is asserted, the faults,
the memory and the recording are.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import rclpy
from pytest_benchmark.fixture import BenchmarkFixture
from rclpy.context import Context
from rclpy.node import Node
from sensor_msgs.msg import JointState

from bench_figures import at_most, describe
from puma_bag import BagReader
from puma_msgs_py import topics
from puma_msgs_py.codecs.messages import trajectory_to_msg
from puma_runtime.node import make_executor, publisher

pytestmark = pytest.mark.ros

PUMA = str(Path(sys.executable).with_name("puma"))
SOAK_S = 600.0
GOAL_EVERY_S = 5.0
GOAL_S = (1.0, 60.0)  #: s: each goal's length, uniform
#: rad: each goal's pose, uniform per joint within these (well inside the joint ranges)
POSE_BOX = ((-0.8, 0.8), (-1.2, -0.2), (0.2, 1.2))
SEED = 560
NODES = ("plant", "board", "dsp1", "dsp2", "dsp3", "upper", "recorder")


@pytest.fixture(autouse=True)
def _soak_only_in_make_bench(request: pytest.FixtureRequest) -> None:
    if not request.config.getoption("benchmark_only"):
        pytest.skip("the 10-minute soak runs with make soak")


def memory_mb(field: str) -> dict[str, float]:
    """``field`` of each node process's ``/proc/PID/status`` in MB, by node name: ``VmRSS``
    its resident memory now, ``VmHWM`` the peak of it so far."""
    out: dict[str, float] = {}
    for name in NODES:
        found = subprocess.run(["pgrep", "-x", name], capture_output=True,  # its process name
                               text=True, check=False).stdout.split()
        for pid in found:
            try:
                status = Path(f"/proc/{pid}/status").read_text()
            except OSError:
                continue
            kb = next(int(line.split()[1]) for line in status.splitlines()
                      if line.startswith(f"{field}:"))
            out[name] = kb / 1024.0
    return out


@dataclass
class Soak:
    """What the operator saw: ``puma run``'s JSON summary, the resident memory of each node
    process sampled every 30 s (s since start, MB by node), each one's peak (MB), the goals sent."""

    summary: dict[str, Any]
    samples: list[tuple[float, dict[str, float]]]
    peaks: dict[str, float]
    moves: int


def soak(record: Path) -> Soak:
    """``puma run --clock wall`` for ``SOAK_S``, recorded to ``record``, a goal every
    ``GOAL_EVERY_S``."""
    run = subprocess.Popen(
        [PUMA, "run", "--clock", "wall", "--run-length", str(SOAK_S), "--json",
         "--record", str(record), "--timeout", str(SOAK_S + 120.0)],
        stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, env=os.environ.copy(),
    )
    context = Context()
    rclpy.init(context=context)
    operator = Node("soak_operator", context=context)
    goals = publisher(operator, topics.GOAL)
    arm: dict[str, list[float]] = {}  # the latest measured joint angles (rad)

    def on_state(msg: JointState) -> None:
        arm["q"] = list(msg.position)

    operator.create_subscription(JointState, topics.JOINT_STATES, on_state,
                                 topics.topic_spec(topics.JOINT_STATES).qos.to_rclpy())
    rng = np.random.default_rng(SEED)
    executor = make_executor(context)
    executor.add_node(operator)
    samples: list[tuple[float, dict[str, float]]] = []
    peaks: dict[str, float] = {}
    started = time.monotonic()
    try:
        k = 0
        while run.poll() is None and time.monotonic() - started < SOAK_S + 120.0:
            executor.spin_once(timeout_sec=0.5)
            elapsed = time.monotonic() - started
            if ("q" in arm and elapsed > GOAL_EVERY_S * (k + 2)
                    and elapsed < SOAK_S - GOAL_EVERY_S):
                there = [float(rng.uniform(low, high)) for low, high in POSE_BOX]
                length = float(rng.uniform(*GOAL_S))
                goals.publish(trajectory_to_msg(0, topics.JOINT_NAMES, [0.0, length],
                                                [arm["q"], there]))
                k += 1
            if not samples or elapsed - samples[-1][0] > 30.0:
                samples.append((elapsed, memory_mb("VmRSS")))
                for name, mb in memory_mb("VmHWM").items():
                    peaks[name] = max(peaks.get(name, 0.0), mb)
        out, _ = run.communicate(timeout=180)
    finally:
        run.kill()
        executor.remove_node(operator)
        operator.destroy_node()  # type: ignore[no-untyped-call]
        executor.shutdown()
        rclpy.shutdown(context=context)
    return Soak(json.loads(out), samples, peaks, k)


@pytest.mark.timeout(SOAK_S + 300.0)
def test_bench_soak_ten_minutes_of_moves(benchmark: BenchmarkFixture, tmp_path: Path) -> None:
    record = tmp_path / "soak.mcap"
    pedantic: Any = benchmark.pedantic  # untyped in pytest-benchmark
    done: Soak = pedantic(soak, (record,), rounds=1, iterations=1)
    summary, samples, k = done.summary, done.samples, done.moves
    early = next(s for t, s in samples if t > 60.0)  # after start-up and the first moves
    late = samples[-2][1]  # the last sample with every node alive
    growth = {name: late[name] / early[name] - 1.0 for name in early if name in late}
    describe(benchmark, f"10 min wall clock, default watchdog, recorded, a goal of "
             f"{GOAL_S[0]:g}-{GOAL_S[1]:g} s every {GOAL_EVERY_S:g} s ({k} goals), one process "
             "per node",
             {"rss_growth_pct": at_most(10.0), "missed_pct": at_most(0.2),
              "fault_count": at_most(0.0)}, per=None)
    benchmark.extra_info.update({
        **summary["loop"], "moves": k, "peak_rss_mb": done.peaks,
        "faults": summary["faults"],
        "rss_growth_pct": {name: 100.0 * g for name, g in growth.items()},
    })
    print(f"\nsoak: {k} moves, loop {summary['loop']}, outcome {summary['outcome']}\n"
          f"RSS early {early}\nRSS late {late}\ngrowth {growth}")
    assert summary["exit_code"] == 0, summary["outcome"]
    assert max(growth.values()) <= 0.10
    with BagReader(record) as bag:
        stamps = [m.log_time for m in bag.messages([topics.JOINT_STATES])]
        truncated = bag.truncated
    assert not truncated
    gaps = np.diff(np.asarray(stamps)) / 1e9
    assert len(stamps) > 0.95 * SOAK_S / 0.005 and gaps.min() >= 0.0
