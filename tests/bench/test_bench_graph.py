"""Node-graph benchmarks (``make bench`` only): lockstep (processes, composed) and wall time.

Goals: lockstep with one process per node ≥ 4× real time, composed ≥ 8×
(the one-process-per-node figure both as shipped and with ``--lockstep-priority 50``);
wall clock 60 s with recording: DSP period jitter p99 ≤ 0.5 ms and missed periods ≤ 0.2 % per
node; each node process ≤ 150 MB peak RSS.
The lockstep figures are the median of five runs (start-up excluded from the real-time factor),
the wall-clock one a single 60-s run; all are noisy on this shared 2-core machine: read them
beside each run's host figures (steal time during it and the Python speed probe before it,
:mod:`bench_host`), which ``rounds`` lists. No timing is asserted.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
from pytest_benchmark.fixture import BenchmarkFixture

from bench_figures import Goal, at_least, at_most, describe
from bench_host import StealMeter, python_speed_ms
from puma_bringup.graph import NodeSpec, describe_graph
from puma_bringup.launcher import GraphResult, Outcome, run_composed, run_processes
from puma_bringup.options import RunOptions, plan_run
from puma_runtime.realtime import realtime_refusal

pytestmark = pytest.mark.ros


@pytest.fixture(autouse=True)
def _graph_benchmarks_only_in_make_bench(request: pytest.FixtureRequest) -> None:
    """A graph run takes 5–65 s: only ``make bench`` (``--benchmark-only``) runs them."""
    if not request.config.getoption("benchmark_only"):
        pytest.skip("graph benchmarks run with make bench")


#: Lockstep runs per benchmark: the figure is their median (one run takes 4–10 s here).
LOCKSTEP_ROUNDS = 5

#: Every node process's peak resident memory, MB.
RSS_GOAL: dict[str, Goal] = {"peak_rss_mb": at_most(150.0)}


@dataclass
class Round:
    """One graph run and the host during it: steal (%) and the Python speed probe before it
    (ms, :func:`bench_host.python_speed_ms`)."""

    result: GraphResult
    steal_pct: float | None
    speed_ms: float


def _rounds(
    benchmark: BenchmarkFixture, rounds: int, run: Callable[[int], GraphResult]
) -> list[Round]:
    """``rounds`` timed calls of ``run(k)``, k = 0, 1, …, each with its host figures (the
    speed probe runs in pytest-benchmark's untimed setup)."""
    done: list[Round] = []
    speeds: list[float] = []

    def probe() -> None:
        speeds.append(python_speed_ms())

    def once() -> None:
        steal = StealMeter()
        result = run(len(done))
        done.append(Round(result, steal.percent(), speeds[-1]))

    pedantic: Any = benchmark.pedantic  # untyped in pytest-benchmark
    pedantic(once, setup=probe, rounds=rounds, iterations=1)
    return done


def _report(benchmark: BenchmarkFixture, rounds: list[Round]) -> None:
    """Every round must finish; the loop figures of the median round by real-time factor
    (the only one for a single round), and every round's factor and host figures."""
    for r in rounds:
        assert r.result.outcome is Outcome.OK, r.result.reason
    ranked = sorted(rounds, key=lambda r: r.result.loop["real_time_factor"])
    median = ranked[len(ranked) // 2]
    benchmark.extra_info.update(median.result.loop)
    benchmark.extra_info["peak_rss_mb"] = {
        name: max(r.result.peak_rss_mb.get(name) or 0.0 for r in rounds)
        for name in median.result.peak_rss_mb
    }
    benchmark.extra_info["rounds"] = [
        {"real_time_factor": r.result.loop["real_time_factor"], "host_steal_pct": r.steal_pct,
         "python_speed_ms": r.speed_ms} for r in rounds
    ]
    shown = ", ".join(
        f"{r.result.loop['real_time_factor']:.2f}× (steal "
        f"{'?' if r.steal_pct is None else f'{r.steal_pct:.1f}'} %, probe {r.speed_ms:.0f} ms)"
        for r in rounds
    )
    print(f"\nmedian round: {median.result.loop} peak RSS {benchmark.extra_info['peak_rss_mb']}"
          f"\nrounds: {shown}")


def _lockstep_specs(tmp_path: Path, k: int, options: RunOptions | None = None) -> list[NodeSpec]:
    return describe_graph(plan_run(options or RunOptions()), tmp_path / f"run{k}.mcap")


def test_bench_lockstep_one_process_per_node(benchmark: BenchmarkFixture, tmp_path: Path) -> None:
    describe(benchmark, "lockstep standard run, one process per node",
             {"real_time_factor": at_least(4.0), **RSS_GOAL}, per="run")
    _report(benchmark, _rounds(benchmark, LOCKSTEP_ROUNDS, lambda k: run_processes(
        _lockstep_specs(tmp_path, k), 120.0, True, tmp_path / f"logs{k}"
    )))


def test_bench_lockstep_one_process_per_node_prioritised(
    benchmark: BenchmarkFixture, tmp_path: Path
) -> None:
    # puma run --lockstep-priority 50: every thread of the plant, board and DSPs under
    # SCHED_FIFO 50. Where the host refuses it, the nodes run as the benchmark above.
    refused = realtime_refusal(50)
    benchmark.extra_info["sched_fifo"] = refused or "granted"
    describe(benchmark, "lockstep standard run, one process per node, `--lockstep-priority 50` "
             f"({'SCHED_FIFO refused: as shipped' if refused else 'SCHED_FIFO granted'})",
             {"real_time_factor": at_least(4.0), **RSS_GOAL}, per="run")
    print(f"\nSCHED_FIFO: {refused or 'granted'}")
    options = RunOptions(lockstep_priority=50)
    _report(benchmark, _rounds(benchmark, LOCKSTEP_ROUNDS, lambda k: run_processes(
        _lockstep_specs(tmp_path, k, options), 120.0, True, tmp_path / f"logs{k}"
    )))


def test_bench_lockstep_composed(benchmark: BenchmarkFixture, tmp_path: Path) -> None:
    describe(benchmark, "lockstep standard run, composed (one process)",
             {"real_time_factor": at_least(8.0)}, per="run")
    _report(benchmark, _rounds(benchmark, LOCKSTEP_ROUNDS, lambda k: run_composed(
        _lockstep_specs(tmp_path, k), 120.0, True
    )))


def test_bench_wall_clock_60_s_recorded(benchmark: BenchmarkFixture, tmp_path: Path) -> None:
    options = RunOptions(clock="wall", run_length=60.0)  # the card's watchdog: 3 periods
    describe(benchmark, "wall clock, 60 s, recorded, one process per node", {
        "jitter_p99_ms": at_most(0.5), "missed_pct": at_most(0.2), **RSS_GOAL}, per="run")
    specs = describe_graph(plan_run(options), tmp_path / "run.mcap")
    _report(benchmark, _rounds(benchmark, 1, lambda _: run_processes(
        specs, 200.0, False, tmp_path / "logs"
    )))


#: Consecutive wall-clock runs of :func:`test_bench_wall_clock_30_s_runs_in_a_row`.
WALL_RUNS = 20


@pytest.mark.timeout(WALL_RUNS * 120.0)
def test_bench_wall_clock_30_s_runs_in_a_row(benchmark: BenchmarkFixture, tmp_path: Path) -> None:
    # What a user of wall time sees: 30-s moves (6001 setpoints a download) with the card's
    # 3-period watchdog and recording, one run after another. Every round is kept, finished or
    # not: the figures are how many finished, the worst DSP jitter over all, and each node's
    # longest callback over all.
    options = RunOptions(clock="wall", run_length=30.0)
    describe(benchmark, f"wall clock, {WALL_RUNS} runs of 30 s in a row, recorded", {
        "finished_runs": at_least(WALL_RUNS), "jitter_p99_ms": at_most(0.5),
        "longest_callback_ms": at_most(2.5)}, per="run")
    rounds = _rounds(benchmark, WALL_RUNS, lambda k: run_processes(
        describe_graph(plan_run(options), tmp_path / f"run{k}.mcap"), 120.0, False,
        tmp_path / f"logs{k}",
    ))
    loops = [r.result.loop for r in rounds]
    info = benchmark.extra_info
    info["finished_runs"] = sum(r.result.outcome is Outcome.OK for r in rounds)
    info["reasons"] = [r.result.reason for r in rounds if r.result.outcome is not Outcome.OK]
    info["ticks"] = sum(int(loop.get("ticks") or 0) for loop in loops)
    info["missed"] = sum(int(loop.get("missed") or 0) for loop in loops)
    for key in ("jitter_p99_ms", "jitter_max_ms"):
        values = [float(loop[key]) for loop in loops if loop.get(key) is not None]
        info[key] = max(values) if values else None
    longest: dict[str, dict[str, Any]] = {}
    for loop in loops:
        for node, figure in (loop.get("longest_callback_ms") or {}).items():
            if node not in longest or figure["ms"] > longest[node]["ms"]:
                longest[node] = figure
    info["longest_callback_ms"] = longest
    info["rounds"] = [{"outcome": r.result.outcome.name, "host_steal_pct": r.steal_pct,
                       "python_speed_ms": r.speed_ms} for r in rounds]
    print(f"\nfinished {info['finished_runs']} of {WALL_RUNS}: {info['reasons']}"
          f"\njitter p99 {info['jitter_p99_ms']} ms, max {info['jitter_max_ms']} ms, "
          f"missed {info['missed']} of {info['ticks']}\nlongest callbacks {longest}")
