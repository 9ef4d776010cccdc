"""Trajectory benchmarks (``make bench``): plan + sample, the path every run takes.

Goal: the standard 5-cubic move planned and sampled over its 6 s run at h = 5 ms (3 joints ×
1201 rows) in ≤ 1 ms; for scale, the Robotics Toolbox's jtraj takes ~90 µs for 6 joints × 800.
No timing is asserted here.
"""

from __future__ import annotations

import numpy as np
import pytest
from pytest_benchmark.fixture import BenchmarkFixture

from bench_figures import at_most, describe
from puma_upper.trajectory import (
    METHODS,
    SetpointTable,
    pick_and_place_durations,
    pick_and_place_knots,
    plan,
    sample,
)

Q0, QF = (0.0, 0.0, 0.0), (1.0, -1.0, 1.0)


def _standard(method: str) -> SetpointTable:
    knots = pick_and_place_knots(Q0, QF)
    return sample(plan(method, knots, pick_and_place_durations(4.0)), 0.005, until=6.0)


@pytest.mark.parametrize("method", METHODS)
def test_bench_plan_and_sample_the_standard_move(
    benchmark: BenchmarkFixture, method: str
) -> None:
    goals = {"time_s": at_most(1e-3)} if method == "5cubic" else None
    describe(benchmark, f"standard move, {method}: planned and sampled (3 joints × 1201 rows)",
             goals)
    table = benchmark(_standard, method)
    assert table.q.shape == (1201, 3)


def test_bench_plan_and_sample_six_joints_800_rows_like_jtraj(benchmark: BenchmarkFixture) -> None:
    knots = pick_and_place_knots(np.zeros(6), np.linspace(-1.0, 1.0, 6))

    def run() -> SetpointTable:
        return sample(plan("5cubic", knots, (1.0, 2.0, 0.995)), 0.005)

    describe(benchmark, "5-cubic planned and sampled, 6 joints × 800 rows (jtraj's size)")
    table = benchmark(run)
    assert table.q.shape == (800, 6)
