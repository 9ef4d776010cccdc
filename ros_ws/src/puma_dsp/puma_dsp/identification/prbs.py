"""Pseudo-random binary sequence for exciting a joint during identification (§5.1.5, §8.4).

A maximal-length linear-feedback shift register of n bits steps through all 2ⁿ − 1 non-zero
states before repeating; its output bit, mapped to ±amplitude volts, is the PRBS. Over one
period it is +amplitude 2ⁿ⁻¹ times and −amplitude 2ⁿ⁻¹ − 1 times (mean amplitude/(2ⁿ − 1)),
and its periodic autocorrelation is amplitude² at lag 0 and −amplitude²/(2ⁿ − 1) at every
other lag: nearly white, so a PRBS of period M is persistently exciting of order M (enough
for any model with fewer than M parameters; the thesis's 2nd-order model needs 4).

Each register bit is held for ``clock`` samples. The spectrum is flat to within 3 dB up to
about 0.44/(clock·h) Hz; a slower clock puts more power at the low frequencies where a joint's
integrator and mechanical pole are (h = 5 ms: clock 1 → 88 Hz, clock 4 → 22 Hz). The period
is clock·(2ⁿ − 1) samples; choose n so that it is longer than the joint's settling time.

Feedback polynomials (Fibonacci register, XOR feedback; the maximal-length taps of Xilinx
application note XAPP052, each checked here by running a full period): see :data:`TAPS`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from puma_dsp.gains import GainError, check_value

TAPS: dict[int, tuple[int, ...]] = {
    2: (2, 1), 3: (3, 2), 4: (4, 3), 5: (5, 3), 6: (6, 5), 7: (7, 6), 8: (8, 6, 5, 4),
    9: (9, 5), 10: (10, 7), 11: (11, 9), 12: (12, 11, 10, 4), 13: (13, 12, 11, 8),
    14: (14, 13, 12, 2), 15: (15, 14), 16: (16, 15, 13, 4), 17: (17, 14), 18: (18, 11),
    19: (19, 18, 17, 14), 20: (20, 17),
}
"""Register length n → exponents of the feedback polynomial xⁿ + … + 1 (the taps)."""


def polynomial(bits: int) -> str:
    """The feedback polynomial of an n-bit register, e.g. ``"x^9 + x^5 + 1"``."""
    if bits not in TAPS:
        raise GainError(f"prbs register length is {bits!r}; it must be one of 2..20")
    return " + ".join(f"x^{t}" if t > 1 else "x" for t in TAPS[bits]) + " + 1"


class Prbs:
    """A maximal-length PRBS of ±``amplitude`` volts, one value per sample.

    Parameters
    ----------
    bits : int
        Register length n in 2..20: period 2ⁿ − 1 register steps (:data:`TAPS`).
    amplitude : float
        The output is ±amplitude (V), > 0.
    clock : int
        Samples each register bit is held, ≥ 1.
    seed : int
        The register's starting state, an integer in [1, 2ⁿ − 1]: the same seed always gives
        the same sequence; different seeds give time-shifted copies of it.
    """

    __slots__ = ("_amplitude", "_bits", "_clock", "_held", "_mask", "_seed", "_state")

    def __init__(self, bits: int = 9, amplitude: float = 1.0, clock: int = 1,
                 seed: int = 1) -> None:
        if isinstance(bits, bool) or bits not in TAPS:
            raise GainError(f"prbs register length is {bits!r}; it must be one of 2..20")
        self._bits = bits
        self._amplitude = check_value("prbs amplitude", amplitude, "V", positive=True)
        if isinstance(clock, bool) or not isinstance(clock, int) or clock < 1:
            raise GainError(f"prbs clock period is {clock!r} samples; it must be an integer >= 1")
        self._clock = clock
        top = (1 << bits) - 1
        if isinstance(seed, bool) or not isinstance(seed, int) or not 1 <= seed <= top:
            raise GainError(
                f"prbs seed is {seed!r}; it must be an integer in [1, {top}] (a non-zero "
                f"{bits}-bit state)"
            )
        self._seed = seed
        mask = 0
        for tap in TAPS[bits]:
            mask |= 1 << (bits - tap)
        self._mask = mask
        self._state = seed
        self._held = 0

    @property
    def bits(self) -> int:
        """The register length n."""
        return self._bits

    @property
    def polynomial(self) -> str:
        """The feedback polynomial, e.g. ``"x^9 + x^5 + 1"``."""
        return polynomial(self._bits)

    @property
    def period(self) -> int:
        """Samples before the output repeats: clock·(2ⁿ − 1)."""
        return self._clock * ((1 << self._bits) - 1)

    def reset(self) -> None:
        """Back to the seed state: the sequence starts again from its first sample."""
        self._state = self._seed
        self._held = 0

    def next(self) -> float:
        """The next sample (V): +amplitude for a register output bit of 1, −amplitude for 0."""
        state = self._state
        value = self._amplitude if state & 1 else -self._amplitude
        self._held += 1
        if self._held == self._clock:
            self._held = 0
            feedback = (state & self._mask).bit_count() & 1
            self._state = (state >> 1) | (feedback << (self._bits - 1))
        return value

    def sequence(self, n: int) -> NDArray[np.float64]:
        """The next ``n`` samples (V) as an array: the same values as n calls of :meth:`next`."""
        if isinstance(n, bool) or not isinstance(n, int) or n < 0:
            raise GainError(f"prbs sequence length is {n!r}; it must be an integer >= 0")
        total = self._held + n
        steps = total // self._clock  # register steps taken during these n samples
        state, mask, top = self._state, self._mask, self._bits - 1
        states = [state]
        for _ in range(steps):
            feedback = (state & mask).bit_count() & 1
            state = (state >> 1) | (feedback << top)
            states.append(state)
        index = (self._held + np.arange(n)) // self._clock
        bit = np.array(states, dtype=np.int64)[index] & 1
        self._state, self._held = state, total % self._clock
        return np.where(bit == 1, self._amplitude, -self._amplitude)

    def __repr__(self) -> str:
        return (f"Prbs(bits={self._bits}, amplitude={self._amplitude!r}, clock={self._clock}, "
                f"seed={self._seed})")


__all__ = ["TAPS", "Prbs", "polynomial"]
