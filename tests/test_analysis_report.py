"""The report of a recorded run: ``puma run``'s metrics to the bit, notes for a file cut short,
refusal of a file that holds no run, and the figures."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader

from puma_analysis.figures import write_figures
from puma_analysis.metrics import tracking_metrics
from puma_analysis.recording import RecordingError, read_run
from puma_analysis.report import build_report, format_report
from puma_bag import BagReader
from puma_bringup.offline import run_offline
from puma_bringup.options import RunOptions
from puma_msgs_py import topics
from puma_msgs_py.codecs import DacSpec
from run_recordings import OfflineRecording, record_offline

DAC = DacSpec()
H_S = 0.005


@pytest.fixture(scope="module")
def standard(tmp_path_factory: pytest.TempPathFactory) -> OfflineRecording:
    return record_offline(tmp_path_factory.mktemp("report") / "standard.mcap")


def _cut(source: Path, chunk: int, into: Path) -> Path:
    """``source`` cut in the middle of its ``chunk``-th chunk (0-based)."""
    with source.open("rb") as file:
        summary = make_reader(file).get_summary()
    assert summary is not None
    index = summary.chunk_indexes[chunk]
    into.write_bytes(source.read_bytes()[: index.chunk_start_offset + index.chunk_length // 2])
    return into


def test_the_metrics_are_those_of_the_run_to_the_bit(standard: OfflineRecording) -> None:
    with BagReader(standard.path) as bag:
        report = build_report(bag, DAC)
    offline = run_offline(RunOptions())
    assert [m.as_dict() for m in report.metrics] == [m.as_dict() for m in offline.metrics()]
    assert list(report.metrics) == read_run(standard.path).metrics()
    assert report.notes == () and not report.truncated


def test_a_complete_lockstep_recording_lacks_no_step_and_a_gap_is_named(
    standard: OfflineRecording,
) -> None:
    # The standard run records steps 0 … 1200 (6 s at h = 5 ms) on both every-step topics.
    # Dropping the first 8 states (a recorder that matched the plant late) and the volts of
    # step 600 (one lost mid-run) leaves exactly those.
    run = read_run(standard.path)
    assert run.missing_steps(5_000_000, 1200) == {topics.JOINT_STATES: [],
                                                  topics.MOTOR_VOLTS: []}
    volts = np.r_[0:600, 601:1201]
    gappy = dataclasses.replace(run, stamp_ns=run.stamp_ns[8:], q=run.q[8:],
                                volts_stamp_ns=run.volts_stamp_ns[volts])
    assert gappy.missing_steps(5_000_000, 1200) == {topics.JOINT_STATES: [*range(8)],
                                                    topics.MOTOR_VOLTS: [600]}


def test_the_json_has_puma_runs_joint_keys_and_the_move(standard: OfflineRecording) -> None:
    with BagReader(standard.path) as bag:
        document = json.loads(json.dumps(build_report(bag, DAC).as_dict(), allow_nan=False))
    assert [sorted(j) for j in document["joints"]] == [sorted(
        ["joint", "peak_error_rad", "static_error_rad", "rms_error_rad", "total_error_rad_s"]
    )] * 3
    # The standard move: 1201 setpoints over 6 s at h = 5 ms, every state recorded.
    assert document["move"] == {"start_s": 0.0, "end_s": 6.0, "setpoints": 1201, "h_s": H_S,
                                "recorded_states": 1201}
    assert document["loop"]["ticks"] == 3 * 1201 and document["loop"]["missed_steps"] == 0
    assert document["loop"]["clock"] == "sim"  # /clock was recorded


def test_a_recording_without_clock_messages_is_on_wall_time(tmp_path: Path) -> None:
    path = tmp_path / "wall.mcap"
    options = RunOptions(scenario="setpoint")
    record_offline(path, options, skip=[(topics.CLOCK, k) for k in range(601)])
    with BagReader(path) as bag:
        assert build_report(bag, DAC).loop.clock == "wall"


def test_the_text_shows_the_metrics_table_and_the_loop(standard: OfflineRecording) -> None:
    with BagReader(standard.path) as bag:
        lines = format_report(build_report(bag, DAC)).splitlines()
    assert lines[0].endswith("10812 messages on 18 topics over 6.000 s.")
    # No /upper/status in the offline recording: t = 0 is its first state, stamped 0.
    assert lines[1] == ("t = 0 s: the first /joint_states stamp (the recording has no move "
                        "start on /upper/status), 0.000000000 s on the run's clock")
    assert lines[3].split() == ["joint", "peak", "|e|", "rad", "static", "|e|", "rad", "RMS", "e",
                                "rad", "e_total", "rad·s"]
    assert lines[7].startswith("loop: 3603 ticks (1201 1201 1201; 0 while the plant was idle)")
    assert any(line.startswith("DSPs reported (dsp1, dsp2, dsp3): 3603 ticks") for line in lines)


def test_a_cut_recording_reports_the_recovered_part_of_the_move(
    standard: OfflineRecording, tmp_path: Path
) -> None:
    cut = _cut(standard.path, 3, tmp_path / "cut.mcap")  # in the 4th second
    with BagReader(cut) as bag:
        report = build_report(bag, DAC)
    assert report.truncated and report.run is not None
    # Chunks 0–2 hold the states of t < 3 s: steps 0 … 599.
    n = len(report.run.stamp_ns)
    assert n == 600
    expected = tracking_metrics(standard.plan.table.q[:n], standard.q[:n], H_S)
    assert list(report.metrics) == expected
    assert report.notes == (
        "the file is truncated: every figure covers the recovered part only",
        "the recording stops at 2.995 s, before the move ends at 6.000 s: static |e| is the "
        "error of the last recovered state, not the settled error",
    )
    assert report.loop.ticks == 3 * 600


def test_a_recording_cut_before_the_setpoints_has_no_metrics_and_says_why(
    standard: OfflineRecording, tmp_path: Path
) -> None:
    cut = _cut(standard.path, 0, tmp_path / "cut.mcap")
    with BagReader(cut) as bag:
        report = build_report(bag, DAC)
    assert report.run is None and report.metrics == ()
    assert report.notes[1] == f"no tracking metrics ({cut} has no message on /upper/setpoints)"
    assert report.as_dict()["move"] is None


def test_a_complete_file_without_setpoints_is_no_run(tmp_path: Path) -> None:
    path = tmp_path / "no-move.mcap"
    record_offline(path, RunOptions(scenario="setpoint"), skip=[(topics.SETPOINTS, 0)])
    with BagReader(path) as bag, pytest.raises(
        RecordingError, match=r"no-move\.mcap has no message on /upper/setpoints$"
    ):
        build_report(bag, DAC)


def test_a_lockstep_run_has_three_figures(standard: OfflineRecording, tmp_path: Path) -> None:
    with BagReader(standard.path) as bag:
        report = build_report(bag, DAC, motor_volts=True)
    np.testing.assert_array_equal(report.loop_recording.volts, standard.volts)
    figures = write_figures(report, tmp_path / "figs", DAC)
    assert [p.name for p in figures.paths] == ["positions.png", "errors.png", "volts.png"]
    assert figures.left_out == (
        "timing figure left out: a simulated-time run has no wall-clock timing",
    )
    for path in figures.paths:
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 10_000


def test_a_recording_cut_in_its_first_chunk_has_no_figure_and_says_why(
    standard: OfflineRecording, tmp_path: Path
) -> None:
    cut = _cut(standard.path, 0, tmp_path / "cut.mcap")
    with BagReader(cut) as bag:
        report = build_report(bag, DAC, motor_volts=True)
    figures = write_figures(report, tmp_path / "figs", DAC)
    assert figures.paths == ()
    assert figures.left_out == (
        "positions and errors figures left out: the recording lost the move",
        "volts and timing figures left out: the recording has no loop message",
    )
