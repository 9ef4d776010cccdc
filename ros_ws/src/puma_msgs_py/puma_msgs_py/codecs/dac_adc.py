"""Motor volts ↔ 12-bit DAC word, potentiometer volts ↔ 12-bit ADC word (thesis §8.1.2, §8.2.2).

Pure numpy/stdlib; the hardware facts come in through :class:`DacSpec` and :class:`AdcSpec`.

DAC → amplifier → motor (the DSP's output path)
------------------------------------------------
The analog card's 12-bit DAC spans ±10 V (the PUMA amplifiers' input swing, §8.2.2) and drives
the power amplifier, modelled as a gain of 4 saturating at ±40 V (§4.3.4's motor-voltage bound;
joint 2 needs −13.7 V just to hold at q = 0, so the gain is needed).

* Word coding: **signed two's complement, −2048 … 2047**, word 0 = 0 V. (The register itself
  would take offset binary, word + 2048; signed is kept on the wire so that a zero/default word
  means 0 V, never −10 V, and plots read naturally.)
* 1 LSB = 20 V / 4096 = 4.8828125 mV at the DAC = 19.53125 mV at the motor.
  DAC volts = word·LSB, motor volts = clamp(4·word·LSB, ±40 V): word 2047 → +39.98 V,
  −2048 → −40 V (the usual bipolar asymmetry; the ±40 V rail never bites with the defaults).
* :func:`volts_to_dac_word` (the DSP side) divides the wanted motor volts by 4·LSB, **rounds
  to nearest, ties away from zero** (exact at ties, symmetric: −v gives −word), then **clamps**
  to −2048 … 2047 (a saturated law output is normal; the DSP writes the rail, never a wrapped
  word). Non-finite volts raise :class:`NonFiniteError` (the DSP must hold its output safe).
  Round trip: |dac_word_to_volts(volts_to_dac_word(v)) − v| ≤ ½·19.53125 mV inside the range,
  exact for v on the grid k·19.53125 mV.

ADC (potentiometer, §8.2)
-------------------------
A 12-bit ADC over 0 … 5 V (the pot runs between ground and +5 V): word = round((v − 0)/LSB)
with LSB = 5 V/4096 = 1.2207 mV, ties away from zero, clamped to 0 … 4095, so code k stands
for [k − ½, k + ½)·LSB and :func:`adc_word_to_volts` returns k·LSB. 5.0 V reads 4095. The
thesis needs 0.046 V per motor revolution; one LSB is 38 times finer.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Final

import numpy as np
import numpy.typing as npt

from puma_msgs_py.codecs._words import (
    as_word,
    as_word_array,
    round_half_away,
    round_half_away_array,
)
from puma_msgs_py.errors import NonFiniteError, SpecError

#: Resolution of the analog card's DAC and ADC channels (thesis §8.1.2).
DAC_BITS: Final = 12
ADC_BITS: Final = 12


def _check_bits(bits: int, what: str) -> None:
    if isinstance(bits, bool) or not isinstance(bits, int) or not 2 <= bits <= 24:
        raise SpecError(f"{what} bits {bits!r} is not an integer in 2..24")


def _check_positive(value: float, what: str) -> None:
    if not (math.isfinite(value) and value > 0.0):
        raise SpecError(f"{what} {value!r} is not a finite positive number")


@dataclass(frozen=True, slots=True)
class DacSpec:
    """The DAC channel and the power amplifier behind it.

    Parameters
    ----------
    bits
        DAC resolution (12; the original Unimation boards had 10).
    full_scale_volts
        The DAC spans ±full_scale_volts (10 V).
    amplifier_gain
        Motor volts per DAC volt (4).
    amplifier_limit_volts
        The amplifier saturates at ±amplifier_limit_volts (40 V).

    Derived: ``lsb_volts`` (DAC volts per word, 4.8828125 mV), ``motor_volts_per_lsb``
    (19.53125 mV), ``word_min`` / ``word_max`` (−2048 / 2047).
    """

    bits: int = DAC_BITS
    full_scale_volts: float = 10.0
    amplifier_gain: float = 4.0
    amplifier_limit_volts: float = 40.0
    lsb_volts: float = field(init=False, repr=False)
    motor_volts_per_lsb: float = field(init=False, repr=False)
    word_min: int = field(init=False, repr=False)
    word_max: int = field(init=False, repr=False)

    def __post_init__(self) -> None:
        _check_bits(self.bits, "DAC")
        _check_positive(self.full_scale_volts, "DAC full scale (V)")
        _check_positive(self.amplifier_gain, "amplifier gain")
        _check_positive(self.amplifier_limit_volts, "amplifier limit (V)")
        lsb = 2.0 * self.full_scale_volts / (1 << self.bits)
        object.__setattr__(self, "lsb_volts", lsb)
        object.__setattr__(self, "motor_volts_per_lsb", self.amplifier_gain * lsb)
        object.__setattr__(self, "word_min", -(1 << (self.bits - 1)))
        object.__setattr__(self, "word_max", (1 << (self.bits - 1)) - 1)


@dataclass(frozen=True, slots=True)
class AdcSpec:
    """An ADC channel over ``low_volts`` … ``high_volts`` (the pot: 0 … 5 V, 12 bits).

    Derived: ``lsb_volts`` = (high − low)/2**bits (1.2207 mV), ``word_max`` = 2**bits − 1.
    """

    bits: int = ADC_BITS
    low_volts: float = 0.0
    high_volts: float = 5.0
    lsb_volts: float = field(init=False, repr=False)
    word_max: int = field(init=False, repr=False)

    def __post_init__(self) -> None:
        _check_bits(self.bits, "ADC")
        if not (math.isfinite(self.low_volts) and math.isfinite(self.high_volts)):
            raise SpecError(f"ADC range {self.low_volts!r}..{self.high_volts!r} V is not finite")
        if self.high_volts <= self.low_volts:
            raise SpecError(f"ADC range {self.low_volts!r}..{self.high_volts!r} V is empty")
        object.__setattr__(self, "lsb_volts", (self.high_volts - self.low_volts) / (1 << self.bits))
        object.__setattr__(self, "word_max", (1 << self.bits) - 1)


# --- DAC, scalar fast path ------------------------------------------------------------------


def volts_to_dac_word(motor_volts: float, spec: DacSpec) -> int:
    """DAC word for the wanted motor volts: round(v/(gain·LSB)), ties away from 0, clamped.

    ``motor_volts`` in V at the motor (the control law's output); result in word_min…word_max.
    """
    x = motor_volts / spec.motor_volts_per_lsb
    if not math.isfinite(x):
        raise NonFiniteError(f"motor voltage {motor_volts!r} V is not finite")
    if x >= spec.word_max:
        return spec.word_max
    if x <= spec.word_min:
        return spec.word_min
    return round_half_away(x)


def dac_word_to_volts(word: int, spec: DacSpec) -> float:
    """Motor volts from a DAC word: clamp(gain·word·LSB, ±limit). Words outside the range raise."""
    if type(word) is not int or not spec.word_min <= word <= spec.word_max:
        word = as_word(word, spec.word_min, spec.word_max, "DAC word")
    volts = word * spec.motor_volts_per_lsb
    limit = spec.amplifier_limit_volts
    return limit if volts > limit else -limit if volts < -limit else volts


def volts_to_dac_words(motor_volts: npt.ArrayLike, spec: DacSpec) -> npt.NDArray[np.int64]:
    """Array form of :func:`volts_to_dac_word`."""
    v = np.asarray(motor_volts, dtype=np.float64)
    x = v / spec.motor_volts_per_lsb
    finite = np.isfinite(x)
    if not np.all(finite):
        bad = float(v[~finite].ravel()[0]) if v.ndim else float(v)
        raise NonFiniteError(f"motor voltage {bad!r} V is not finite")
    clamped = np.clip(x, spec.word_min, spec.word_max)
    return round_half_away_array(clamped).astype(np.int64)


def dac_words_to_volts(words: npt.ArrayLike, spec: DacSpec) -> npt.NDArray[np.float64]:
    """Array form of :func:`dac_word_to_volts`."""
    w = as_word_array(words, spec.word_min, spec.word_max, "DAC word")
    limit = spec.amplifier_limit_volts
    return np.clip(w * spec.motor_volts_per_lsb, -limit, limit)


# --- ADC ------------------------------------------------------------------------------------


def volts_to_adc_word(volts: float, spec: AdcSpec) -> int:
    """ADC word of an input voltage (V): round((v − low)/LSB), ties away from 0, clamped."""
    x = (volts - spec.low_volts) / spec.lsb_volts
    if not math.isfinite(x):
        raise NonFiniteError(f"ADC input {volts!r} V is not finite")
    if x >= spec.word_max:
        return spec.word_max
    if x <= 0.0:
        return 0
    return round_half_away(x)


def adc_word_to_volts(word: int, spec: AdcSpec) -> float:
    """Input voltage (V) at the centre of ADC code ``word``: low + word·LSB."""
    if type(word) is not int or not 0 <= word <= spec.word_max:
        word = as_word(word, 0, spec.word_max, "ADC word")
    return spec.low_volts + word * spec.lsb_volts


def volts_to_adc_words(volts: npt.ArrayLike, spec: AdcSpec) -> npt.NDArray[np.int64]:
    """Array form of :func:`volts_to_adc_word`."""
    v = np.asarray(volts, dtype=np.float64)
    x = (v - spec.low_volts) / spec.lsb_volts
    finite = np.isfinite(x)
    if not np.all(finite):
        bad = float(v[~finite].ravel()[0]) if v.ndim else float(v)
        raise NonFiniteError(f"ADC input {bad!r} V is not finite")
    return round_half_away_array(np.clip(x, 0.0, spec.word_max)).astype(np.int64)


def adc_words_to_volts(words: npt.ArrayLike, spec: AdcSpec) -> npt.NDArray[np.float64]:
    """Array form of :func:`adc_word_to_volts`."""
    w = as_word_array(words, 0, spec.word_max, "ADC word")
    return (w * spec.lsb_volts + spec.low_volts).astype(np.float64, copy=False)


__all__ = [
    "ADC_BITS",
    "DAC_BITS",
    "AdcSpec",
    "DacSpec",
    "adc_word_to_volts",
    "adc_words_to_volts",
    "dac_word_to_volts",
    "dac_words_to_volts",
    "volts_to_adc_word",
    "volts_to_adc_words",
    "volts_to_dac_word",
    "volts_to_dac_words",
]
