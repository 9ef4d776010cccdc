"""What a benchmark declares for ``docs/performance.md``: what it measures and its goals.

A benchmark calls :func:`describe`; the declaration goes into its ``extra_info``, hence into
pytest-benchmark's JSON, from which ``write_performance.py`` writes the page. :data:`FIGURES`
names every figure the page knows (label and unit); a goal names one of them. Times are in
seconds here; the page picks ns, µs, ms or s for each row.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Final, Literal, NamedTuple

if TYPE_CHECKING:
    from pytest_benchmark.fixture import BenchmarkFixture


class Figure(NamedTuple):
    """One kind of figure on the page: its label in the table and its unit."""

    label: str
    unit: str


#: Every figure the page can show, by the key that goals and ``extra_info`` use.
FIGURES: Final[dict[str, Figure]] = {
    "time_s": Figure("time per {per}", "s"),
    "msgs_per_s": Figure("messages per second", "msg/s"),
    "cases_per_s": Figure("cases per second", "cases/s"),
    "efficiency": Figure("efficiency: cases per second / (workers × one process's)", "1"),
    "real_time_factor": Figure("real-time factor (simulated s per wall s)", "×"),
    "jitter_p99_ms": Figure("DSP period jitter, p99 of the worst DSP", "ms"),
    "jitter_max_ms": Figure("DSP period jitter, max of the worst DSP", "ms"),
    "missed_pct": Figure("missed periods, the DSPs together", "%"),
    "peak_rss_mb": Figure("peak RSS of the largest process", "MB"),
    "rss_growth_pct": Figure("RSS growth after minute 1, the largest", "%"),
    "late_pct": Figure("messages published more than 5 ms late", "%"),
    "finished_runs": Figure("runs that finished with no fault", "runs"),
    "fault_count": Figure("fault events (the first ends the run)", "faults"),
    "longest_callback_ms": Figure("longest callback of the slowest node", "ms"),
    "worst_late_ms": Figure("the latest message's delay", "ms"),
    "ready_s": Figure("from the command's start to the arm ready (median)", "s"),
    "overhead_s": Figure("the command's wall time less its loop's (median)", "s"),
}

Op = Literal["<=", ">="]
Goal = tuple[Op, float]


def at_most(value: float) -> Goal:
    """The goal ``figure ≤ value`` (in the figure's unit; seconds for ``time_s``)."""
    return ("<=", value)


def at_least(value: float) -> Goal:
    """The goal ``figure ≥ value`` (in the figure's unit)."""
    return (">=", value)


def describe(
    benchmark: BenchmarkFixture,
    what: str,
    goals: Mapping[str, Goal] | None = None,
    per: str | None = "call",
    per_count: int = 1,
    workers: int | None = None,
) -> None:
    """Declare ``what`` the benchmark measures and its ``goals`` (figure key → goal).

    ``per``: what one timed call's time is reported per (``"step"``), with ``per_count`` of them
    in one call; None for a benchmark whose run time is no figure (the soak's fixed length).
    ``per="case"`` adds cases per second; ``workers``: how many processes computed them (the
    file's benchmark with 1 is the reference of the others' efficiency).
    """
    unknown = sorted(set(goals or {}) - set(FIGURES))
    if unknown:
        raise ValueError(f"Unknown figure {unknown[0]!r}; expected one of {', '.join(FIGURES)}")
    if per_count < 1:
        raise ValueError(f"per_count must be at least 1, not {per_count}")
    benchmark.extra_info.update({
        "what": what,
        "per": per,
        "per_count": per_count,
        "workers": workers,
        "goals": {name: list(goal) for name, goal in (goals or {}).items()},
    })
