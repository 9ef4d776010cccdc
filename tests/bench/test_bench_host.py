"""The benchmarks' host meters: steal time from the right field of ``/proc/stat``, the Python
speed probe, the machine's description; and the probe as a benchmark of its own, which carries
the description into the benchmarks' JSON (``make bench``)."""

from __future__ import annotations

import math
from typing import Any

from pytest_benchmark.fixture import BenchmarkFixture

from bench_figures import describe
from bench_host import (
    StealMeter,
    add_up,
    cpu_model,
    cpu_ticks,
    describe_host,
    memory_gib,
    os_name,
    python_speed_ms,
)

#: The probe's loop: the additions :func:`bench_host.python_speed_ms` times by default.
PROBE_ADDITIONS = 1_000_000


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


def test_the_probe_loop_adds_up() -> None:
    assert add_up(101) == 5050  # 0 + 1 + … + 100 = 100 · 101 / 2


def test_the_machine_is_read_from_cpuinfo_meminfo_and_os_release() -> None:
    cpuinfo = ("processor\t: 0\nvendor_id\t: AuthenticAMD\nmodel name\t: AMD EPYC 7B13\n\n"
               "processor\t: 1\nmodel name\t: AMD EPYC 7B13\n")
    assert cpu_model(cpuinfo) == "AMD EPYC 7B13"
    assert cpu_model("processor\t: 0\n") is None
    assert memory_gib("MemTotal:        8388608 kB\nMemFree: 1 kB\n") == 8.0  # 2**23 KiB
    assert memory_gib("") is None
    os_release = 'NAME="Debian GNU/Linux"\nPRETTY_NAME="Debian GNU/Linux 12 (bookworm)"\n'
    assert os_name(os_release) == "Debian GNU/Linux 12 (bookworm)"
    assert os_name("NAME=x\n") is None


def test_this_machine_has_a_description() -> None:
    host = describe_host()
    assert set(host) == {"cpu", "cores", "memory_gib", "os", "kernel", "python", "load_1min"}
    assert isinstance(host["python"], str) and host["python"]


def test_bench_host_speed_probe(benchmark: BenchmarkFixture) -> None:
    """How fast this host runs Python during the benchmarks (lower is faster)."""
    benchmark.extra_info["host"] = describe_host()
    describe(benchmark, "host-speed probe: 10⁶ integer additions in a Python loop",
             per="loop")
    pedantic: Any = benchmark.pedantic  # untyped in pytest-benchmark
    total = pedantic(add_up, (PROBE_ADDITIONS,), rounds=5, iterations=1)
    assert total == PROBE_ADDITIONS * (PROBE_ADDITIONS - 1) // 2  # n (n − 1) / 2
