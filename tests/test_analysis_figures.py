"""``puma report``'s time origin and figures: every time is s from the first move's start (the
``"start"`` of ``/upper/status``, else the first ``/joint_states``), in wall time as in simulated
time; one volts panel per joint with the DSP's command and the amplifier's output told apart;
the timing figure on the wall clock only, its absence said in one sentence.

The wall-clock recordings are the offline loop shifted to Unix epoch ns with no ``/clock``
(tests/run_recordings.py), the move 1 s after the first state (``RunOptions(clock="wall")``'s
lead).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pytest

from puma_analysis.figures import NO_WALL_TIMING, draw, figure_specs, write_figures
from puma_analysis.report import RunReport, build_report, format_report
from puma_analysis.timeorigin import TimeOrigin, time_origin
from puma_bag import BagReader
from puma_bringup.options import RunOptions
from puma_msgs_py import topics
from puma_msgs_py.codecs import DacSpec, dac_words_to_volts
from puma_tools.cli import main
from run_recordings import OfflineRecording, record_offline

DAC = DacSpec()
#: A wall-clock run's ROS time: Unix epoch ns, not on the 5 ms grid.
EPOCH_NS = 1_798_194_492_739_987_600
LEAD_NS = 1_000_000_000  # RunOptions(clock="wall"): the move starts 1 s after the first step
MOVE_AXIS = "t from the move's start (s)"
WALL = RunOptions(scenario="setpoint", clock="wall")
NO_CLOCK = [(topics.CLOCK, k) for k in range(1000)]  # every /clock of the 4 s run


def _report(path: Path) -> RunReport:
    with BagReader(path) as bag:
        return build_report(bag, DAC, motor_volts=True)


@pytest.fixture(scope="module")
def wall(tmp_path_factory: pytest.TempPathFactory) -> OfflineRecording:
    # Joint 1's last answer is received 50 ms late, after the plant's last state: an idle tick.
    path = tmp_path_factory.mktemp("figures") / "wall.mcap"
    return record_offline(path, WALL, epoch_ns=EPOCH_NS, upper_status=True, skip=NO_CLOCK,
                          delay_ns={(topics.command_topic(1), 800): 50_000_000})


@pytest.fixture(scope="module")
def sim(tmp_path_factory: pytest.TempPathFactory) -> OfflineRecording:
    path = tmp_path_factory.mktemp("figures") / "sim.mcap"
    return record_offline(path, RunOptions(scenario="setpoint"), upper_status=True)


def test_time_origin_prefers_the_move_start_then_the_first_state() -> None:
    assert time_origin(7, [3, 1]) == TimeOrigin(7, "move start")
    assert time_origin(None, [3, 1]) == TimeOrigin(1, "first state")
    assert time_origin(None, []) == TimeOrigin(0, "clock zero")
    assert TimeOrigin(7, "move start").label == MOVE_AXIS
    assert "first /joint_states" in TimeOrigin(1, "first state").label


def test_seconds_from_an_epoch_origin_keep_the_ns() -> None:
    origin = TimeOrigin(EPOCH_NS, "move start")
    # 1 ns after an epoch origin is 1e-9 s; float64 of the epoch itself would lose it.
    np.testing.assert_array_equal(origin.seconds([EPOCH_NS + 1, EPOCH_NS - 5_000_000]),
                                  [1e-9, -0.005])


def test_a_wall_recording_counts_from_the_move_start_on_upper_status(
    wall: OfflineRecording,
) -> None:
    report = _report(wall.path)
    assert report.origin == TimeOrigin(EPOCH_NS + LEAD_NS, "move start")
    assert report.run is not None
    assert report.origin.seconds(report.run.stamp_ns[:1]).tolist() == [-1.0]
    # The setpoint scenario: 601 setpoints over 3 s from the move's start.
    move = report.move_summary()
    assert move is not None and (move["start_s"], move["end_s"]) == (0.0, 3.0)
    assert report.as_dict()["time_origin"] == {
        "clock_s": (EPOCH_NS + LEAD_NS) / 1e9, "clock": "1798194493.739987600",
        "source": "move start",
    }
    lines = format_report(report).splitlines()
    assert lines[1] == "t = 0 s: the move's start, 1798194493.739987600 s on the run's clock"
    assert lines[2].startswith("move: 601 setpoints from 0.000 s to 3.000 s (h = 5 ms)")
    assert any(line.startswith("timing (wall time): answer latency p99 ") for line in lines)


def test_without_upper_status_the_first_state_is_the_origin_and_the_axis_says_so(
    tmp_path: Path,
) -> None:
    path = tmp_path / "no-status.mcap"
    record_offline(path, WALL, epoch_ns=EPOCH_NS, skip=NO_CLOCK)
    report = _report(path)
    assert report.origin == TimeOrigin(EPOCH_NS, "first state")
    lines = format_report(report).splitlines()
    assert lines[1].startswith("t = 0 s: the first /joint_states stamp (the recording has no "
                               "move start on /upper/status)")
    assert lines[2].startswith("move: 601 setpoints from 1.000 s to 4.000 s")
    specs, _ = figure_specs(report, DAC)
    assert {s.xlabel for s in specs} == {
        "t from the first /joint_states (s; no move start recorded)"
    }


def test_every_wall_figure_is_against_the_move_start_with_no_epoch_offset(
    wall: OfflineRecording,
) -> None:
    specs, left_out = figure_specs(_report(wall.path), DAC)
    assert [s.name for s in specs] == ["positions.png", "errors.png", "volts.png", "timing.png"]
    assert left_out == []
    for spec in specs:
        figure = draw(spec)
        try:
            figure.canvas.draw()
            axis = figure.axes[-1]
            assert axis.get_xlabel() == MOVE_AXIS
            assert axis.xaxis.get_offset_text().get_text() == ""  # no "+1.798e9"
            # The run: 1 s before the move, then its 3 s (the errors: the move only), plus
            # matplotlib's 5 % margins; on the epoch axis these would be about 1.8e9.
            first = 0.0 if spec.name == "errors.png" else -1.0
            low, high = axis.get_xlim()
            assert first - 0.5 < low <= first and 3.0 <= high < 3.5, spec.name
        finally:
            plt.close(figure)


def test_the_volts_figure_has_a_panel_per_joint_command_and_output_told_apart(
    wall: OfflineRecording,
) -> None:
    specs, _ = figure_specs(_report(wall.path), DAC)
    volts = next(s for s in specs if s.name == "volts.png")
    assert [p.ylabel for p in volts.panels] == ["joint 1 (V)", "joint 2 (V)", "joint 3 (V)"]
    for j, panel in enumerate(volts.panels):
        command, output = panel.lines
        assert (command.label, output.label) == ("DSP command (DAC word → V)",
                                                 "amplifier output (V)")
        assert command.style != output.style and command.width != output.width
        # Joint 1's idle answer (received after the plant's last state) is not drawn.
        answered = slice(0, 800) if j == 0 else slice(None)
        np.testing.assert_array_equal(
            command.y, dac_words_to_volts(wall.dac_words[answered, j], DAC))
        np.testing.assert_array_equal(output.y, wall.volts[:, j])
    figure = draw(volts)
    try:
        assert len(figure.axes) == 3
        legend = figure.axes[0].get_legend()
        assert legend is not None
        assert [t.get_text() for t in legend.get_texts()] == [
            "DSP command (DAC word → V)", "amplifier output (V)"]
        lines = figure.axes[0].get_lines()
        assert lines[0].get_color() != lines[1].get_color()
        assert lines[0].get_linestyle() != lines[1].get_linestyle()
    finally:
        plt.close(figure)


def test_the_timing_figure_leaves_the_idle_answers_out(wall: OfflineRecording) -> None:
    specs, _ = figure_specs(_report(wall.path), DAC)
    timing = next(s for s in specs if s.name == "timing.png")
    latency = timing.panels[1].lines
    # 801 steps; joint 1's last answer came 50 ms late, after the plant stopped: left out.
    assert [len(line.y) for line in latency] == [800, 801, 801]
    assert max(float(line.y.max()) for line in latency) == 0.0


def test_a_simulated_time_run_leaves_the_timing_figure_out_and_says_so(
    sim: OfflineRecording, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    figures = write_figures(_report(sim.path), tmp_path / "figs", DAC)
    assert [p.name for p in figures.paths] == ["positions.png", "errors.png", "volts.png"]
    assert figures.left_out == (NO_WALL_TIMING,)
    assert main(["report", str(sim.path), "--plot", str(tmp_path / "cli")]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[-1] == "timing figure left out: a simulated-time run has no wall-clock timing"
    assert not (tmp_path / "cli" / "timing.png").exists()
