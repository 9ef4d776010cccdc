"""Offline-loop benchmark (``make bench``). Goal (issue: node graph): ``puma run --offline``,
standard scenario, PID, hardware sensors ≤ 0.15 s (≥ 40× real time). No timing is asserted."""

from __future__ import annotations

from pytest_benchmark.fixture import BenchmarkFixture

from puma_upper.run.offline import run_offline
from puma_upper.run.options import RunOptions


def test_bench_offline_standard_pid_hardware(benchmark: BenchmarkFixture) -> None:
    benchmark(run_offline, RunOptions(law="pid", sensors="hardware"))
