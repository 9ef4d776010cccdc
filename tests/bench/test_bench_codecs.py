"""Cost per call of the codecs on the 200 Hz path (report only: no timing asserts).

``make bench`` (or ``pytest tests/bench --benchmark-enable --benchmark-only``) prints the
median per call; in the normal suite each runs once as a smoke test.
"""

from __future__ import annotations

from pytest_benchmark.fixture import BenchmarkFixture

from puma_msgs_py.codecs.dac_adc import DacSpec, dac_word_to_volts, volts_to_dac_word
from puma_msgs_py.codecs.encoder import (
    CountUnwrapper,
    EncoderSpec,
    count_to_joint_angle,
    joint_angle_to_word,
)
from puma_msgs_py.codecs.messages import (
    CommandWords,
    SensorWords,
    command_to_msg,
    sensors_from_msg,
    sensors_to_msg,
)

ENCODER = EncoderSpec(states_per_rev=800, gear_ratio=107.815)
DAC = DacSpec()


def test_bench_count_to_joint_angle(benchmark: BenchmarkFixture) -> None:
    # count 12 345 on joint 2 = 12 345 · 7.2847e-5 rad = 0.89930 rad
    q = benchmark(count_to_joint_angle, 12345, ENCODER, 0.0)
    assert abs(q - 12345 * ENCODER.rad_per_count) < 1e-15


def test_bench_word_to_joint_angle_with_unwrap(benchmark: BenchmarkFixture) -> None:
    # The DSP's whole measurement path: counter word → unwrapped count → joint angle.
    unwrapper = CountUnwrapper()

    def measure(word: int) -> float:
        return count_to_joint_angle(unwrapper.update(word), ENCODER, 0.25)

    q = benchmark(measure, 65535)  # word 65535 next to count 0 or −1 → count −1
    assert q == 0.25 - ENCODER.rad_per_count


def test_bench_volts_to_dac_word(benchmark: BenchmarkFixture) -> None:
    # −13.69 V / 19.53125 mV = −700.93 → −701
    assert benchmark(volts_to_dac_word, -13.69, DAC) == -701


def test_bench_dac_word_to_volts(benchmark: BenchmarkFixture) -> None:
    assert benchmark(dac_word_to_volts, -701, DAC) == -13.69140625


def test_bench_joint_angle_to_word(benchmark: BenchmarkFixture) -> None:
    # The board's side: −0.5 rad on joint 2 = −6863.8 counts → −6864 → word 58 672.
    assert benchmark(joint_angle_to_word, -0.5, ENCODER, 0.0) == 65536 - 6864


def test_bench_sensors_from_msg(benchmark: BenchmarkFixture) -> None:
    words = SensorWords(5_000_000, 65535, 2048, False, True, True)
    encoded = sensors_to_msg(2, words)
    assert benchmark(sensors_from_msg, 2, encoded) == words


def test_bench_command_to_msg(benchmark: BenchmarkFixture) -> None:
    msg = benchmark(command_to_msg, 2, CommandWords(5_000_000, -701, False))
    assert list(msg.position) == [-701.0, 0.0]
