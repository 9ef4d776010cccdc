"""The maximal-length PRBS used to excite the joints for identification (§5.1.5, §8.4)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from numpy.lib.stride_tricks import sliding_window_view
from numpy.testing import assert_array_equal

from puma_dsp.gains import GainError
from puma_dsp.identification.prbs import TAPS, Prbs, polynomial


@pytest.mark.parametrize("bits", sorted(TAPS))
def test_register_visits_every_non_zero_state_so_the_period_is_2n_minus_1(bits: int) -> None:
    # An n-bit Fibonacci register's next n outputs are its state, so the M = 2ⁿ − 1 windows of
    # n consecutive outputs are the states visited. All distinct and none all-zero (the
    # all-zero state would lock up) ⇒ every non-zero state once: maximal length, period M.
    m = (1 << bits) - 1
    x = Prbs(bits=bits).sequence(m + bits - 1) > 0
    windows = sliding_window_view(x, bits) @ (1 << np.arange(bits, dtype=np.int64))
    assert len(windows) == m
    assert len(np.unique(windows)) == m
    assert windows.min() > 0


@pytest.mark.parametrize("bits", [3, 7, 10])
def test_sequence_repeats_after_exactly_one_period(bits: int) -> None:
    m = (1 << bits) - 1
    x = Prbs(bits=bits, amplitude=2.5).sequence(3 * m)
    assert_array_equal(x[:m], x[m:2 * m])
    assert_array_equal(x[:m], x[2 * m:])
    # no shorter period: the minimal period divides m, so its proper divisors suffice
    for d in (d for d in range(1, m) if m % d == 0):
        assert not np.array_equal(x[:m - d], x[d:m])


@pytest.mark.parametrize("bits", [4, 9, 12])
def test_one_period_is_balanced_plus_minus_amplitude(bits: int) -> None:
    # 2ⁿ⁻¹ states have output bit 1, 2ⁿ⁻¹ − 1 have 0: one more +A than −A, sum = +A.
    amplitude = 3.0
    x = Prbs(bits=bits, amplitude=amplitude, seed=5).sequence((1 << bits) - 1)
    assert set(np.unique(x)) == {-amplitude, amplitude}
    assert int(np.sum(x > 0)) == 1 << (bits - 1)
    assert int(np.sum(x < 0)) == (1 << (bits - 1)) - 1
    assert float(np.sum(x)) == amplitude


def test_periodic_autocorrelation_is_nearly_white() -> None:
    # m-sequence property: R(0) = A², R(τ) = −A²/M for τ = 1 … M − 1 (M = 127, A = 2).
    m, amplitude = 127, 2.0
    x = Prbs(bits=7, amplitude=amplitude).sequence(m)
    r = np.array([np.dot(x, np.roll(x, tau)) / m for tau in range(m)])
    assert r[0] == pytest.approx(amplitude**2)
    np.testing.assert_allclose(r[1:], -amplitude**2 / m, atol=1e-12)


@pytest.mark.parametrize("clock", [1, 3, 8])
def test_clock_holds_each_bit_and_stretches_the_period(clock: int) -> None:
    slow = Prbs(bits=5, clock=clock, seed=9)
    fast = Prbs(bits=5, clock=1, seed=9)
    assert slow.period == clock * 31
    assert_array_equal(slow.sequence(31 * clock), np.repeat(fast.sequence(31), clock))


@pytest.mark.parametrize("clock", [1, 4])
def test_sequence_gives_the_same_samples_as_next_in_any_chunks(clock: int) -> None:
    by_next = Prbs(bits=6, amplitude=0.5, clock=clock, seed=17)
    by_chunks = Prbs(bits=6, amplitude=0.5, clock=clock, seed=17)
    expected = [by_next.next() for _ in range(200)]
    chunks = [by_chunks.sequence(n) for n in (1, 0, 7, 3, 89, 100)]
    assert_array_equal(np.concatenate(chunks), expected)
    assert by_chunks.next() == by_next.next()


def test_same_seed_same_sequence_and_reset_replays_it() -> None:
    a, b = Prbs(bits=9, seed=77), Prbs(bits=9, seed=77)
    first = a.sequence(600)
    assert_array_equal(first, b.sequence(600))
    a.reset()
    assert_array_equal(a.sequence(600), first)


def test_other_seeds_give_time_shifted_copies() -> None:
    # Every non-zero state lies on the one cycle, so a seed only chooses the starting point.
    m = 31
    base = Prbs(bits=5, seed=1).sequence(m)
    other = Prbs(bits=5, seed=22).sequence(m)
    assert not np.array_equal(base, other)
    assert any(np.array_equal(np.roll(base, -s), other) for s in range(m))


def test_polynomials_are_stated_per_register_length() -> None:
    assert polynomial(9) == "x^9 + x^5 + 1"
    assert Prbs(bits=8).polynomial == "x^8 + x^6 + x^5 + x^4 + 1"
    assert polynomial(2) == "x^2 + x + 1"


def test_next_values_are_plus_or_minus_amplitude_floats() -> None:
    gen = Prbs(bits=3, amplitude=1.5)
    values = [gen.next() for _ in range(7)]
    assert all(isinstance(v, float) and abs(v) == 1.5 for v in values)
    assert not any(math.isnan(v) for v in values)


@pytest.mark.parametrize(
    ("options", "match"),
    [
        ({"bits": 1}, "register length is 1"),
        ({"bits": 21}, "register length is 21"),
        ({"bits": True}, "register length is True"),
        ({"amplitude": 0.0}, "amplitude is 0.0 V"),
        ({"amplitude": math.inf}, "amplitude is inf V"),
        ({"clock": 0}, "clock period is 0 samples"),
        ({"clock": 2.0}, "clock period is 2.0 samples"),
        ({"bits": 4, "seed": 0}, r"seed is 0; it must be an integer in \[1, 15\]"),
        ({"bits": 4, "seed": 16}, "seed is 16"),
    ],
)
def test_bad_arguments_raise_gain_error_naming_the_value(options: dict[str, Any],
                                                         match: str) -> None:
    with pytest.raises(GainError, match=match):
        Prbs(**options)


def test_bad_sequence_length_raises() -> None:
    with pytest.raises(GainError, match="sequence length is -1"):
        Prbs().sequence(-1)
    with pytest.raises(GainError, match="register length is 30"):
        polynomial(30)
