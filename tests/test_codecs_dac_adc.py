"""DAC and ADC codecs: motor volts ↔ 12-bit DAC word through the ×4 amplifier, pot ↔ ADC."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from puma_msgs_py.codecs.dac_adc import (
    AdcSpec,
    DacSpec,
    adc_word_to_volts,
    adc_words_to_volts,
    dac_word_to_volts,
    dac_words_to_volts,
    volts_to_adc_word,
    volts_to_adc_words,
    volts_to_dac_word,
    volts_to_dac_words,
)
from puma_msgs_py.errors import NonFiniteError, SpecError, WordRangeError

DAC = DacSpec()  # 12 bits over ±10 V, ×4 amplifier, ±40 V rails
ADC = AdcSpec()  # 12 bits over 0..5 V
MOTOR_LSB = 4 * 20.0 / 4096  # 0.01953125 V at the motor per DAC word


def test_dac_lsb_is_4_883_mv_and_19_53_mv_at_the_motor() -> None:
    # 20 V / 2¹² = 4.8828125 mV (thesis's 4.883 mV); × 4 = 19.53125 mV; both exact in binary.
    assert DAC.lsb_volts == 0.0048828125
    assert DAC.motor_volts_per_lsb == MOTOR_LSB == 0.01953125
    assert (DAC.word_min, DAC.word_max) == (-2048, 2047)


def test_word_zero_is_zero_volts_in_the_signed_coding() -> None:
    assert dac_word_to_volts(0, DAC) == 0.0
    assert volts_to_dac_word(0.0, DAC) == 0
    assert volts_to_dac_word(-0.0, DAC) == 0


def test_volts_to_word_to_volts_is_within_half_an_lsb_inside_the_range() -> None:
    v = np.linspace(-40.0, 2047 * MOTOR_LSB, 400_001)
    back = dac_words_to_volts(volts_to_dac_words(v, DAC), DAC)
    assert np.max(np.abs(back - v)) <= 0.5 * MOTOR_LSB
    assert np.max(np.abs(back - v)) > 0.49 * MOTOR_LSB  # the bound is tight


def test_every_word_round_trips_exactly() -> None:
    # word·19.53125 mV is exact in binary, and so is its division by 19.53125 mV.
    words = np.arange(-2048, 2048)
    np.testing.assert_array_equal(volts_to_dac_words(dac_words_to_volts(words, DAC), DAC), words)
    assert all(volts_to_dac_word(dac_word_to_volts(w, DAC), DAC) == w for w in range(-2048, 2048))


@pytest.mark.parametrize(
    ("lsbs", "word"),
    [
        (0.5, 1),  # ties go away from zero ...
        (-0.5, -1),
        (1.5, 2),
        (2.5, 3),  # ... not to even (round-half-even would give 2)
        (-2.5, -3),
        (2.4999, 2),
        (-2.5001, -3),
    ],
)
def test_rounding_is_to_nearest_with_ties_away_from_zero(lsbs: float, word: int) -> None:
    assert volts_to_dac_word(lsbs * MOTOR_LSB, DAC) == word
    assert volts_to_dac_words([lsbs * MOTOR_LSB], DAC).tolist() == [word]


def test_joint_2_holding_voltage_quantises_to_word_minus_701() -> None:
    # Holding q = 0 needs −13.69 V on joint 2: −13.69/0.01953125 = −700.93 → −701,
    # which drives −701 · 0.01953125 = −13.69140625 V.
    assert volts_to_dac_word(-13.69, DAC) == -701
    assert dac_word_to_volts(-701, DAC) == -13.69140625


@pytest.mark.parametrize(
    ("volts", "word"),
    [(40.0, 2047), (39.99, 2047), (1e9, 2047), (-40.0, -2048), (-40.5, -2048), (-1e300, -2048)],
)
def test_volts_beyond_the_rails_clamp_to_the_end_words(volts: float, word: int) -> None:
    assert volts_to_dac_word(volts, DAC) == word
    assert volts_to_dac_words([volts], DAC).tolist() == [word]


def test_end_words_drive_39_98_and_minus_40_volts() -> None:
    # 2047 · 0.01953125 = 39.98046875 V; −2048 · 0.01953125 = −40 V (bipolar asymmetry).
    assert dac_word_to_volts(2047, DAC) == 39.98046875
    assert dac_word_to_volts(-2048, DAC) == -40.0


def test_amplifier_saturation_clips_the_motor_voltage() -> None:
    # A weaker amplifier: ±24 V rails. Word 1500 asks for 29.30 V, gets 24 V; word 1000 gets
    # 19.53125 V unchanged.
    spec = DacSpec(amplifier_limit_volts=24.0)
    assert dac_word_to_volts(1500, spec) == 24.0
    assert dac_word_to_volts(-1500, spec) == -24.0
    assert dac_word_to_volts(1000, spec) == 19.53125
    volts = dac_words_to_volts([1500, -1500, 1000], spec)
    np.testing.assert_array_equal(volts, [24.0, -24.0, 19.53125])


def test_the_original_10_bit_dac_is_four_times_coarser() -> None:
    # Thesis §8.2.2: 12 bits make the drive "four times more accurate" than Unimation's 10.
    assert DacSpec(bits=10).motor_volts_per_lsb == 4 * DAC.motor_volts_per_lsb


@pytest.mark.parametrize("volts", [float("nan"), float("inf"), -float("inf")])
def test_non_finite_volts_raise_naming_the_value(volts: float) -> None:
    with pytest.raises(NonFiniteError, match=f"motor voltage {volts}"):
        volts_to_dac_word(volts, DAC)
    with pytest.raises(NonFiniteError, match=f"motor voltage {volts}"):
        volts_to_dac_words([1.0, volts], DAC)


@pytest.mark.parametrize("word", [2048, -2049, 1.5, float("nan"), None, True])
def test_dac_word_outside_the_register_raises(word: object) -> None:
    with pytest.raises(WordRangeError, match="DAC word"):
        dac_word_to_volts(word, DAC)  # type: ignore[arg-type]


def test_integral_float_and_numpy_words_are_accepted() -> None:
    # Words travel as float64 in JointState; 7.0 is word 7.
    assert dac_word_to_volts(7.0, DAC) == 7 * MOTOR_LSB  # type: ignore[arg-type]
    assert dac_word_to_volts(np.int16(-7), DAC) == -7 * MOTOR_LSB  # type: ignore[arg-type]
    with pytest.raises(WordRangeError, match="2048"):
        dac_words_to_volts([0.0, 2048.0], DAC)


# --- ADC ------------------------------------------------------------------------------------


def test_adc_lsb_is_5_volts_over_4096() -> None:
    # 5 V / 2¹² = 1.220703125 mV, 38 times finer than the 0.046 V per motor revolution that
    # homing needs (thesis §8.2.1).
    assert ADC.lsb_volts == 0.001220703125
    assert ADC.word_max == 4095
    assert 0.046 / ADC.lsb_volts > 37


@pytest.mark.parametrize(
    ("volts", "word"),
    [
        (0.0, 0),
        (2.5, 2048),  # 2.5/1.220703125 mV = 2048 exactly
        (0.5 * 0.001220703125, 1),  # half an LSB: tie rounds up
        (0.4999 * 0.001220703125, 0),
        (4095 * 0.001220703125, 4095),
        (5.0, 4095),  # 4096 LSB clamps to the top code
        (7.0, 4095),
        (-0.3, 0),  # below ground clamps to 0
    ],
)
def test_adc_rounds_to_nearest_and_clamps_to_0_4095(volts: float, word: int) -> None:
    assert volts_to_adc_word(volts, ADC) == word
    assert volts_to_adc_words([volts], ADC).tolist() == [word]


def test_adc_volts_to_word_to_volts_is_within_half_an_lsb() -> None:
    v = np.linspace(0.0, 4095 * ADC.lsb_volts, 100_001)
    back = adc_words_to_volts(volts_to_adc_words(v, ADC), ADC)
    assert np.max(np.abs(back - v)) <= 0.5 * ADC.lsb_volts
    words = np.arange(4096)
    np.testing.assert_array_equal(volts_to_adc_words(adc_words_to_volts(words, ADC), ADC), words)
    assert all(volts_to_adc_word(adc_word_to_volts(w, ADC), ADC) == w for w in range(4096))


def test_adc_with_a_bipolar_range_uses_offset_binary() -> None:
    # ±10 V over 12 bits: code 0 = −10 V, 2048 = 0 V, LSB = 4.8828125 mV.
    spec = AdcSpec(low_volts=-10.0, high_volts=10.0)
    assert volts_to_adc_word(0.0, spec) == 2048
    assert adc_word_to_volts(0, spec) == -10.0


def test_adc_rejects_bad_words_and_non_finite_volts() -> None:
    with pytest.raises(WordRangeError, match="ADC word 4096"):
        adc_word_to_volts(4096, ADC)
    with pytest.raises(WordRangeError, match="ADC word -1"):
        adc_words_to_volts([-1], ADC)
    with pytest.raises(NonFiniteError, match="ADC input nan"):
        volts_to_adc_word(float("nan"), ADC)


@pytest.mark.parametrize(
    ("build", "message"),
    [
        (lambda: DacSpec(bits=1), "DAC bits 1"),
        (lambda: DacSpec(full_scale_volts=0.0), "full scale"),
        (lambda: DacSpec(amplifier_gain=float("inf")), "amplifier gain inf"),
        (lambda: DacSpec(amplifier_limit_volts=-40.0), "amplifier limit"),
        (lambda: AdcSpec(low_volts=5.0, high_volts=0.0), "is empty"),
        (lambda: AdcSpec(high_volts=float("nan")), "not finite"),
    ],
)
def test_invalid_converter_parameters_are_rejected(
    build: Callable[[], object], message: str
) -> None:
    with pytest.raises(SpecError, match=message):
        build()
