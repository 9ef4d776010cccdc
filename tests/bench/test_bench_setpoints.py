"""Cost of a setpoint download: a minute's table built, taken and checked (report only).

The DSP pays the take and the check on the thread of its 200 Hz loop, so these figures are
how long one download holds the loop up. Compare the typed and the CDR rows of one run
(``make bench``); in the normal suite each runs once as a smoke test.
"""

from __future__ import annotations

import numpy as np
from pytest_benchmark.fixture import BenchmarkFixture
from rclpy.serialization import deserialize_message, serialize_message
from trajectory_msgs.msg import JointTrajectory

from bench_figures import describe
from puma_dsp.setpoints import JointTable, joint_table
from puma_msgs_py.codecs.messages import (
    trajectory_from_cdr,
    trajectory_from_msg,
    trajectory_to_cdr,
    trajectory_to_msg,
)
from puma_msgs_py.topics import JOINT_NAMES

H_NS = 5_000_000
N = 12_001  # 60 s at h = 5 ms
T = np.arange(N) * 0.005
Q = np.column_stack([np.sin(T), -0.5 * np.sin(T), 0.2 * np.cos(T)])  # rad, inside every range
RANGE = (-3.0, 3.0)  # rad
CDR = trajectory_to_cdr(0, JOINT_NAMES, T, Q, Q, Q)


def _check(table: JointTable) -> None:
    assert len(table.q) == N and table.q[-1] == -0.5 * np.sin(T[-1])


def test_bench_setpoints_taken_typed(benchmark: BenchmarkFixture) -> None:
    # What a DSP did before: rclpy's typed take, the arrays, this joint's column.
    def take(data: bytes) -> JointTable:
        msg = deserialize_message(data, JointTrajectory)
        return joint_table(trajectory_from_msg(msg), "joint2", H_NS, RANGE)

    describe(benchmark, "a minute's table taken by a DSP: rclpy's typed take")
    _check(benchmark(take, CDR))


def test_bench_setpoints_taken_as_cdr(benchmark: BenchmarkFixture) -> None:
    def take(data: bytes) -> JointTable:
        return joint_table(trajectory_from_cdr(data), "joint2", H_NS, RANGE)

    describe(benchmark, "a minute's table taken by a DSP: read from the CDR bytes")
    _check(benchmark(take, CDR))


def test_bench_setpoints_built_typed(benchmark: BenchmarkFixture) -> None:
    def build() -> bytes:
        return bytes(serialize_message(trajectory_to_msg(0, JOINT_NAMES, T, Q, Q, Q)))

    describe(benchmark, "a minute's table built: typed message, rclpy serialisation")
    assert len(benchmark(build)) >= len(CDR)  # rclpy's buffer may end in spare bytes


def test_bench_setpoints_built_as_cdr(benchmark: BenchmarkFixture) -> None:
    describe(benchmark, "a minute's table built: CDR bytes written directly")
    assert benchmark(trajectory_to_cdr, 0, JOINT_NAMES, T, Q, Q, Q) == CDR
