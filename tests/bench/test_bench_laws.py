"""Control-law benchmarks (``make bench``): every registered law's ``step``, joint 2, closed loop.

Each law is stepped through the (measurement, reference) samples of its own standard run
(offline, ideal sensors), so an adaptive law's estimator sees real excitation and takes its
usual branches (not a repeated sample, which its excitation test would skip). One benchmark
call is ``CHUNK`` steps; the figure per step is the call's time / ``CHUNK``.

Goals: chapter-4 laws ≤ 30 µs, RLS-based laws and computed torque (one joint's row) ≤ 60 µs
median per step. Anchor: the thesis's µPD77230 ran computed torque in 0.45-0.74 ms per
sample. No timing is asserted.
"""

from __future__ import annotations

import pytest
from pytest_benchmark.fixture import BenchmarkFixture

from bench_figures import at_most, describe
from puma_bringup.offline import build_controllers, run_offline
from puma_bringup.options import RunOptions
from puma_dsp.laws import Reference, law_info, law_names, make_law

CHUNK = 100
JOINT = 2


def closed_loop_samples(name: str) -> list[tuple[float, Reference]]:
    """Joint 2's (measured angle, reference) at every sample of ``name``'s standard move."""
    record = run_offline(RunOptions(law=name, sensors="ideal"))
    plan = record.plan
    table = build_controllers(plan)[JOINT - 1].table
    assert table is not None
    q = record.q[:, JOINT - 1].tolist()
    return [(q[k], table.at(k * plan.h_ns)) for k in range(plan.start_step, plan.last_step + 1)]


@pytest.mark.parametrize("name", law_names())
def test_bench_100_closed_loop_steps_of_each_law(name: str, benchmark: BenchmarkFixture) -> None:
    samples = closed_loop_samples(name)
    law = make_law(name, JOINT)
    position = [0]

    def chunk() -> None:
        k = position[0]
        if k + CHUNK > len(samples):  # back to the start of the move, as a fresh law
            law.reset()
            k = 0
        for measurement, reference in samples[k : k + CHUNK]:
            law.step(measurement, reference)
        position[0] = k + CHUNK

    section = law_info(name).section
    goal = at_most(30e-6 if section.startswith("4.") else 60e-6)  # chapter 4: fixed laws
    describe(benchmark, f"`{name}` (§{section}), joint 2: one `step`", {"time_s": goal},
             per="step", per_count=CHUNK)
    benchmark(chunk)
