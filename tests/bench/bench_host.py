"""The host a benchmark ran on: what the machine is, how much of it the host gave, how fast.

On a virtual machine the hypervisor runs other guests on "our" cores; ``/proc/stat`` counts
the time a vCPU wanted to run and could not as *steal*. A graph benchmark taken while the host
steals 20 % of the CPUs is not comparable with one taken at 1 %, so each reports it.

Steal does not tell all: on this machine a fixed Python loop ran anywhere from 0.073 to
0.154 s within a few minutes with steal at 0–0.2 % (the vCPU's share of its physical core
varies unseen). :func:`python_speed_ms` times such a loop, so that each figure can be read
beside the speed of the minute it was taken in. :func:`describe_host` names the machine (CPU
model, cores, memory, OS, kernel, Python) and its load for the page the benchmarks write.
"""

from __future__ import annotations

import os
import platform
import time
from pathlib import Path

_STAT = Path("/proc/stat")
_CPUINFO = Path("/proc/cpuinfo")
_MEMINFO = Path("/proc/meminfo")
_OS_RELEASE = Path("/etc/os-release")


def cpu_ticks(stat: str) -> tuple[int, int]:
    """(steal, total) clock ticks of the aggregate ``cpu`` line of ``/proc/stat`` text.

    Fields: user nice system idle iowait irq softirq steal guest guest_nice; guest time is
    already inside user, so the total is the sum of the first eight.
    """
    fields = [int(v) for v in stat.splitlines()[0].split()[1:9]]
    return fields[7], sum(fields)


class StealMeter:
    """Steal time between construction and :meth:`percent` (None where /proc/stat is absent)."""

    def __init__(self) -> None:
        self._start = self._read()

    @staticmethod
    def _read() -> tuple[int, int] | None:
        try:
            return cpu_ticks(_STAT.read_text())
        except OSError:
            return None

    def percent(self) -> float | None:
        """Steal time since construction, % of all CPU time."""
        end = self._read()
        if self._start is None or end is None or end[1] == self._start[1]:
            return None
        return 100.0 * (end[0] - self._start[0]) / (end[1] - self._start[1])


def python_speed_ms(additions: int = 1_000_000, repeats: int = 3) -> float:
    """Milliseconds for ``additions`` integer additions in a Python loop, the fastest of
    ``repeats`` (lower = a faster host at this minute)."""
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        add_up(additions)
        best = min(best, time.perf_counter() - start)
    return best * 1e3


def add_up(additions: int) -> int:
    """0 + 1 + … + (additions − 1) in a plain Python loop: the work the speed probe times."""
    total = 0
    for i in range(additions):
        total += i
    return total


def cpu_model(cpuinfo: str) -> str | None:
    """The first ``model name`` of ``/proc/cpuinfo`` text (None if it has none)."""
    for line in cpuinfo.splitlines():
        key, _, value = line.partition(":")
        if key.strip() == "model name":
            return value.strip()
    return None


def memory_gib(meminfo: str) -> float | None:
    """``MemTotal`` of ``/proc/meminfo`` text (given in KiB) in GiB (None if absent)."""
    for line in meminfo.splitlines():
        if line.startswith("MemTotal:"):
            return int(line.split()[1]) / 2**20
    return None


def os_name(os_release: str) -> str | None:
    """``PRETTY_NAME`` of ``/etc/os-release`` text, unquoted (None if absent)."""
    for line in os_release.splitlines():
        key, _, value = line.partition("=")
        if key == "PRETTY_NAME":
            return value.strip().strip('"')
    return None


def _text(path: Path) -> str:
    try:
        return path.read_text()
    except OSError:
        return ""


def _load_1min() -> float | None:
    try:
        return os.getloadavg()[0]
    except OSError:
        return None


def describe_host() -> dict[str, str | int | float | None]:
    """This machine: CPU model, logical cores, memory (GiB), OS, kernel, Python, and its
    1-minute load average now (runnable processes; above the cores, some wait for a CPU)."""
    return {
        "cpu": cpu_model(_text(_CPUINFO)) or platform.processor() or None,
        "cores": os.cpu_count(),
        "memory_gib": memory_gib(_text(_MEMINFO)),
        "os": os_name(_text(_OS_RELEASE)) or platform.system(),
        "kernel": platform.release(),
        "python": f"{platform.python_implementation()} {platform.python_version()}",
        "load_1min": _load_1min(),
    }

