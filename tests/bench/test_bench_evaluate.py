"""Evaluation-campaign benchmarks (``make bench``). Goal: the full ideal-sensor campaign
(every registered law, every test, the robustness sweeps) ≤ 5 min on this 2-core machine, no
cache. No timing is asserted; the per-law times and the plant's share are in the report."""

from __future__ import annotations

import os
from typing import Any

import pytest
from pytest_benchmark.fixture import BenchmarkFixture

from bench_figures import at_most, describe
from puma_bringup.offline import run_offline_batch
from puma_bringup.options import RunOptions
from puma_tools.evaluation.campaign import Campaign, run_campaign
from puma_tools.evaluation.cases import Settings


def test_bench_evaluate_full_campaign_ideal(
    benchmark: BenchmarkFixture, request: pytest.FixtureRequest
) -> None:
    """≈ 40 s: only ``make bench`` (``--benchmark-only``) runs it."""
    if not request.config.getoption("benchmark_only"):
        pytest.skip("the full campaign runs with make bench")

    describe(benchmark, "the full ideal-sensor campaign (every law, every test, the sweeps)",
             {"time_s": at_most(300.0)}, per="campaign")

    def campaign() -> Campaign:
        return run_campaign(None, Settings(sensors="ideal"), jobs=os.cpu_count() or 1)

    pedantic: Any = benchmark.pedantic  # untyped in pytest-benchmark
    result: Campaign = pedantic(campaign, rounds=1, iterations=1)
    assert result.computed == result.cases
    assert all(not law.errors for law in result.laws), [law.errors for law in result.laws]


def test_bench_sweep_batch_eleven_arms(benchmark: BenchmarkFixture) -> None:
    """The robustness sweep's batch: the nominal arm and 5 factors × 2 directions at once."""
    arms = [RunOptions(law="pid", sensors="ideal")] * 11
    describe(benchmark, "the robustness sweep's batch: 11 arms of the standard run at once",
             per="batch")
    benchmark(run_offline_batch, arms)
