"""Timing statistics of a periodic loop, as ros2_control's controller manager reports them.

Plain Python: the node feeds it the wall (steady) time of each timer callback and the compute
time of each tick; it reports ticks, missed periods, period jitter (|actual − nominal| period)
and compute time. A period is *missed* when a callback comes more than half a period late: k
are missed when the interval exceeds (k + ½) nominal periods past the one expected.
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


def _percentile(sorted_values: list[float], fraction: float) -> float:
    if not sorted_values:
        return 0.0
    rank = min(len(sorted_values) - 1, max(0, math.ceil(fraction * len(sorted_values)) - 1))
    return sorted_values[rank]


class LoopStats:
    """Accumulates the timing of a loop with nominal period ``period_ns``."""

    def __init__(self, period_ns: int) -> None:
        if period_ns <= 0:
            raise ValueError(f"loop period {period_ns!r} ns must be positive")
        self._period = period_ns
        self._last_ns: int | None = None
        self._jitter_ns: list[float] = []
        self._compute_ns: list[float] = []
        self.ticks = 0
        self.missed = 0

    def callback_at(self, steady_ns: int) -> int:
        """A timer callback started at ``steady_ns`` (a monotonic clock, ns); the interval since
        the previous one (ns; 0 for the first)."""
        interval = 0
        if self._last_ns is not None:
            interval = steady_ns - self._last_ns
            self._jitter_ns.append(abs(interval - self._period))
            # k periods are missed when the callback is more than (k + ½) periods late:
            # k = ceil((interval − 1.5·period)/period), in integer ns.
            self.missed += max(0, -((3 * self._period - 2 * interval) // (2 * self._period)))
        self._last_ns = steady_ns
        return interval

    def computed(self, compute_ns: int) -> None:
        """One tick's compute time (ns)."""
        self.ticks += 1
        self._compute_ns.append(compute_ns)

    def summary(self) -> LoopSummary:
        """The figures so far."""
        jitter = sorted(self._jitter_ns)
        compute = self._compute_ns
        mean = sum(compute) / len(compute) if compute else 0.0
        return LoopSummary(
            self.ticks,
            self.missed,
            _percentile(jitter, 0.99) * 1e-6,
            (jitter[-1] if jitter else 0.0) * 1e-6,
            mean * 1e-3,
            (max(compute) if compute else 0.0) * 1e-3,
        )


__all__ = ["LoopStats", "LoopSummary"]
