"""Node-graph benchmarks (``make bench`` only): lockstep (processes, composed) and wall time.

Goals (issue: node graph): lockstep with one process per node ≥ 4× real time, composed ≥ 8×;
wall clock 60 s with recording: DSP period jitter p99 ≤ 0.5 ms and missed periods ≤ 0.2 % per
node; each node process ≤ 150 MB peak RSS.
The graph figures are single runs (start-up excluded from the real-time factor), noisy on this
shared 2-core machine: read them as ratios, beside the host's steal time during the run
(``host_steal_pct``, :mod:`bench_host`). No timing is asserted.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from pytest_benchmark.fixture import BenchmarkFixture

from bench_host import StealMeter
from puma_upper.run.graph import describe_graph
from puma_upper.run.launcher import GraphResult, Outcome, run_composed, run_processes
from puma_upper.run.options import RunOptions, plan_run

pytestmark = pytest.mark.ros


@pytest.fixture(autouse=True)
def _graph_benchmarks_only_in_make_bench(request: pytest.FixtureRequest) -> None:
    """A graph run takes 5–65 s: only ``make bench`` (``--benchmark-only``) runs them."""
    if not request.config.getoption("benchmark_only"):
        pytest.skip("graph benchmarks run with make bench")


def _once(benchmark: BenchmarkFixture, fn: Any, *args: Any) -> tuple[GraphResult, float | None]:
    """One timed call of ``fn(*args)`` (a whole graph run is too long to repeat), and the
    host's steal time during it (%)."""
    pedantic: Any = benchmark.pedantic  # untyped in pytest-benchmark
    steal = StealMeter()
    result: GraphResult = pedantic(fn, args, rounds=1, iterations=1)
    return result, steal.percent()


def _report(benchmark: BenchmarkFixture, run: tuple[GraphResult, float | None]) -> None:
    result, steal = run
    assert result.outcome is Outcome.OK, result.reason
    benchmark.extra_info.update(result.loop)
    benchmark.extra_info["peak_rss_mb"] = result.peak_rss_mb
    benchmark.extra_info["host_steal_pct"] = steal
    shown = "unknown" if steal is None else f"{steal:.1f} %"
    print(f"\n{result.loop} peak RSS {result.peak_rss_mb} host steal {shown}")


def test_bench_lockstep_one_process_per_node(benchmark: BenchmarkFixture, tmp_path: Path) -> None:
    specs = describe_graph(plan_run(RunOptions()), tmp_path / "run.mcap")
    _report(benchmark, _once(benchmark, run_processes, specs, 120.0, True, tmp_path / "logs"))


def test_bench_lockstep_composed(benchmark: BenchmarkFixture, tmp_path: Path) -> None:
    specs = describe_graph(plan_run(RunOptions()), tmp_path / "run.mcap")
    _report(benchmark, _once(benchmark, run_composed, specs, 120.0, True))


def test_bench_wall_clock_60_s_recorded(benchmark: BenchmarkFixture, tmp_path: Path) -> None:
    # Watchdogs at 40 periods (200 ms): this shared host stalls for tens of ms now and then,
    # which the card's 3 would (rightly) turn into a fault ending the run; the benchmark
    # measures the jitter and the missed periods instead.
    options = RunOptions(clock="wall", run_length=60.0, watchdog_periods=40)
    specs = describe_graph(plan_run(options), tmp_path / "run.mcap")
    _report(benchmark, _once(benchmark, run_processes, specs, 200.0, False, tmp_path / "logs"))
