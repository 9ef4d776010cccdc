"""Joint angle ↔ incremental-encoder count ↔ 16-bit counter word (thesis §8.2, §8.2.1).

Pure numpy/stdlib; the hardware facts come in through :class:`EncoderSpec` (built from the
parameters the lead keeps in puma_sim's YAML).

Terms
-----
*count*
    The signed, unwrapped number of encoder state changes since the counter was last zeroed
    (an index-pulse reset at homing), as a Python ``int``.
*word*
    What the 16-bit up/down counter holds: ``count mod 65536``, 0 … 65535. The board publishes
    words; the DSP unwraps them into counts (:func:`unwrap`, :class:`CountUnwrapper`).

Relation to the shaft (stated once, used everywhere)
----------------------------------------------------
The encoder sits on the motor shaft, θm = N·q (N = gear ratio, motor rad per joint rad). In
state units x = (q − q_zero)·N·S/(2π) with S state changes per motor revolution (1000; 800 on
joint 2), the counter reads::

    count = floor(x + 1/2)

An up/down counter is a floor of shaft position over its state edges; the edges sit half a
state either side of the zero, because the reset happens *during* the index-gated state, not on
an edge. So count c covers x ∈ [c − ½, c + ½), and :func:`count_to_joint_angle` returns the
state's centre, q_zero + c/(N·S/2π): decoding is exact at the grid and within half a count of
the true angle. (With edges *at* the zero, an arm resting at the home angle would read 0 or −1
count on the slightest sag — about 1 V of PID output with the thesis gains.)

Resolution: 2π/(N·S) = 1.0035e-4, 7.285e-5, 1.170e-4 rad per count for joints 1–3
(N = 62.6111, 107.815, 53.7063). Joint 2's 270° range is 64 689 counts, 847 short of 65 536.

Unwrapping assumes the shaft moves less than half a modulus (32 768 counts, ≈ 33 motor
revolutions) between two readings; a jump of exactly 32 768 is taken as −32 768.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Final

import numpy as np
import numpy.typing as npt

from puma_msgs_py.codecs._words import as_word, as_word_array
from puma_msgs_py.errors import NonFiniteError, SpecError, WordRangeError

#: Width of the interface card's up/down counters (thesis §8.2.1: four cascaded 4-bit counters).
ENCODER_BITS: Final = 16


def _check_bits(bits: int) -> None:
    if isinstance(bits, bool) or not isinstance(bits, int) or not 2 <= bits <= 32:
        raise SpecError(f"counter bits {bits!r} is not an integer in 2..32")


@dataclass(frozen=True, slots=True)
class EncoderSpec:
    """One joint's encoder: states per motor revolution, gear ratio, counter width.

    Parameters
    ----------
    states_per_rev
        Encoder state changes per motor revolution (A/B quadrature edges): 1000, joint 2: 800.
    gear_ratio
        N, motor radians per joint radian (> 0): 62.6111, 107.815, 53.7063.
    bits
        Counter width, 16 on the thesis's card.

    Derived: ``counts_per_rad`` = S·N/(2π) (counts per joint radian), ``rad_per_count``
    (its inverse, joint rad), ``modulus`` = 2**bits.
    """

    states_per_rev: int
    gear_ratio: float
    bits: int = ENCODER_BITS
    counts_per_rad: float = field(init=False, repr=False)
    rad_per_count: float = field(init=False, repr=False)
    modulus: int = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if (
            isinstance(self.states_per_rev, bool)
            or not isinstance(self.states_per_rev, int)
            or self.states_per_rev <= 0
        ):
            raise SpecError(f"states_per_rev {self.states_per_rev!r} is not a positive integer")
        if not (math.isfinite(self.gear_ratio) and self.gear_ratio > 0.0):
            raise SpecError(f"gear_ratio {self.gear_ratio!r} is not a finite positive number")
        _check_bits(self.bits)
        cpr = self.states_per_rev * self.gear_ratio / (2.0 * math.pi)
        object.__setattr__(self, "counts_per_rad", cpr)
        object.__setattr__(self, "rad_per_count", 1.0 / cpr)
        object.__setattr__(self, "modulus", 1 << self.bits)


# --- scalar fast path (the 200 Hz loop) ----------------------------------------------------


def joint_angle_to_count(q: float, spec: EncoderSpec, q_zero: float = 0.0) -> int:
    """Unwrapped count for joint angle ``q`` (rad): floor((q − q_zero)·S·N/(2π) + ½).

    ``q_zero`` is the joint angle (rad) at which the counter was zeroed. Thesis §8.2.1.
    """
    x = (q - q_zero) * spec.counts_per_rad
    if not math.isfinite(x):
        raise NonFiniteError(f"joint angle {q!r} rad (zero {q_zero!r}) is not finite")
    return math.floor(x + 0.5)


def count_to_joint_angle(count: int, spec: EncoderSpec, q_zero: float = 0.0) -> float:
    """Joint angle (rad) at the centre of count ``count``: q_zero + count·2π/(S·N)."""
    return q_zero + count * spec.rad_per_count


def wrap(count: int, bits: int = ENCODER_BITS) -> int:
    """Counter word holding ``count``: count mod 2**bits (0 … 65535 for 16 bits)."""
    return count % (1 << bits)


def joint_angle_to_word(q: float, spec: EncoderSpec, q_zero: float = 0.0) -> int:
    """What the 16-bit counter reads at joint angle ``q`` (rad): wrap(joint_angle_to_count)."""
    return joint_angle_to_count(q, spec, q_zero) % spec.modulus


def unwrap(prev: int, word: int, bits: int = ENCODER_BITS) -> int:
    """Unwrapped count nearest ``prev`` whose low ``bits`` bits equal ``word``.

    ``prev`` is the previous unwrapped count; ``word`` the new counter reading (0 … 2**bits−1).
    The step is taken in [−2**(bits−1), 2**(bits−1)): e.g. prev 65535, word 0 → 65536;
    prev 0, word 65535 → −1. Stateless; raises :class:`WordRangeError` for a bad word.
    """
    modulus = 1 << bits
    if type(word) is not int or not 0 <= word < modulus:
        word = as_word(word, 0, modulus - 1, "counter word")
    step = (word - prev) % modulus
    if step >= modulus >> 1:
        step -= modulus
    return prev + step


class CountUnwrapper:
    """Tracks the previous count and unwraps each new counter word (one per joint, in the DSP).

    Starts from ``count`` (default 0, the counter's value right after an index reset), so the
    first word is read relative to it: word 65535 → −1.
    """

    __slots__ = ("_bits", "_count")

    def __init__(self, count: int = 0, bits: int = ENCODER_BITS) -> None:
        _check_bits(bits)
        self._bits = bits
        self._count = int(count)

    @property
    def count(self) -> int:
        """The last unwrapped count."""
        return self._count

    def update(self, word: int) -> int:
        """Unwrap ``word`` against the previous count, remember and return the new count."""
        self._count = unwrap(self._count, word, self._bits)
        return self._count

    def reset(self, count: int = 0) -> None:
        """Restart from ``count`` (call when the board's counter is zeroed by an index pulse)."""
        self._count = int(count)


# --- array path (offline analysis, long records) -------------------------------------------


def joint_angles_to_counts(
    q: npt.ArrayLike, spec: EncoderSpec, q_zero: float = 0.0
) -> npt.NDArray[np.int64]:
    """Array form of :func:`joint_angle_to_count` (same rule, int64 result)."""
    angles = np.asarray(q, dtype=np.float64)
    x = (angles - q_zero) * spec.counts_per_rad
    finite = np.isfinite(x)
    if not np.all(finite):
        bad = float(angles[~finite].ravel()[0]) if angles.ndim else float(angles)
        raise NonFiniteError(f"joint angle {bad!r} rad (zero {q_zero!r}) is not finite")
    return np.floor(x + 0.5).astype(np.int64)


def counts_to_joint_angles(
    counts: npt.ArrayLike, spec: EncoderSpec, q_zero: float = 0.0
) -> npt.NDArray[np.float64]:
    """Array form of :func:`count_to_joint_angle`."""
    angles = np.asarray(counts, dtype=np.int64) * spec.rad_per_count + q_zero
    return angles.astype(np.float64, copy=False)


def wrap_counts(counts: npt.ArrayLike, bits: int = ENCODER_BITS) -> npt.NDArray[np.int64]:
    """Array form of :func:`wrap`: counts mod 2**bits."""
    return np.mod(np.asarray(counts, dtype=np.int64), 1 << bits)


def unwrap_words(
    words: npt.ArrayLike, start: int = 0, bits: int = ENCODER_BITS
) -> npt.NDArray[np.int64]:
    """Unwrap a sequence of counter words, the first relative to ``start`` (an unwrapped count).

    Same rule as :func:`unwrap` applied along the sequence (1-D).
    """
    modulus = 1 << bits
    w = as_word_array(words, 0, modulus - 1, "counter word")
    if w.ndim != 1:
        raise WordRangeError(f"counter words must be a 1-D sequence, got shape {w.shape}")
    half = modulus >> 1
    steps = (np.diff(w, prepend=np.int64(start)) + half) % modulus - half
    return np.int64(start) + np.cumsum(steps)


__all__ = [
    "ENCODER_BITS",
    "CountUnwrapper",
    "EncoderSpec",
    "count_to_joint_angle",
    "counts_to_joint_angles",
    "joint_angle_to_count",
    "joint_angle_to_word",
    "joint_angles_to_counts",
    "unwrap",
    "unwrap_words",
    "wrap",
    "wrap_counts",
]
