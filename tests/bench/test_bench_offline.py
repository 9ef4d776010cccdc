"""Offline-loop benchmark (``make bench``). Goal: ``puma run --offline``, standard scenario, PID,
hardware sensors ≤ 0.15 s (≥ 40× real time). No timing is asserted; the Python speed probe
before and after (``bench_host.python_speed_ms``) says how fast the host was at the time."""

from __future__ import annotations

from pytest_benchmark.fixture import BenchmarkFixture

from bench_figures import at_most, describe
from bench_host import python_speed_ms
from puma_bringup.offline import run_offline
from puma_bringup.options import RunOptions


def test_bench_offline_standard_pid_hardware(benchmark: BenchmarkFixture) -> None:
    describe(benchmark, "`puma run --offline`, standard scenario, PID, hardware sensors",
             {"time_s": at_most(0.15)}, per="run")
    before = python_speed_ms()
    benchmark(run_offline, RunOptions(law="pid", sensors="hardware"))
    after = python_speed_ms()
    benchmark.extra_info["python_speed_ms"] = [before, after]
    print(f"\npython speed probe before / after: {before:.0f} / {after:.0f} ms")
