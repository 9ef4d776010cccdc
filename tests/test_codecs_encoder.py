"""Encoder codec: joint angle ↔ count ↔ 16-bit counter word, unwrapping (thesis §8.2.1)."""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt
import pytest

from puma_msgs_py.codecs.encoder import (
    CountUnwrapper,
    EncoderSpec,
    count_to_joint_angle,
    counts_to_joint_angles,
    joint_angle_to_count,
    joint_angle_to_word,
    joint_angles_to_counts,
    unwrap,
    unwrap_words,
    wrap,
    wrap_counts,
)
from puma_msgs_py.errors import NonFiniteError, SpecError, WordRangeError

# The thesis's encoders (1000 states/rev, joint 2: 800) and Armstrong's gear ratios.
SPECS = {
    1: EncoderSpec(states_per_rev=1000, gear_ratio=62.6111),
    2: EncoderSpec(states_per_rev=800, gear_ratio=107.815),
    3: EncoderSpec(states_per_rev=1000, gear_ratio=53.7063),
}
# Fig 3.1 joint ranges (rad).
RANGES = {
    1: (-math.radians(160), math.radians(160)),
    2: (-math.radians(225), math.radians(45)),
    3: (-math.radians(45), math.radians(225)),
}


@pytest.mark.parametrize(
    ("joint", "rad_per_count"), [(1, 1.0035e-4), (2, 7.285e-5), (3, 1.170e-4)]
)
def test_resolution_is_two_pi_over_states_times_gear_ratio(
    joint: int, rad_per_count: float
) -> None:
    # 2π/(1000·62.6111) = 1.00353e-4; 2π/(800·107.815) = 7.28468e-5; 2π/(1000·53.7063) =
    # 1.16992e-4 rad per count: the figures of puma560-model.md to their printed digits.
    assert SPECS[joint].rad_per_count == pytest.approx(rad_per_count, rel=5e-4)
    assert SPECS[joint].counts_per_rad * SPECS[joint].rad_per_count == pytest.approx(1.0)


def test_joint_2_has_800_counts_per_motor_revolution_and_joint_1_has_1000() -> None:
    # One motor revolution is 2π/N joint radians; the counter advances S states over it.
    for joint, states in ((1, 1000), (2, 800), (3, 1000)):
        spec = SPECS[joint]
        one_rev = 2 * math.pi / spec.gear_ratio
        assert joint_angle_to_count(one_rev, spec) == states
        assert joint_angle_to_count(-one_rev, spec) == -states


def test_joint_2_range_fits_the_16_bit_counter_with_847_counts_to_spare() -> None:
    # 270° · 800 · 107.815 / 360° = 0.75 · 86 252 = 64 689 counts; 65 536 − 64 689 = 847.
    low, high = RANGES[2]
    span = joint_angle_to_count(high, SPECS[2]) - joint_angle_to_count(low, SPECS[2])
    assert span == 64689
    assert (1 << 16) - span == 847


@pytest.mark.parametrize("joint", [1, 2, 3])
def test_angle_to_count_to_angle_is_within_half_a_count(joint: int) -> None:
    spec = SPECS[joint]
    q = np.linspace(*RANGES[joint], 200_001)
    back = counts_to_joint_angles(joint_angles_to_counts(q, spec), spec)
    # count = floor(x + ½) ⇒ |x − count| ≤ ½ count; 1e-9 allows the float products.
    assert np.max(np.abs(back - q)) <= 0.5 * spec.rad_per_count * (1 + 1e-9)
    # The bound is tight: a dense sweep gets within 1 % of it.
    assert np.max(np.abs(back - q)) > 0.49 * spec.rad_per_count


@pytest.mark.parametrize("joint", [1, 2, 3])
def test_decoding_is_exact_at_the_grid(joint: int) -> None:
    spec = SPECS[joint]
    counts = np.arange(-70_000, 70_000, 7)
    angles = counts_to_joint_angles(counts, spec)
    np.testing.assert_array_equal(joint_angles_to_counts(angles, spec), counts)
    # Scalar path, with a non-zero home angle: count c decodes to q_zero + c/cpr and back.
    for c in (-65536, -1, 0, 1, 32767, 65535):
        q = count_to_joint_angle(c, spec, q_zero=0.3)
        assert joint_angle_to_count(q, spec, q_zero=0.3) == c


def test_count_is_floor_of_state_position_plus_half() -> None:
    # Rule: count = floor(x + ½), x = (q − q_zero)·cpr. Edges at x = c + ½.
    spec = SPECS[1]
    at = spec.rad_per_count  # joint angle of one state
    assert joint_angle_to_count(0.4999 * at, spec) == 0
    assert joint_angle_to_count(0.5001 * at, spec) == 1
    assert joint_angle_to_count(-0.4999 * at, spec) == 0
    assert joint_angle_to_count(-0.5001 * at, spec) == -1
    # Not round-half-even: x = 2.5 → floor(3.0) = 3 and x = −2.5 → floor(−2.0) = −2.
    assert joint_angle_to_count(2.5 * at, spec) == 3
    assert joint_angle_to_count(-2.5 * at, spec) == -2


def test_an_arm_sagging_slightly_below_home_still_reads_zero() -> None:
    # The reason for the half-state offset: a floor with an edge *at* the zero would read −1
    # here (≈ 1 V of PID output with the thesis gains).
    spec = SPECS[2]
    assert joint_angle_to_count(-1e-9, spec) == 0
    assert joint_angle_to_count(1e-9, spec) == 0


def test_scalar_and_array_paths_agree() -> None:
    rng = np.random.default_rng(560)
    spec = SPECS[3]
    q = rng.uniform(-4.0, 4.0, 5000)
    counts = joint_angles_to_counts(q, spec)
    assert [joint_angle_to_count(float(v), spec, 0.1) for v in q[:500]] == list(
        joint_angles_to_counts(q[:500], spec, 0.1)
    )
    assert [joint_angle_to_word(float(v), spec) for v in q[:500]] == list(
        wrap_counts(counts[:500])
    )
    assert [count_to_joint_angle(int(c), spec) for c in counts[:500]] == list(
        counts_to_joint_angles(counts[:500], spec)
    )


def test_counter_word_wraps_from_65535_to_0_and_back() -> None:
    spec = SPECS[1]
    q_65535 = count_to_joint_angle(65535, spec)
    q_65536 = count_to_joint_angle(65536, spec)
    assert joint_angle_to_word(q_65535, spec) == 65535
    assert joint_angle_to_word(q_65536, spec) == 0  # 65536 mod 65536
    assert joint_angle_to_word(count_to_joint_angle(-1, spec), spec) == 65535  # −1 mod 65536
    assert wrap(65536 + 17) == 17
    assert wrap(-65536 - 1) == 65535


@pytest.mark.parametrize(
    ("prev", "word", "expected"),
    [
        (65535, 0, 65536),  # up across the wrap: step +1
        (65536, 65535, 65535),  # and back down: step −1
        (0, 65535, -1),  # down across zero from the reset value
        (-1, 0, 0),
        (-65537, 65535, -65537),  # no motion, two turns of the counter below zero
        (100, 100 + 32767, 100 + 32767),  # the largest step taken as positive
        (100, 100 + 32768, 100 - 32768),  # exactly half a modulus: taken as −32768
        (3 * 65536 + 10, 5, 3 * 65536 + 5),
    ],
)
def test_unwrap_takes_the_step_in_minus_half_to_half_modulus(
    prev: int, word: int, expected: int
) -> None:
    assert unwrap(prev, word) == expected


def _random_walk(climb: int, descent: int, seed: int) -> npt.NDArray[np.int64]:
    # Up to ±3000 counts per 5 ms sample (≈ 600 motor rev/s, far beyond the PUMA's motors):
    # ``climb`` samples upwards, then ``descent`` samples down through zero.
    rng = np.random.default_rng(seed)
    steps = np.concatenate([rng.integers(0, 3000, climb), -rng.integers(0, 3000, descent)])
    return np.cumsum(steps)


def test_unwrapping_recovers_long_sequences_in_both_directions() -> None:
    counts = _random_walk(climb=7000, descent=13_000, seed=1991)
    # Mean step 1500: ≈ +10.5 M counts, then ≈ −9 M, so the counter wraps ~160 times upwards
    # and ~300 times downwards, ~140 of them below zero.
    assert counts.max() > 100 * 65536 and counts.min() < -50 * 65536
    words = wrap_counts(counts)
    np.testing.assert_array_equal(unwrap_words(words), counts)

    unwrapper = CountUnwrapper()
    tracked = [unwrapper.update(int(w)) for w in words]
    assert tracked == counts.tolist()
    assert unwrapper.count == counts[-1]


def test_unwrapper_starts_from_the_reset_value_and_can_be_reset() -> None:
    unwrapper = CountUnwrapper()
    assert unwrapper.update(65535) == -1  # first word read relative to 0
    assert unwrapper.update(1) == 1
    unwrapper.reset(1000)
    assert unwrapper.update(999) == 999
    assert CountUnwrapper(count=65535).update(0) == 65536


def test_unwrap_words_starts_from_the_given_count() -> None:
    np.testing.assert_array_equal(unwrap_words([0, 65535, 1], start=65530), [65536, 65535, 65537])
    # Integral floats (words as JointState carries them) are accepted.
    np.testing.assert_array_equal(unwrap_words(np.array([65535.0, 0.0])), [-1, 0])


@pytest.mark.parametrize("word", [65536, -1, 1.5, float("nan"), True, "7"])
def test_unwrap_rejects_a_word_the_counter_cannot_hold(word: object) -> None:
    with pytest.raises(WordRangeError, match="counter word"):
        unwrap(0, word)  # type: ignore[arg-type]


def test_unwrap_words_rejects_bad_words_naming_the_first() -> None:
    with pytest.raises(WordRangeError, match="70000"):
        unwrap_words([1, 70000, 2])
    with pytest.raises(WordRangeError, match=r"2\.5"):
        unwrap_words([1.0, 2.5])
    with pytest.raises(WordRangeError, match="1-D"):
        unwrap_words([[1, 2]])


@pytest.mark.parametrize("q", [float("nan"), float("inf"), -float("inf")])
def test_non_finite_angle_raises_naming_it(q: float) -> None:
    with pytest.raises(NonFiniteError, match="not finite"):
        joint_angle_to_count(q, SPECS[1])
    with pytest.raises(NonFiniteError, match=str(q)):
        joint_angles_to_counts([0.0, q], SPECS[1])


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"states_per_rev": 0, "gear_ratio": 62.6}, "states_per_rev 0"),
        ({"states_per_rev": 1000.0, "gear_ratio": 62.6}, "states_per_rev 1000.0"),
        ({"states_per_rev": 1000, "gear_ratio": -1.0}, "gear_ratio -1.0"),
        ({"states_per_rev": 1000, "gear_ratio": float("nan")}, "gear_ratio nan"),
        ({"states_per_rev": 1000, "gear_ratio": 62.6, "bits": 64}, "bits 64"),
    ],
)
def test_invalid_encoder_parameters_are_rejected(kwargs: dict[str, float], message: str) -> None:
    with pytest.raises(SpecError, match=message):
        EncoderSpec(**kwargs)  # type: ignore[arg-type]


def test_contract_errors_are_value_errors() -> None:
    with pytest.raises(ValueError, match="counter word"):
        unwrap(0, 1 << 16)
