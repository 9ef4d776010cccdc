"""Kinematics benchmarks (``make bench``). Goal: all eight inverse solutions of one
pose ≤ 100 µs; the Robotics Toolbox's ``ikine_a`` is timed alongside for comparison. No timing
is asserted here."""

from __future__ import annotations

import numpy as np
import roboticstoolbox as rtb
from pytest_benchmark.fixture import BenchmarkFixture

from bench_figures import at_most, describe
from puma_upper.kinematics import (
    CONFIGURATIONS,
    forward,
    inverse,
    inverse_all,
    inverse_nearest,
    link_frames,
    pick_place_knots,
    pose_xyz_rpy,
)

Q = np.array([0.3, -0.5, 0.8, 0.4, 0.9, -1.2])
T = forward(Q)


def test_bench_forward(benchmark: BenchmarkFixture) -> None:
    describe(benchmark, "forward kinematics, one pose")
    benchmark(forward, Q)


def test_bench_link_frames(benchmark: BenchmarkFixture) -> None:
    describe(benchmark, "the frames of all six links, one pose")
    benchmark(link_frames, Q)


def test_bench_inverse_one_configuration(benchmark: BenchmarkFixture) -> None:
    describe(benchmark, "inverse kinematics, one configuration")
    benchmark(inverse, T, "ldn")


def test_bench_inverse_all_eight(benchmark: BenchmarkFixture) -> None:
    describe(benchmark, "inverse kinematics, all eight solutions", {"time_s": at_most(100e-6)})
    benchmark(inverse_all, T)


def test_bench_inverse_nearest(benchmark: BenchmarkFixture) -> None:
    describe(benchmark, "inverse kinematics, the solution nearest a joint vector")
    benchmark(inverse_nearest, T, Q)


def test_bench_pick_place_knots(benchmark: BenchmarkFixture) -> None:
    start = pose_xyz_rpy([0.5, 0.2, 0.1], [np.pi, 0.0, 0.3])
    end = pose_xyz_rpy([0.2, 0.55, 0.05], [np.pi, 0.0, -0.4])
    describe(benchmark, "pick-and-place knots from two Cartesian poses")
    benchmark(pick_place_knots, start, end, 0.05, 0.08)


def test_bench_robotics_toolbox_ikine_a_eight(benchmark: BenchmarkFixture) -> None:
    # Corke's own Puma560 (its table, not ours): only the cost is of interest here
    robot = rtb.models.DH.Puma560()
    pose = robot.fkine(robot.qn)

    def eight() -> None:
        for word in CONFIGURATIONS:
            robot.ikine_a(pose, word)

    describe(benchmark, "anchor: Robotics Toolbox `ikine_a`, all eight configurations")
    benchmark(eight)
