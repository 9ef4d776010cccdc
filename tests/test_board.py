"""The emulated interface card, stepped with made-up stamps and joint angles (thesis §8.2)."""

from __future__ import annotations

import math
import subprocess
import sys
from collections.abc import Sequence

import numpy as np
import pytest

from puma_description.board import load_board_spec
from puma_description.parameters import load_parameters
from puma_msgs_py.codecs.dac_adc import volts_to_adc_word
from puma_msgs_py.codecs.encoder import joint_angle_to_count, joint_angle_to_word
from puma_msgs_py.codecs.messages import CommandWords, SensorWords
from puma_sim.board import Board, BoardInputError, BoardOutput

SPEC = load_board_spec()
CAL = SPEC.joints
LIMITS = load_parameters().joint_limits
H_NS = 5_000_000  # a 200 Hz step


def step(
    board: Board,
    k: int,
    q: Sequence[float],
    words: Sequence[int] = (0, 0, 0),
    arm: Sequence[bool] = (False, False, False),
    joints: Sequence[int] = (1, 2, 3),
) -> tuple[tuple[SensorWords, SensorWords, SensorWords], BoardOutput]:
    """One sense → command (for ``joints``) → actuate cycle at stamp k·h."""
    sensors = board.sense(k * H_NS, q)
    for j in joints:
        board.command(j, CommandWords(k * H_NS, words[j - 1], arm[j - 1]))
    return sensors, board.actuate()


# --- counters -------------------------------------------------------------------------------


def random_angles(rng: np.random.Generator, n: int) -> list[tuple[float, float, float]]:
    lows, highs = zip(*LIMITS, strict=True)
    samples = rng.uniform(lows, highs, size=(n, 3)).tolist()
    return [(q1, q2, q3) for q1, q2, q3 in samples]


def test_preset_counters_read_the_codec_word_at_random_angles() -> None:
    # preset: count = floor(q·S·N/(2π) + ½), word = count mod 65536 (the codec's rule).
    rng = np.random.default_rng(560)
    board = Board(SPEC, (0.0, 0.0, 0.0), preset=True)
    for k, q in enumerate(random_angles(rng, 200)):
        sensors, _ = step(board, k, q)
        for j in range(3):
            assert sensors[j].encoder_count == joint_angle_to_word(q[j], CAL[j].encoder)
            assert board.counts[j] == joint_angle_to_count(q[j], CAL[j].encoder)


def test_power_on_counters_start_at_their_words_at_the_start_angle() -> None:
    # count = floor((q − q_start)·cpr + ½) + power-on word, word = count mod 65536.
    rng = np.random.default_rng(1991)
    q_start = random_angles(rng, 1)[0]
    power_on = (51234, 7, 65535)
    board = Board(SPEC, q_start, preset=False, power_on_words=power_on)
    assert board.counts == power_on  # at the start angle itself
    for k, q in enumerate(random_angles(rng, 200)):
        sensors, _ = step(board, k, q)
        for j in range(3):
            count = joint_angle_to_count(q[j], CAL[j].encoder, q_start[j]) + power_on[j]
            assert board.counts[j] == count
            assert sensors[j].encoder_count == count % 65536


def test_counter_words_wrap_across_0_and_65535_both_ways() -> None:
    cpr = [c.encoder.counts_per_rad for c in CAL]
    q0 = (0.5, -1.0, 1.0)
    board = Board(SPEC, q0, preset=False, power_on_words=(65535, 0, 65534))
    # Shift each joint by whole counts d (x = d ± rounding, floor(x + ½) = d exactly):
    # joint 1 up from 65535, joint 2 down from 0, joint 3 up from 65534.
    for k, (d1, d2, d3, expected) in enumerate(
        [
            (0, 0, 0, (65535, 0, 65534)),
            (1, -1, 1, (0, 65535, 65535)),  # 65536 → 0, −1 → 65535
            (2, -2, 3, (1, 65534, 1)),
            (-1, 1, -3, (65534, 1, 65531)),  # and back down / up across the seam
        ]
    ):
        q = (q0[0] + d1 / cpr[0], q0[1] + d2 / cpr[1], q0[2] + d3 / cpr[2])
        sensors, _ = step(board, k, q)
        assert tuple(s.encoder_count for s in sensors) == expected
    assert board.counts == (65534, 1, 65531)  # unwrapped: 65535 − 1, 0 + 1, 65534 − 3


def test_a_preset_counter_below_zero_reads_65535() -> None:
    # q = −0.6 count: floor(−0.6 + ½) = −1 → word 65535; −1.6 counts → −2 → 65534.
    cpr = [c.encoder.counts_per_rad for c in CAL]
    board = Board(SPEC, (0.0, 0.0, 0.0), preset=True)
    sensors = board.sense(0, (-0.6 / cpr[0], -1.6 / cpr[1], 0.4 / cpr[2]))
    assert tuple(s.encoder_count for s in sensors) == (65535, 65534, 0)
    assert board.counts == (-1, -2, 0)


# --- index pulses and the reset circuit ------------------------------------------------------


def at_index(n: int, fraction: float) -> tuple[float, float, float]:
    """Each joint at index n + fraction of a motor revolution (rad)."""
    q1, q2, q3 = (c.index_angle(n) + fraction * c.index_period_rad for c in CAL)
    return q1, q2, q3


def test_the_index_flag_is_set_only_in_the_sample_that_crossed_a_pulse() -> None:
    board = Board(SPEC, at_index(4, -0.25), preset=True)
    flags = []
    # −0.25 → −0.1 rev (no pulse), → +0.1 (crosses index 4), → +0.2 (none), → −0.05 (crosses it
    # back), → +2.5 (crosses 4, 5 and 6 in one sample: one flag), → +2.5 (standing: none).
    for k, fraction in enumerate([-0.1, 0.1, 0.2, -0.05, 2.5, 2.5]):
        sensors, _ = step(board, k, at_index(4, fraction))
        flags.append(tuple(s.index_pulse for s in sensors))
    assert flags == [(f, f, f) for f in (False, True, False, True, True, False)]


def test_arm_reset_zeroes_the_counter_at_the_first_index_and_disarms() -> None:
    # Start 0.51 rev above index 2, power-on words arbitrary, arm, sweep up slowly (0.02
    # motor rev per sample, never landing on an index). At index 3 the counter is zeroed, so
    # afterwards count = floor((q − q_index3)·cpr + ½); ARMED STATUS reads false from then on.
    q_start = at_index(2, 0.51)
    power_on = (12345, 40000, 7)
    board = Board(SPEC, q_start, preset=False, power_on_words=power_on)
    step(board, 0, q_start, arm=(True, True, True))
    assert board.armed == (True, True, True)
    q_index = [c.index_angle(3) for c in CAL]
    for k in range(1, 101):  # up to index 4.51: crosses index 3 (k = 25) and index 4 (k = 75)
        fraction = 0.51 + 0.02 * k
        q = at_index(2, fraction)
        sensors, _ = step(board, k, q, arm=(True, True, True))  # ARM RESET held high
        for j in range(3):
            enc = CAL[j].encoder
            if fraction < 1.0:  # before index 3: still counting from power-on, armed
                count = joint_angle_to_count(q[j], enc, q_start[j]) + power_on[j]
                assert sensors[j].armed
            else:  # zeroed at index 3 once, not again at index 4 (disarmed, no new edge)
                count = joint_angle_to_count(q[j], enc, q_index[j])
                assert not sensors[j].armed
            assert board.counts[j] == count
            assert sensors[j].encoder_count == count % 65536
    # At 2.51 rev past index 2 = 1.51 rev past index 3: S·1.51 = 1510, 1208, 1510 counts.
    assert board.counts == (1510, 1208, 1510)


def test_a_new_arm_reset_edge_rearms_and_resets_at_the_next_index() -> None:
    board = Board(SPEC, at_index(0, 0.5), preset=True)
    step(board, 0, at_index(0, 0.5), arm=(True, False, False))
    step(board, 1, at_index(0, 1.2), arm=(True, False, False))  # joint 1 zeroed at index 1
    assert board.armed == (False, False, False)
    step(board, 2, at_index(0, 1.3), arm=(False, False, False))  # line back low
    step(board, 3, at_index(0, 1.4), arm=(True, False, False))  # 0 → 1: armed again
    assert board.armed == (True, False, False)
    step(board, 4, at_index(0, 2.1))  # crosses index 2: zeroed there
    q = at_index(0, 2.1)
    assert board.counts[0] == joint_angle_to_count(q[0], CAL[0].encoder, CAL[0].index_angle(2))
    # Joints 2 and 3 were never armed: still preset, count = floor(q·cpr + ½).
    assert board.counts[1] == joint_angle_to_count(q[1], CAL[1].encoder)
    assert board.armed == (False, False, False)


def test_moving_down_the_reset_happens_at_the_first_index_below() -> None:
    # From 0.35 rev above index −2 down by 0.1 rev per sample: the first index crossed going
    # down is −2 itself; afterwards the (negative) count wraps to words near 65536.
    q_start = at_index(-2, 0.35)
    board = Board(SPEC, q_start, preset=False, power_on_words=(100, 200, 300))
    step(board, 0, q_start, arm=(True, True, True))
    for k in range(1, 11):
        q = at_index(-2, 0.35 - 0.1 * k)
        sensors, _ = step(board, k, q)
    # Last q is 0.65 rev below index −2: −650, −520, −650 counts.
    assert board.counts == (-650, -520, -650)
    for j in range(3):
        count = joint_angle_to_count(q[j], CAL[j].encoder, CAL[j].index_angle(-2))
        assert board.counts[j] == count
        assert sensors[j].encoder_count == count % 65536
    assert board.armed == (False, False, False)


def test_without_arm_reset_index_pulses_leave_the_counter_alone() -> None:
    board = Board(SPEC, at_index(0, 0.5), preset=True)
    seen = [0, 0, 0]
    for k in range(60):  # 3 motor revolutions: 3 index pulses per joint
        q = at_index(0, 0.5 + 0.05 * k)
        sensors, _ = step(board, k, q)
        for j in range(3):
            seen[j] += sensors[j].index_pulse
            assert not sensors[j].armed
            assert board.counts[j] == joint_angle_to_count(q[j], CAL[j].encoder)
    assert seen == [3, 3, 3]


def test_a_stale_arm_reset_does_not_arm() -> None:
    board = Board(SPEC, (0.0, 0.0, 0.0), preset=True)
    board.sense(H_NS, (0.0, 0.0, 0.0))
    board.command(2, CommandWords(0, 0, True))  # stamped with another step
    assert board.armed == (False, False, False)
    assert board.stale_commands == (0, 1, 0)


# --- potentiometer ---------------------------------------------------------------------------


def test_pot_words_are_the_adc_code_of_the_erroneous_pot_volts() -> None:
    board = Board(SPEC, (0.0, 0.0, 0.0), preset=True)
    sensors = board.sense(0, (0.0, 0.0, 0.0))
    # q = 0: (2.5 + 0.010)·4096/5 = 2056.19 → 2056; (4.0 − 0.012)·819.2 = 3266.97 → 3267;
    # (1.0 + 0.008)·819.2 = 825.75 → 826.
    assert tuple(s.pot_adc for s in sensors) == (2056, 3267, 826)
    lower = tuple(lo for lo, _ in LIMITS)
    sensors = board.sense(1, lower)
    # At the lower limits: (0.25 + e)·819.2 = 212.99 → 213, 194.97 → 195, 211.36 → 211.
    assert tuple(s.pot_adc for s in sensors) == (213, 195, 211)
    rng = np.random.default_rng(8)
    for k, q in enumerate(random_angles(rng, 50), start=2):
        sensors = board.sense(k, q)
        for j in range(3):
            volts = CAL[j].pot_volts(q[j]) + SPEC.pot_error_volts[j]
            assert sensors[j].pot_adc == volts_to_adc_word(volts, SPEC.adc)


# --- DAC and watchdog ------------------------------------------------------------------------


def test_dac_words_become_amplified_motor_volts() -> None:
    board = Board(SPEC, (0.0, 0.0, 0.0), preset=True)
    _, out = step(board, 0, (0.0, 0.0, 0.0), words=(2047, -700, -2048))
    # word·(20 V/4096)·4: 2047·0.01953125 = 39.98046875 V, −700 → −13.671875 V, −2048 → −40 V.
    assert out.volts == (39.98046875, -13.671875, -40.0)
    assert out.dac_words == (2047, -700, -2048)
    assert out.missed == (0, 0, 0)
    assert (out.tripped, out.fault, out.stamp_ns) == (False, "", 0)


def test_the_watchdog_zeroes_a_silent_joint_and_latches_the_brakes() -> None:
    lsb = 0.01953125  # motor volts per DAC word
    board = Board(SPEC, (0.0, 0.0, 0.0), preset=True)
    assert not board.brake_release  # brakes on at power-on
    board.set_brake_enable(True)
    _, out = step(board, 0, (0.0, 0.0, 0.0), words=(100, 200, 300))
    assert out.brake_release
    assert out.volts == (100 * lsb, 200 * lsb, 300 * lsb)
    # Joint 2's DSP falls silent: its last word, 200, is held for 2 missed steps.
    for k in (1, 2):
        _, out = step(board, k, (0.0, 0.0, 0.0), words=(101, 0, 301), joints=(1, 3))
        assert out.volts == (101 * lsb, 200 * lsb, 301 * lsb)
        assert out.missed == (0, k, 0)
        assert out.brake_release
        assert not out.tripped
    # 3rd missed step: 0 V on joint 2, the watchdog trips, the brake line drops.
    _, out = step(board, 3, (0.0, 0.0, 0.0), words=(102, 0, 302), joints=(1, 3))
    assert out.volts == (102 * lsb, 0.0, 302 * lsb)
    assert out.dac_words == (102, 0, 302)
    assert out.missed == (0, 3, 0)
    assert out.tripped
    assert not out.brake_release
    assert "joint 2 missed 3 consecutive command periods" in out.fault
    # Joint 2's DSP comes back: its words drive again, but the brakes stay applied (latched).
    sensors, out = step(board, 4, (0.0, 0.0, 0.0), words=(103, 250, 303))
    assert out.volts == (103 * lsb, 250 * lsb, 303 * lsb)
    assert out.missed == (0, 0, 0)
    assert (out.brake_release, out.tripped) == (False, True)
    assert "joint 2 missed 3" in out.fault
    board.set_brake_enable(True)  # no edge: still latched
    sensors, out = step(board, 5, (0.0, 0.0, 0.0), words=(103, 250, 303))
    assert not any(s.brake_release for s in sensors)
    assert not out.brake_release
    # The operator toggles the enable off and on: released again.
    board.set_brake_enable(False)
    board.set_brake_enable(True)
    sensors, out = step(board, 6, (0.0, 0.0, 0.0), words=(103, 250, 303))
    assert all(s.brake_release for s in sensors)
    assert (out.brake_release, out.tripped, out.fault) == (True, False, "")


def test_re_enabling_while_a_joint_is_still_silent_does_not_clear_the_trip() -> None:
    board = Board(SPEC, (0.0, 0.0, 0.0), preset=True)
    step(board, 0, (0.0, 0.0, 0.0), words=(100, 100, 100))  # every watchdog armed
    for k in range(1, 5):  # then silence: every joint reaches 3, then 4 misses
        _, out = step(board, k, (0.0, 0.0, 0.0), joints=())
    assert out.missed == (4, 4, 4)
    assert out.volts == (0.0, 0.0, 0.0)
    assert "joint 1 missed 4 consecutive command periods and joint 2 missed 4" in out.fault
    board.set_brake_enable(True)  # a false → true edge, but the joints are still silent
    assert not board.brake_release
    assert board.tripped


def test_a_joint_whose_dsp_never_wrote_is_not_watched_and_reads_0_volts() -> None:
    board = Board(SPEC, (0.0, 0.0, 0.0), preset=True)
    board.set_brake_enable(True)
    for k in range(5):  # joint 2's DSP is still starting up: 5 steps without its word
        _, out = step(board, k, (0.0, 0.0, 0.0), joints=(1, 3))
    # Its watchdog is armed only by its first word: no misses counted, no trip, DAC word 0.
    assert board.watched == (True, False, True)
    assert out.missed == (0, 0, 0) and not out.tripped and out.brake_release
    assert out.volts[1] == 0.0


def test_stale_commands_are_counted_and_not_fresh() -> None:
    board = Board(SPEC, (0.0, 0.0, 0.0), preset=True)
    board.command(1, CommandWords(0, 500, False))  # before the first step: stale
    _, out = step(board, 0, (0.0, 0.0, 0.0), words=(100, 100, 100))
    late = CommandWords(0, 900, False)
    board.command(3, late)  # the right stamp, but after actuate(): stale
    board.sense(H_NS, (0.0, 0.0, 0.0))
    board.command(1, CommandWords(H_NS, 120, False))
    board.command(2, CommandWords(0, 999, False))  # last step's stamp: stale
    board.command(3, late)  # stale again
    out = board.actuate()
    assert board.stale_commands == (1, 1, 2)
    # Joint 1 fresh (120); joints 2 and 3 missed one step and hold 100.
    assert out.dac_words == (120, 100, 100)
    assert out.missed == (0, 1, 1)


# --- misuse ----------------------------------------------------------------------------------


def test_a_non_finite_angle_is_refused_naming_the_joint_and_changes_nothing() -> None:
    board = Board(SPEC, (0.0, 0.0, 0.0), preset=True)
    with pytest.raises(BoardInputError, match="joint angle of joint 2 is nan rad, not finite"):
        board.sense(0, (0.0, math.nan, 0.0))
    with pytest.raises(BoardInputError, match="joint 3 is inf rad"):
        board.sense(0, (0.0, 0.0, math.inf))
    with pytest.raises(BoardInputError, match="expected 3"):
        board.sense(0, (0.0, 0.0))
    assert board.stamp_ns is None
    sensors, _ = step(board, 0, (0.0, 0.0, 0.0))  # the same stamp is still free
    assert sensors[1].stamp_ns == 0


def test_stamps_must_increase_and_steps_must_be_sensed_before_actuating() -> None:
    board = Board(SPEC, (0.0, 0.0, 0.0), preset=True)
    with pytest.raises(BoardInputError, match="actuate"):
        board.actuate()
    step(board, 1, (0.0, 0.0, 0.0))
    with pytest.raises(BoardInputError, match="actuate"):
        board.actuate()  # twice for one step
    with pytest.raises(BoardInputError, match=f"stamp {H_NS} ns does not follow"):
        board.sense(H_NS, (0.0, 0.0, 0.0))
    with pytest.raises(BoardInputError, match=r"stamp 1\.5 ns is not an integer"):
        board.sense(1.5, (0.0, 0.0, 0.0))  # type: ignore[arg-type]


def test_bad_joints_and_words_are_refused() -> None:
    board = Board(SPEC, (0.0, 0.0, 0.0), preset=True)
    board.sense(0, (0.0, 0.0, 0.0))
    with pytest.raises(BoardInputError, match="joint 0 is not one of 1, 2, 3"):
        board.command(0, CommandWords(0, 0, False))
    with pytest.raises(BoardInputError, match="DAC word of joint 2 2048 is not an integer"):
        board.command(2, CommandWords(0, 2048, False))


def test_bad_construction_is_refused() -> None:
    with pytest.raises(BoardInputError, match="start angle of joint 1 is nan"):
        Board(SPEC, (math.nan, 0.0, 0.0), preset=True)
    with pytest.raises(BoardInputError, match="power-on word of joint 3 65536 is not in"):
        Board(SPEC, (0.0, 0.0, 0.0), preset=False, power_on_words=(0, 0, 65536))
    with pytest.raises(BoardInputError, match="given with preset=True"):
        Board(SPEC, (0.0, 0.0, 0.0), preset=True, power_on_words=(1, 0, 0))


def test_the_board_imports_no_ros_client_library() -> None:
    code = "import sys, puma_sim.board; print('rclpy' in sys.modules)"
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=True
    )
    assert out.stdout.strip() == "False"
