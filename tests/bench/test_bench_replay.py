"""Replay benchmarks (``make bench`` only): how many messages ``puma replay`` publishes late.

Goal: at ``--rate 20`` on a lockstep recording (6 s of log, ≈ 9,750 messages
replayed, 40,000 messages per wall second), at most 1 % of the messages published more than
5 ms after their due time. Measured through :func:`puma_bringup.nodes.player.replay`, the code
``puma replay`` runs (its own rclpy context, gc frozen after start-up), with no subscriber.
Figures go to ``extra_info`` and are printed; like the other graph benchmarks, single runs on a
shared 2-core machine, read as ratios. No timing is asserted.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from pytest_benchmark.fixture import BenchmarkFixture

from bench_figures import at_most, describe
from puma_bag.replay import LATE_NS
from puma_bringup.graph import describe_graph
from puma_bringup.launcher import Outcome, run_composed
from puma_bringup.nodes.player import ReplayResult, replay
from puma_bringup.options import RunOptions, plan_run

pytestmark = pytest.mark.ros


@pytest.fixture(autouse=True)
def _replay_benchmarks_only_in_make_bench(request: pytest.FixtureRequest) -> None:
    """A lockstep run to record first takes ≈ 5 s: only ``make bench`` runs these."""
    if not request.config.getoption("benchmark_only"):
        pytest.skip("replay benchmarks run with make bench")


@pytest.fixture(scope="module")
def recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("bench-replay") / "standard.mcap"
    result = run_composed(describe_graph(plan_run(RunOptions()), path), 90.0, True)
    assert result.outcome is Outcome.OK, result.reason
    return path


def _bench(benchmark: BenchmarkFixture, path: Path, rate: float, rounds: int) -> None:
    results: list[ReplayResult] = []

    def once() -> None:
        results.append(replay({"path": str(path), "rate": rate, "progress": False}))

    pedantic: Any = benchmark.pedantic  # untyped in pytest-benchmark
    pedantic(once, rounds=rounds, iterations=1)
    assert all(r.finished for r in results)
    published = sum(r.stats.published for r in results)
    late = sum(r.stats.late for r in results)
    figures = {
        "rate": rate,
        "rounds": len(results),
        "published": published,
        f"late_over_{LATE_NS // 1_000_000}ms": late,
        "late_pct": round(100.0 * late / published, 3),
        "late_pct_per_round": [round(100.0 * r.stats.late_fraction, 3) for r in results],
        "worst_late_ms": round(max(r.stats.worst_late_ns for r in results) / 1e6, 3),
    }
    describe(benchmark, f"`puma replay --rate {rate:g}` of a 6-s lockstep recording",
             {"late_pct": at_most(1.0)}, per="replay")
    benchmark.extra_info.update(figures)
    print(f"\nreplay at rate {rate:g}: {figures}")


def test_bench_replay_rate_20(benchmark: BenchmarkFixture, recording: Path) -> None:
    _bench(benchmark, recording, 20.0, rounds=5)


def test_bench_replay_rate_1(benchmark: BenchmarkFixture, recording: Path) -> None:
    _bench(benchmark, recording, 1.0, rounds=1)
