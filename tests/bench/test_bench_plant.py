"""Plant benchmarks (``make bench``). Goals: one RK4 step of one arm ≤ 100 µs; 1 s of one arm
at h = 5 ms ≤ 25 ms; 1000 arms × 1 s ≤ 1 s. No timing is asserted here."""

from __future__ import annotations

import numpy as np
from pytest_benchmark.fixture import BenchmarkFixture

from bench_figures import at_most, describe
from puma_description.parameters import load_parameters
from puma_sim.plant import Plant

PARAMS = load_parameters()
VOLTS = np.array([5.0, -3.0, 2.0])


def test_bench_one_rk4_step_of_one_arm(benchmark: BenchmarkFixture) -> None:
    plant = Plant(PARAMS)
    describe(benchmark, "one RK4 step of one arm (h = 5 ms)", {"time_s": at_most(100e-6)})
    benchmark(plant.step, VOLTS, 0.005)


def test_bench_one_simulated_second_of_one_arm(benchmark: BenchmarkFixture) -> None:
    def second() -> None:
        plant = Plant(PARAMS)
        for _ in range(200):
            plant.step(VOLTS, 0.005)

    describe(benchmark, "1 simulated s of one arm (200 RK4 steps)", {"time_s": at_most(25e-3)})
    benchmark(second)


def test_bench_one_simulated_second_of_1000_arms(benchmark: BenchmarkFixture) -> None:
    def second() -> None:
        plant = Plant(PARAMS, arms=1000)
        for _ in range(200):
            plant.step(VOLTS, 0.005)

    describe(benchmark, "1 simulated s of 1000 arms at once", {"time_s": at_most(1.0)})
    benchmark(second)


def test_bench_anchor_robotics_toolbox_puma560_accel(benchmark: BenchmarkFixture) -> None:
    """The issue's anchor, measured in the same run: rtb's 6-joint forward dynamics call."""
    import roboticstoolbox as rtb  # noqa: PLC0415  (test-only oracle, slow to import)

    robot = rtb.models.DH.Puma560()
    q, qd, tau = np.full(6, 0.1), np.zeros(6), np.zeros(6)
    describe(benchmark, "anchor: Robotics Toolbox `Puma560.accel` (6 joints)")
    benchmark(robot.accel, q, qd, tau)
