"""Start-up benchmarks (``make bench`` only): what a user waits for before the first step.

Goals: ``puma bringup`` ready (its "the arm is ready" line) ≤ 2 s after the command starts;
``puma run``'s overhead, its wall time less the loop's (the simulated run length over the
real-time factor), ≤ 2.5 s with one process per node and ≤ 1.0 s composed. Whole commands as a
user runs them (interpreter start-up included), the median of three, lockstep; single runs on
a shared 2-core machine, read as ratios. No timing is asserted.
"""

from __future__ import annotations

import json
import os
import signal
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest
from pytest_benchmark.fixture import BenchmarkFixture

from bench_figures import at_most, describe

pytestmark = pytest.mark.ros

PUMA = Path(sys.executable).with_name("puma")
ROUNDS = 3


@pytest.fixture(autouse=True)
def _startup_benchmarks_only_in_make_bench(request: pytest.FixtureRequest) -> None:
    """Each round starts a whole graph: only ``make bench`` runs these."""
    if not request.config.getoption("benchmark_only"):
        pytest.skip("start-up benchmarks run with make bench")


def _ready_s(*flags: str) -> float:
    """Wall s from starting ``puma bringup --clock sim FLAGS`` to its ready line; then Ctrl-C."""
    started = time.monotonic()
    process = subprocess.Popen([str(PUMA), "bringup", "--clock", "sim", *flags],
                               stderr=subprocess.PIPE, text=True, env=os.environ.copy())
    assert process.stderr is not None
    ready = None
    for line in process.stderr:  # bounded by pytest's timeout
        if "the arm is ready" in line:
            ready = time.monotonic() - started
            break
    process.send_signal(signal.SIGINT)
    process.communicate(timeout=60)
    assert ready is not None and process.returncode == 0
    return ready


def _overhead_s(*flags: str) -> float:
    """``puma run --json FLAGS``'s wall time less its loop's (s)."""
    started = time.monotonic()
    out = subprocess.run([str(PUMA), "run", "--json", *flags], capture_output=True, text=True,
                         timeout=300, env=os.environ.copy(), check=True)
    wall = time.monotonic() - started
    loop: dict[str, Any] = json.loads(out.stdout)["loop"]
    # the run's simulated s (each of the three DSPs ticks once per 5-ms step) over its speed
    loop_s = float(loop["ticks"]) / 3 * 0.005 / float(loop["real_time_factor"])
    return wall - loop_s


def _bench(benchmark: BenchmarkFixture, what: str, key: str, goal: float,
           measure: Any) -> None:
    figures: list[float] = []
    pedantic: Any = benchmark.pedantic  # untyped in pytest-benchmark
    pedantic(lambda: figures.append(measure()), rounds=ROUNDS, iterations=1)
    describe(benchmark, what, {key: at_most(goal)}, per="command")
    benchmark.extra_info.update({key: round(statistics.median(figures), 3),
                                 f"{key}_per_round": [round(f, 3) for f in figures]})
    print(f"\n{what}: {benchmark.extra_info}")


def test_bench_bringup_ready_processes(benchmark: BenchmarkFixture) -> None:
    _bench(benchmark, "`puma bringup --clock sim`: ready", "ready_s", 2.0, _ready_s)


def test_bench_bringup_ready_composed(benchmark: BenchmarkFixture) -> None:
    _bench(benchmark, "`puma bringup --clock sim --composed`: ready", "ready_s", 2.0,
           lambda: _ready_s("--composed"))


def test_bench_run_overhead_processes(benchmark: BenchmarkFixture) -> None:
    _bench(benchmark, "`puma run` (standard, one process per node): overhead", "overhead_s",
           2.5, _overhead_s)


def test_bench_run_overhead_composed(benchmark: BenchmarkFixture) -> None:
    _bench(benchmark, "`puma run --composed`: overhead", "overhead_s", 1.0,
           lambda: _overhead_s("--composed"))
