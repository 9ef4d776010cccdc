"""``puma report`` / ``puma info`` benchmarks (``make bench`` only): a 60 s run, every topic.

The recording is the offline loop written in the recorder's layout: 12001 steps × 9 loop topics
(/clock, /joint_states, /plant/motor_volts, 3 × sensors, 3 × commands) + a 12001-point setpoint
table + brake line and diagnostics = 108 012 messages. Timed: ``main(["report", FILE,
"--json"])`` in this process (argument parsing, reading, decoding with
:func:`puma_bag.deserialize`, metrics, loop figures, JSON), not the interpreter's start-up.
No timing is asserted.
"""

from __future__ import annotations

import contextlib
import io
from typing import Any

import pytest
from pytest_benchmark.fixture import BenchmarkFixture

from bench_figures import at_most, describe
from puma_bringup.options import RunOptions
from puma_tools.cli import main
from run_recordings import OfflineRecording, record_offline


@pytest.fixture(autouse=True, scope="module")
def _report_benchmarks_only_in_make_bench(request: pytest.FixtureRequest) -> None:
    """Making the 60 s recording takes a while: only ``make bench`` (``--benchmark-only``)."""
    if not request.config.getoption("benchmark_only"):
        pytest.skip("report benchmarks run with make bench")


@pytest.fixture(scope="module")
def minute(tmp_path_factory: pytest.TempPathFactory) -> OfflineRecording:
    return record_offline(
        tmp_path_factory.mktemp("bench") / "minute.mcap", RunOptions(run_length=60.0)
    )


def _quiet(args: list[str]) -> int:
    with contextlib.redirect_stdout(io.StringIO()):
        return main(args)


def _timed(benchmark: BenchmarkFixture, args: list[str], messages: int) -> None:
    goals = {"time_s": at_most(1.0)} if args[0] == "report" else None
    describe(benchmark, f"puma {args[0]} --json of a 60 s run ({messages} messages)", goals)
    pedantic: Any = benchmark.pedantic  # untyped in pytest-benchmark
    assert pedantic(_quiet, (args,), rounds=5, iterations=1, warmup_rounds=1) == 0
    if benchmark.stats is not None:
        benchmark.extra_info["messages"] = messages
        benchmark.extra_info["msgs_per_s"] = round(messages / benchmark.stats.stats.mean)


def test_bench_report_of_a_60_s_run(benchmark: BenchmarkFixture, minute: OfflineRecording) -> None:
    _timed(benchmark, ["report", str(minute.path), "--json"], sum(minute.counts.values()))


def test_bench_info_of_a_60_s_run(benchmark: BenchmarkFixture, minute: OfflineRecording) -> None:
    _timed(benchmark, ["info", str(minute.path), "--json"], sum(minute.counts.values()))
