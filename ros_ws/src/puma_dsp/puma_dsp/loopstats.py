"""Timing statistics of a periodic loop, as ros2_control's controller manager reports them.

Plain Python: the node feeds it the wall (steady) time of each timer callback and the compute
time of each tick; it reports ticks, missed periods, period jitter (|actual − nominal| period)
and compute time. A period is *missed* when a callback comes more than half a period late: k
are missed when the interval exceeds (k + ½) nominal periods past the one expected.

Constant time per tick and bounded memory, however long the run: the jitter goes into 1 µs
bins up to 10 ms (a longer one is kept exactly; such a period is missed anyway), the compute
times into a running sum and maximum. The 99th percentile is therefore exact to the 1 µs
below it; the maxima and the mean are exact.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class LoopSummary:
    """One report: counts, and times in ms (jitter) and µs (compute)."""

    ticks: int
    missed: int
    jitter_p99_ms: float
    jitter_max_ms: float
    compute_mean_us: float
    compute_max_us: float

    def as_values(self) -> dict[str, str]:
        """Key/value strings for a DiagnosticStatus."""
        return {
            "ticks": str(self.ticks),
            "missed": str(self.missed),
            "jitter_p99_ms": f"{self.jitter_p99_ms:.4f}",
            "jitter_max_ms": f"{self.jitter_max_ms:.4f}",
            "compute_mean_us": f"{self.compute_mean_us:.1f}",
            "compute_max_us": f"{self.compute_max_us:.1f}",
        }


BIN_NS = 1_000
"""Width of a jitter bin (ns): the 99th percentile's resolution."""
BINS = 10_000
"""Jitter bins (up to 10 ms); a longer jitter is kept exactly."""


class _Jitter:
    """Jitter values (ns ≥ 0): their count, maximum and a rank-based percentile."""

    def __init__(self) -> None:
        self.count = 0
        self.maximum = 0
        self._bins = [0] * BINS
        self._beyond: list[int] = []  # values of BINS·BIN_NS ns and more, exactly

    def add(self, value_ns: int) -> None:
        self.count += 1
        self.maximum = max(self.maximum, value_ns)
        index = value_ns // BIN_NS
        if index < BINS:
            self._bins[index] += 1
        else:
            self._beyond.append(value_ns)

    def percentile(self, fraction: float) -> int:
        """The ⌈fraction·n⌉-th smallest value, to the bin below it (ns; 0 with no values)."""
        if not self.count:
            return 0
        rank = min(self.count, max(1, math.ceil(fraction * self.count)))
        above = self.count - rank  # values larger than the one wanted
        beyond = sorted(self._beyond, reverse=True)
        if above < len(beyond):
            return beyond[above]
        seen = len(beyond)
        top = min(BINS - 1, self.maximum // BIN_NS)
        for index in range(top, -1, -1):  # from the top: the wanted rank is near it
            seen += self._bins[index]
            if seen > above:
                return index * BIN_NS
        return 0  # unreachable: every value is in a bin or beyond


class LoopStats:
    """Accumulates the timing of a loop with nominal period ``period_ns``."""

    def __init__(self, period_ns: int) -> None:
        if period_ns <= 0:
            raise ValueError(f"loop period {period_ns!r} ns must be positive")
        self._period = period_ns
        self._last_ns: int | None = None
        self._jitter = _Jitter()
        self._compute_sum_ns = 0
        self._compute_max_ns = 0
        self.ticks = 0
        self.missed = 0

    def callback_at(self, steady_ns: int) -> int:
        """A timer callback started at ``steady_ns`` (a monotonic clock, ns); the interval since
        the previous one (ns; 0 for the first)."""
        interval = 0
        if self._last_ns is not None:
            interval = steady_ns - self._last_ns
            self._jitter.add(abs(interval - self._period))
            # k periods are missed when the callback is more than (k + ½) periods late:
            # k = ceil((interval − 1.5·period)/period), in integer ns.
            self.missed += max(0, -((3 * self._period - 2 * interval) // (2 * self._period)))
        self._last_ns = steady_ns
        return interval

    def computed(self, compute_ns: int) -> None:
        """One tick's compute time (ns)."""
        self.ticks += 1
        self._compute_sum_ns += compute_ns
        self._compute_max_ns = max(self._compute_max_ns, compute_ns)

    def summary(self) -> LoopSummary:
        """The figures so far."""
        mean = self._compute_sum_ns / self.ticks if self.ticks else 0.0
        return LoopSummary(
            self.ticks,
            self.missed,
            self._jitter.percentile(0.99) * 1e-6,
            self._jitter.maximum * 1e-6,
            mean * 1e-3,
            self._compute_max_ns * 1e-3,
        )


__all__ = ["LoopStats", "LoopSummary"]
