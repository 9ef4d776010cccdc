"""MCAP bag benchmarks (``make bench``): write and read 100k small messages.

Goal: reading a 60 s run of all topics (≈ 200 msg/s × 10 topics = 120k messages) well under 1 s,
that is at least 120k messages per second. The messages per call are in ``extra_info["messages"]``
and the rate (from the mean) in ``extra_info["msgs_per_s"]``. No timing is asserted here.
"""

from __future__ import annotations

import io
import os
from pathlib import Path

import pytest
from pytest_benchmark.fixture import BenchmarkFixture

from bench_figures import at_least, describe
from puma_bag import BagReader, BagWriter, offered_qos_yaml

N = 100_000
TOPICS = [f"/joint_{i}/sensors" for i in range(10)]
PERIOD_NS = 500_000  # 10 topics × 200 Hz: one message every 0.5 ms of log time
PAYLOAD = os.urandom(96)  # about a JointState with 1-2 joints
QOS = offered_qos_yaml([])


def _write(output: io.BytesIO | Path) -> None:
    with BagWriter(output) as bag:
        for topic in TOPICS:
            bag.add_topic(topic, "sensor_msgs/msg/JointState", QOS)
        write = bag.write
        for k in range(N):
            t = k * PERIOD_NS
            write(TOPICS[k % 10], PAYLOAD, t, t)


@pytest.fixture(scope="module")
def recorded(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("bench") / "bench.mcap"
    _write(path)
    return path


def test_bench_write_100k_messages(benchmark: BenchmarkFixture) -> None:
    describe(benchmark, "write 100k messages of 96 bytes on 10 topics (in memory)")
    benchmark.extra_info["messages"] = N
    benchmark.pedantic(lambda: _write(io.BytesIO()), rounds=3, iterations=1)  # type: ignore[no-untyped-call]
    if benchmark.stats is not None:
        benchmark.extra_info["msgs_per_s"] = round(N / benchmark.stats.stats.mean)


def test_bench_read_100k_messages(benchmark: BenchmarkFixture, recorded: Path) -> None:
    def read() -> int:
        with BagReader(recorded) as reader:
            return sum(1 for _ in reader.messages())

    describe(benchmark, "read back all 100k messages", {"msgs_per_s": at_least(120_000)})
    benchmark.extra_info["messages"] = N
    assert benchmark.pedantic(read, rounds=5, iterations=1) == N  # type: ignore[no-untyped-call]
    if benchmark.stats is not None:
        benchmark.extra_info["msgs_per_s"] = round(N / benchmark.stats.stats.mean)


def test_bench_read_one_topic_of_100k(benchmark: BenchmarkFixture, recorded: Path) -> None:
    def read() -> int:
        with BagReader(recorded) as reader:
            return sum(1 for _ in reader.messages(TOPICS[3]))

    describe(benchmark, "read back one topic of ten (10k of the 100k messages)")
    benchmark.extra_info["messages"] = N // 10
    assert benchmark.pedantic(read, rounds=5, iterations=1) == N // 10  # type: ignore[no-untyped-call]
