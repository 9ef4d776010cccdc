"""The benchmarks' host meters: steal time from the right field of ``/proc/stat``, and the
Python speed probe."""

from __future__ import annotations

import math

from bench_host import StealMeter, cpu_ticks, python_speed_ms


def test_steal_is_the_eighth_field_and_guest_time_is_not_counted_twice() -> None:
    # user nice system idle iowait irq softirq steal guest guest_nice: steal 7; the total
    # 1+2+3+4+5+6+7+7 = 35 leaves out guest (9, 10), already inside user.
    stat = "cpu  1 2 3 4 5 6 7 7 9 10\ncpu0 1 2 3 4 5 6 7 7 9 10\n"
    assert cpu_ticks(stat) == (7, 35)


def test_a_meter_gives_a_percentage_or_none() -> None:
    steal = StealMeter().percent()  # no tick may have passed: None; else 0..100
    assert steal is None or 0.0 <= steal <= 100.0


def test_the_speed_probe_gives_a_finite_positive_time() -> None:
    ms = python_speed_ms(additions=1000, repeats=2)  # the faster of two timed loops
    assert math.isfinite(ms) and ms > 0.0
