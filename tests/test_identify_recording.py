"""``puma_tools.identify.from_recording``: a run's counter and DAC words from its MCAP file give
the same samples, hence the same estimates, as the offline loop's words in memory.

The recordings are made by the offline loop in the recorder's layout (tests/run_recordings.py,
no ROS); the in-memory words come from :class:`puma_bringup.offline.StepTrace`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from puma_bringup.options import RunOptions
from puma_description.board import load_board_spec
from puma_msgs_py import topics
from puma_tools.cli import main
from puma_tools.identify import IdentifyError, estimate, recording_samples, run_samples
from puma_tools.identify.from_recording import read_words
from run_recordings import OfflineRecording, record_offline


@pytest.fixture(scope="module")
def standard(tmp_path_factory: pytest.TempPathFactory) -> OfflineRecording:
    return record_offline(tmp_path_factory.mktemp("identify") / "standard.mcap")


def _half_counts() -> np.ndarray:
    return np.array([0.5 * c.encoder.rad_per_count for c in load_board_spec().joints])


def test_a_recording_gives_the_samples_and_estimates_of_the_run_in_memory(
    standard: OfflineRecording,
) -> None:
    recorded = recording_samples(standard.path)
    in_memory, words = run_samples(RunOptions())
    assert words.held == 0
    for j in (1, 2, 3):
        np.testing.assert_array_equal(recorded[j].y, in_memory[j].y)
        np.testing.assert_array_equal(recorded[j].u, in_memory[j].u)
        assert recorded[j].h == in_memory[j].h == 0.005
    from_file, from_memory = estimate(recorded), estimate(in_memory)
    for j in (1, 2, 3):
        np.testing.assert_array_equal(from_file[j].theta, from_memory[j].theta)
        assert from_file[j].final == from_memory[j].final


def test_the_angles_are_the_counters_and_the_volts_the_dac_words(
    standard: OfflineRecording,
) -> None:
    samples = recording_samples(standard.path)
    for j in (1, 2, 3):
        # A preset counter rounds to the nearest count: within half a count of the truth.
        assert np.max(np.abs(samples[j].y - standard.q[:, j - 1])) <= _half_counts()[j - 1]
        # 80 V over 4096 words: 19.53 mV per word through the ×4 amplifier.
        np.testing.assert_allclose(samples[j].u, standard.dac_words[:, j - 1] * 80.0 / 4096)


def test_a_homing_run_is_identified_from_its_index_reset(tmp_path: Path) -> None:
    made = record_offline(tmp_path / "homing.mcap", RunOptions(homing=True))
    samples = recording_samples(made.path)
    n = len(samples[1].y)
    assert n < len(made.q)  # the record starts after the last joint's index reset
    for j in (1, 2, 3):
        assert np.max(np.abs(samples[j].y - made.q[-n:, j - 1])) <= _half_counts()[j - 1]


def test_a_lost_sensor_step_is_refused_and_a_lost_command_held(tmp_path: Path) -> None:
    gap = record_offline(tmp_path / "gap.mcap", skip={(topics.sensors_topic(2), 300)})
    with pytest.raises(IdentifyError, match=r"skip from t = 1\.495 s to 1\.505 s"):
        read_words(gap.path)
    held = record_offline(tmp_path / "held.mcap", skip={(topics.command_topic(3), 300)})
    words = read_words(held.path)
    assert words.held == 1
    assert words.dac[300, 2] == words.dac[299, 2]  # the card holds the last word


def test_missing_files_and_topics_are_refused(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match=r"nowhere\.mcap does not exist"):
        recording_samples(tmp_path / "nowhere.mcap")
    silent = record_offline(
        tmp_path / "silent.mcap",
        skip={(topics.command_topic(1), k) for k in range(1201)},
    )
    with pytest.raises(IdentifyError, match="no message on /board/joint1/command"):
        recording_samples(silent.path)


def test_a_run_with_ideal_sensors_has_no_words() -> None:
    with pytest.raises(IdentifyError, match="sensors 'ideal'"):
        run_samples(RunOptions(sensors="ideal"))


def test_a_recording_cut_short_is_identified_from_what_it_kept_and_says_so(
    standard: OfflineRecording, tmp_path: Path, capsys: pytest.CaptureFixture[str],
) -> None:
    cut = tmp_path / "cut.mcap"
    data = standard.path.read_bytes()
    cut.write_bytes(data[: len(data) * 3 // 4])
    assert read_words(standard.path).truncation == ""
    words = read_words(cut)
    assert words.truncation.startswith(f"{cut} is truncated")
    assert main(["identify", str(cut), "--out", str(tmp_path / "out")]) == 0
    assert capsys.readouterr().err == f"warning: {words.truncation}\n"
    assert f"The recording is cut short: {words.truncation}" in (
        tmp_path / "out" / "summary.md").read_text()
