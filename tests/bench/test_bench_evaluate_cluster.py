"""The evaluation engine's throughput (``make bench``): Monte-Carlo cases per second in this
process alone (``--jobs 1``: the reference of the efficiency), on the local cluster (2 worker
processes) and on a scheduler with two workers started as processes here. Efficiency with n
workers = their cases per second / (n × one process's).

The cases: 2 laws (pd, pid) × 8 arms sampled from the shipped spreads × the ``standard`` and
``setpoint`` runs, 32 cases, no cache; the time is reported per case (cases per second = its
inverse). The cluster's start-up is outside the timed call, the first case's imports inside.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from dask_cluster import dask_cluster
from pytest_benchmark.fixture import BenchmarkFixture

from bench_figures import describe
from puma_tools.evaluation.arms import load_uncertainty, sample_arms
from puma_tools.evaluation.cases import Case, Settings
from puma_tools.evaluation.engine import Engine

ARMS = 8


def _cases(seed: int) -> list[Case]:
    arms = sample_arms(load_uncertainty(), ARMS, seed)
    return [Case(law, test, Settings(factors=(2.0,)), arm)
            for arm in arms for law in ("pd", "pid") for test in ("standard", "setpoint")]


def _time(benchmark: BenchmarkFixture, engine: Engine) -> None:
    seeds = iter(range(1000))  # each round fresh arms, so the workers compute every case

    def campaign() -> int:
        done: list[Case] = []
        engine.run(_cases(next(seeds)), lambda case, result: done.append(case))
        return len(done)

    pedantic: Any = benchmark.pedantic  # untyped in pytest-benchmark
    assert pedantic(campaign, rounds=3, iterations=1) == 4 * ARMS


def test_bench_engine_one_process(benchmark: BenchmarkFixture) -> None:
    describe(benchmark, "Monte-Carlo cases in one process (--jobs 1)", per="case",
             per_count=4 * ARMS, workers=1)
    with Engine(jobs=1) as engine:
        engine.run(_cases(999)[:2], lambda case, result: None)  # the imports untimed
        _time(benchmark, engine)


def test_bench_engine_local_cluster_two_workers(benchmark: BenchmarkFixture) -> None:
    describe(benchmark, "Monte-Carlo cases on the local cluster, 2 worker processes",
             per="case", per_count=4 * ARMS, workers=2)
    with Engine(jobs=2) as engine:
        engine.run(_cases(999)[:2], lambda case, result: None)  # start the cluster untimed
        _time(benchmark, engine)


def test_bench_engine_scheduler_two_workers(benchmark: BenchmarkFixture, tmp_path: Path) -> None:
    describe(benchmark, "Monte-Carlo cases on a scheduler + 2 workers (processes, localhost)",
             per="case", per_count=4 * ARMS, workers=2)
    with dask_cluster(tmp_path, 2) as (address, _, _), Engine(scheduler=address) as engine:
        engine.run(_cases(999)[:2], lambda case, result: None)  # the workers' imports untimed
        _time(benchmark, engine)
