"""Control-law benchmarks (``make bench``): one ``step`` of every registered law, joint 2.

Goal (issue: chapter-4 laws): every law's step ≤ 30 µs median in Python. Anchor: the thesis's
µPD77230 ran computed torque in 0.45–0.74 ms per sample. No timing is asserted.
"""

from __future__ import annotations

import pytest
from pytest_benchmark.fixture import BenchmarkFixture

from puma_dsp.laws import Reference, law_names, make_law


@pytest.mark.parametrize("name", law_names())
def test_bench_one_step_of_each_law(name: str, benchmark: BenchmarkFixture) -> None:
    law = make_law(name, 2)
    reference = Reference(0.1, 0.2, 0.0)
    benchmark(law.step, 0.0995, reference)
