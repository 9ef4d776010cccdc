"""Loop timing statistics (puma_dsp.loopstats) on made-up callback and compute times."""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest

from puma_dsp.loopstats import LoopStats, LoopSummary

MS = 1_000_000  # ns
PERIOD = 5 * MS


def stats_of(callbacks_ns: list[int], period_ns: int = PERIOD) -> LoopStats:
    stats = LoopStats(period_ns)
    for t in callbacks_ns:
        stats.callback_at(t)
    return stats


def test_a_20_ms_gap_in_a_5_ms_loop_is_3_missed_periods() -> None:
    # Callbacks at 0, 5, 10, 30, 35 ms: intervals 5, 5, 20, 5 ms. The 20 ms one is
    # round(20/5) − 1 = 3 missed periods (the callbacks due at 15, 20, 25 ms); jitter
    # |interval − 5 ms| = 0, 0, 15, 0 ms, so the maximum is 15 ms and, with 4 values, the
    # 99th percentile is the ceil(0.99·4) = 4th smallest, 15 ms too.
    summary = stats_of([0, 5 * MS, 10 * MS, 30 * MS, 35 * MS]).summary()
    assert summary.missed == 3
    assert summary.jitter_max_ms == 15.0
    assert summary.jitter_p99_ms == 15.0


def test_the_99th_percentile_is_the_ceil_rank_of_the_sorted_jitter() -> None:
    # 200 intervals of 5 ms + j µs, j = 0 … 199 in shuffled order: sorted jitter 0 … 199 µs;
    # the 99th percentile is the ceil(0.99·200) = 198th smallest, 197 µs = 0.197 ms; the
    # maximum 0.199 ms; nothing missed (round(5.199/5) − 1 = 0).
    rng = np.random.default_rng(5)
    late_us = rng.permutation(200).tolist()
    times = [0]
    for j in late_us:
        times.append(times[-1] + PERIOD + j * 1000)
    summary = stats_of(times).summary()
    assert summary.missed == 0
    assert summary.jitter_p99_ms == pytest.approx(0.197, abs=1e-12)
    assert summary.jitter_max_ms == pytest.approx(0.199, abs=1e-12)


def test_early_callbacks_count_as_jitter_not_as_missed() -> None:
    # Intervals 3 and 7 ms: jitter 2 ms each; round(0.6) − 1 = 0 and round(1.4) − 1 = 0.
    summary = stats_of([0, 3 * MS, 10 * MS]).summary()
    assert summary.missed == 0
    assert summary.jitter_max_ms == 2.0


@pytest.mark.parametrize(
    ("interval_ns", "missed"),
    [
        (7_499_999, 0),  # just under half a period late
        (7_500_001, 1),  # just over: the callback due at 5 ms was missed
        (12_499_999, 1),
        (12_500_000, 1),  # exactly half late (2.5 periods): not more, so 1
        (12_500_001, 2),
        (20 * MS, 3),
    ],
)
def test_a_period_is_missed_when_a_callback_is_more_than_half_a_period_late(
    interval_ns: int, missed: int
) -> None:
    assert stats_of([0, interval_ns]).missed == missed


@pytest.mark.parametrize(("interval_ns", "missed"), [(7_500_000, 0), (17_500_000, 2)])
def test_a_callback_exactly_half_a_period_late_misses_nothing_more(
    interval_ns: int, missed: int
) -> None:
    # 7.5 ms: the callback due at 5 ms came exactly ½h late, not more: 0 missed.
    # 17.5 ms: those due at 5 and 10 ms were missed, the one due at 15 ms came exactly ½h
    # late: 2 missed.
    assert stats_of([0, interval_ns]).missed == missed


def test_compute_times_give_ticks_mean_and_max() -> None:
    # 1000, 3000, 8000 ns: 3 ticks, mean 4000 ns = 4 µs, max 8 µs.
    stats = LoopStats(PERIOD)
    for ns in (1000, 3000, 8000):
        stats.computed(ns)
    summary = stats.summary()
    assert (summary.ticks, summary.compute_mean_us, summary.compute_max_us) == (3, 4.0, 8.0)


def test_an_empty_loop_reports_zeros() -> None:
    assert LoopStats(PERIOD).summary() == LoopSummary(0, 0, 0.0, 0.0, 0.0, 0.0)


def test_one_callback_has_no_interval_yet() -> None:
    stats = stats_of([123 * MS])
    assert (stats.missed, stats.summary().jitter_max_ms) == (0, 0.0)


def test_the_summary_as_diagnostic_values() -> None:
    summary = LoopSummary(10, 2, 0.123456, 1.5, 12.34, 56.78)
    assert summary.as_values() == {
        "ticks": "10",
        "missed": "2",
        "jitter_p99_ms": "0.1235",
        "jitter_max_ms": "1.5000",
        "compute_mean_us": "12.3",
        "compute_max_us": "56.8",
    }


@pytest.mark.parametrize("period_ns", [0, -5 * MS])
def test_a_non_positive_period_is_refused(period_ns: int) -> None:
    with pytest.raises(ValueError, match=rf"loop period {period_ns} ns must be positive"):
        LoopStats(period_ns)


def test_callback_at_returns_the_interval_since_the_previous_callback() -> None:
    stats = LoopStats(5_000_000)
    # The first callback has no predecessor (0); then 5.2 ms and 20 ms later.
    assert [stats.callback_at(t) for t in (0, 5_200_000, 25_200_000)] == [0, 5_200_000, 20_000_000]


def test_a_long_run_reports_the_exact_maxima_and_mean_and_the_p99_to_the_microsecond() -> None:
    # 100 000 periods (8 min 20 s at 5 ms) of random lateness, 0.3 % of them 12–30 ms (kept
    # exactly beyond the 10 ms of bins): the maxima and the mean are exact, the 99th
    # percentile (the ⌈0.99·n⌉-th smallest jitter) is the exact one rounded down to 1 µs.
    rng = np.random.default_rng(7)
    late = rng.integers(0, 900_000, 100_000)
    late[rng.choice(100_000, 300, replace=False)] = rng.integers(12 * MS, 30 * MS, 300)
    compute = rng.integers(5_000, 60_000, 100_000)
    stats = LoopStats(PERIOD)
    t = 0
    stats.callback_at(t)
    for lateness, cost in zip(late.tolist(), compute.tolist(), strict=True):
        t += PERIOD + lateness
        stats.callback_at(t)
        stats.computed(cost)
    summary = stats.summary()
    jitter = np.sort(late)
    p99 = int(jitter[int(np.ceil(0.99 * len(jitter))) - 1])
    assert summary.jitter_p99_ms == pytest.approx((p99 // 1000) * 1e-3, abs=1e-12)
    assert summary.jitter_max_ms == pytest.approx(jitter[-1] * 1e-6, abs=1e-12)
    assert summary.compute_mean_us == pytest.approx(compute.mean() * 1e-3, rel=1e-12)
    assert summary.compute_max_us == pytest.approx(compute.max() * 1e-3, abs=1e-12)


def test_the_statistics_of_a_long_run_take_bounded_memory() -> None:
    # 100 000 periods with up to 0.9 ms of lateness add counts to at most 900 existing bins
    # (≈ 25 kB of int objects); keeping every sample would take 100 000 × 2 values (> 5 MB).
    stats = LoopStats(PERIOD)
    tracemalloc.start()
    try:
        before, _ = tracemalloc.get_traced_memory()
        t = 0
        for k in range(100_000):
            t += PERIOD + (k * 7919) % 900_000
            stats.callback_at(t)
            stats.computed(20_000)
        after, _ = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert after - before < 200_000
