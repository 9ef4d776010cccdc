"""Loop figures of a recording: each definition pinned on a small made-up loop, then the
collector on a recorded offline loop with chosen answers left out, repeated and delayed."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pytest

from puma_analysis.loop import (
    CommandSeries,
    LoopCollector,
    LoopRecording,
    loop_figures,
    period_ns,
)
from puma_analysis.recording import RunCollector
from puma_bag import BagReader
from puma_bringup.options import RunOptions
from puma_msgs_py import topics
from puma_msgs_py.codecs import DacSpec
from run_recordings import OfflineRecording, record_offline

H = 5_000_000
DAC = DacSpec()


def _commands(joint: int, steps: Sequence[int], latency_ns: Sequence[int] | None = None,
              words: Sequence[int] | None = None) -> CommandSeries:
    stamps = np.asarray(steps, dtype=np.int64) * H
    latency = np.zeros(len(steps), dtype=np.int64) if latency_ns is None else latency_ns
    return CommandSeries(
        joint, stamps, stamps + np.asarray(latency, dtype=np.int64),
        np.asarray(words if words is not None else [0] * len(steps), dtype=np.int64),
        np.zeros(len(steps), dtype=np.bool_),
    )


def _loop(states: Sequence[int], commands: Sequence[CommandSeries],
          state_log_ns: Sequence[int] | None = None, sim: bool = True) -> LoopRecording:
    stamps = np.asarray(states, dtype=np.int64) * H
    logs = stamps if state_log_ns is None else np.asarray(state_log_ns, dtype=np.int64)
    return LoopRecording(
        stamps, logs, tuple(commands), np.zeros(0, dtype=np.int64), np.zeros((0, 3)), {}, sim
    )


def test_a_perfect_lockstep_loop_has_one_tick_per_joint_and_step_and_nothing_else() -> None:
    steps = range(11)
    figures = loop_figures(_loop(steps, [_commands(j, steps) for j in (1, 2, 3)]), H, DAC)
    assert (figures.clock, figures.h_s, figures.steps, figures.lost_steps) == ("sim", 0.005, 11, 0)
    assert (figures.ticks, figures.idle_ticks) == (33, 0)
    assert (figures.missed_steps, figures.repeated_steps, figures.late_steps) == (0, 0, 0)
    assert (figures.latency_p99_ms, figures.latency_max_ms) == (0.0, 0.0)
    assert (figures.interval_jitter_p99_ms, figures.interval_jitter_max_ms) == (0.0, 0.0)


def test_missed_steps_count_plant_steps_between_a_joints_first_and_last_answer() -> None:
    # Plant steps 0..9. Joint 1 answers 2..7 except 4 and 5: 2 missed (0, 1, 8, 9 lie outside
    # its answers' span: start-up and shutdown, not misses). Joint 2 answers 0..9 except 9: 0.
    loop = _loop(range(10), [_commands(1, [2, 3, 6, 7]), _commands(2, range(9))])
    figures = loop_figures(loop, H, DAC)
    assert [j.missed_steps for j in figures.joints] == [2, 0]
    assert figures.missed_steps == 2


def test_an_answer_to_an_answered_step_is_repeated_and_late_ones_are_a_period_behind() -> None:
    # Joint 3 answers 0, 1, 1, 2, 3: one repeat. Latencies 0, 0, h, h − 1 ns, 2 ms: the
    # answer received a full period after its step (h) is late, h − 1 ns is not.
    latency = [0, 0, H, H - 1, 2_000_000]
    loop = _loop(range(4), [_commands(3, [0, 1, 1, 2, 3], latency)])
    (joint,) = loop_figures(loop, H, DAC).joints
    assert (joint.ticks, joint.repeated_steps, joint.late_steps) == (5, 1, 1)
    assert joint.latency_max_ms == 5.0
    # p99 of 5 latencies is the ⌈0.99·5⌉ = 5th smallest, the largest.
    assert joint.latency_p99_ms == 5.0


def test_answers_received_after_the_plant_stopped_are_idle_ticks_left_out_of_the_figures() -> None:
    # The plant's last state (step 4) is received at 4h; the window closes at 5h. A wall-clock
    # DSP re-answering step 4 at 5h and 6h (latency h, 2h) adds 2 idle ticks, not 2 repeats
    # nor 2 late answers.
    series = _commands(1, [0, 1, 2, 3, 4, 4, 4], [0, 0, 0, 0, 0, H, 2 * H])
    (joint,) = loop_figures(_loop(range(5), [series]), H, DAC).joints
    assert (joint.ticks, joint.idle_ticks, joint.repeated_steps, joint.late_steps) == (7, 2, 0, 0)
    assert joint.latency_max_ms == 0.0


def test_lost_steps_are_gaps_in_the_grid_of_state_stamps() -> None:
    # Stamps 0, 1, 2, 5, 6 (×h): steps 3 and 4 lost.
    assert loop_figures(_loop([0, 1, 2, 5, 6], []), H, DAC).lost_steps == 2


def test_wall_clock_stamps_off_the_grid_have_no_lost_step_figure() -> None:
    stamps = np.array([0, 5_000_100, 9_999_000, 15_002_000])
    loop = LoopRecording(stamps, stamps, (), np.zeros(0, np.int64), np.zeros((0, 3)), {}, False)
    figures = loop_figures(loop, H, DAC)
    assert (figures.clock, figures.lost_steps) == ("wall", None)


def test_interval_jitter_is_the_receive_interval_minus_h() -> None:
    # Receive times 0, 5, 11, 15, 20 ms: intervals 5, 6, 4, 5 → |Δ − h| = 0, 1, 1, 0 ms.
    logs = [0, 5_000_000, 11_000_000, 15_000_000, 20_000_000]
    figures = loop_figures(_loop(range(5), [], logs, sim=False), H, DAC)
    assert figures.interval_jitter_max_ms == 1.0
    # p99 of 4 values is the ⌈3.96⌉ = 4th smallest: 1 ms.
    assert figures.interval_jitter_p99_ms == 1.0


def test_control_volts_are_the_dac_words_through_the_x4_amplifier() -> None:
    # 1 LSB = 20 V / 4096 at the DAC, × 4 at the motor = 19.53125 mV. Word −1536 → −30 V;
    # 2047 and −2048 are the rails (2 saturated words).
    loop = _loop(range(4), [_commands(1, range(4), words=[100, -1536, 2047, -2048])])
    (joint,) = loop_figures(loop, H, DAC).joints
    assert joint.peak_volts == 40.0  # −2048 · 19.53125 mV = −40 V
    assert joint.saturated_words == 2
    (small,) = loop_figures(_loop(range(2), [_commands(1, [0, 1], words=[100, -1536])]),
                            H, DAC).joints
    assert small.peak_volts == 30.0 and small.saturated_words == 0


def test_the_period_is_the_median_step_of_the_stamps() -> None:
    assert period_ns([0, 5, 10, 20, 25]) == 5  # steps 5, 5, 10, 5
    assert period_ns([7]) is None
    # Without h from the caller the figures take it from the states.
    assert loop_figures(_loop([0, 1, 2, 4], []), None, DAC).h_s == 0.005


def test_an_empty_recording_has_no_clock_and_no_timing() -> None:
    figures = loop_figures(_loop([], [], sim=False), None, DAC)
    assert (figures.clock, figures.h_s, figures.ticks, figures.late_steps) == (None, None, 0, None)
    assert figures.latency_p99_ms is None and figures.reported is None


# -- the collector on a recorded loop ---------------------------------------------------------

SETPOINT = RunOptions(scenario="setpoint")  # 3 s: steps 0 … 600
LAST = 600


@pytest.fixture(scope="module")
def perturbed(tmp_path_factory: pytest.TempPathFactory) -> OfflineRecording:
    """Joint 1's answer to step 100 lost, joint 2's to step 200 sent twice, joint 3's to step
    300 received h late, the state of step 400 lost, joint 1's last answer received 2h late."""
    return record_offline(
        tmp_path_factory.mktemp("loop") / "perturbed.mcap", SETPOINT,
        skip=[(topics.command_topic(1), 100), (topics.JOINT_STATES, 400)],
        repeat=[(topics.command_topic(2), 200)],
        delay_ns={(topics.command_topic(3), 300): H, (topics.command_topic(1), LAST): 2 * H},
    )


def _collect(path: Path) -> LoopRecording:
    runs, loops = RunCollector(), LoopCollector()
    with BagReader(path) as bag:
        for message in bag.messages({*RunCollector.TOPICS, *loops.topics}):
            runs.add(message)
            loops.add(message)
    return loops.recording(runs.stamp_ns, sim_clock=True)


def test_the_collector_finds_each_perturbation_of_a_recorded_loop(
    perturbed: OfflineRecording,
) -> None:
    figures = loop_figures(_collect(perturbed.path), H, DAC)
    j1, j2, j3 = figures.joints
    # 601 steps, one state lost; joint 1: 600 answers, one of them after the plant's end.
    assert (figures.steps, figures.lost_steps, figures.clock) == (600, 1, "sim")
    assert (j1.ticks, j1.idle_ticks, j1.missed_steps) == (600, 1, 1)
    assert (j2.ticks, j2.repeated_steps, j2.late_steps) == (602, 1, 0)
    assert (j3.ticks, j3.late_steps, j3.latency_max_ms) == (601, 1, 5.0)
    assert figures.ticks == 1803 and figures.missed_steps == 1 and figures.late_steps == 1
    # The final /diagnostics report each DSP's written answers.
    assert figures.reported == {
        "dsps": ["dsp1", "dsp2", "dsp3"], "ticks": 1803, "missed": 0,
        "jitter_p99_ms": 0.0, "jitter_max_ms": 0.0,
    }


def test_the_collected_dac_words_are_the_ones_the_dsps_wrote(perturbed: OfflineRecording) -> None:
    loop = _collect(perturbed.path)
    j3 = loop.commands[2]
    np.testing.assert_array_equal(j3.dac_word, perturbed.dac_words[:, 2])
    np.testing.assert_array_equal(j3.stamp_ns, np.arange(LAST + 1) * H)
    # /plant/motor_volts carries the board's amplifier output of every step.
    np.testing.assert_array_equal(loop.volts, perturbed.volts)


def test_the_state_stamps_must_match_the_states_received() -> None:
    collector = LoopCollector()
    with pytest.raises(ValueError, match=r"2 /joint_states stamps given for 0 received"):
        collector.recording([0, H], sim_clock=True)
