"""``puma report``: the metrics of the ``puma run`` that made a recording, to the bit, and its
loop as the recording shows it; figures; files cut at any byte; no rclpy anywhere on the way.

The graph tests (``ros``) record one composed lockstep run with ``puma run`` itself and compare
its JSON with ``puma report``'s; the others use the offline loop written in the recorder's
layout (tests/run_recordings.py).
"""

from __future__ import annotations

import json
import os
import random
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from puma_analysis.recording import read_run
from puma_bag import BagReader
from puma_bag.mcapfile import MAGIC, RECORD_HEADER
from puma_bringup.options import RunOptions
from puma_msgs_py import topics
from puma_tools.cli import main
from run_recordings import OfflineRecording, record_offline

PUMA = str(Path(sys.executable).with_name("puma"))
LOOP_TOPICS = (
    topics.CLOCK, topics.JOINT_STATES, topics.MOTOR_VOLTS,
    *(topics.sensors_topic(j) for j in topics.JOINTS),
    *(topics.command_topic(j) for j in topics.JOINTS),
)


@pytest.fixture(scope="module")
def standard(tmp_path_factory: pytest.TempPathFactory) -> OfflineRecording:
    return record_offline(tmp_path_factory.mktemp("report") / "standard.mcap")


def _main_json(args: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, Any, str]:
    code = main(args)
    out, err = capsys.readouterr()
    return code, json.loads(out) if code == 0 else out, err


# -- offline recordings -----------------------------------------------------------------------


def test_report_gives_the_metrics_puma_run_offline_prints(
    standard: OfflineRecording, capsys: pytest.CaptureFixture[str]
) -> None:
    code, run, _ = _main_json(["run", "--offline", "--json"], capsys)
    assert code == 0
    code, report, _ = _main_json(["report", str(standard.path), "--json"], capsys)
    assert code == 0
    assert report["joints"] == run["joints"]
    assert report["loop"]["ticks"] == run["loop"]["ticks"] == 3 * 1201
    assert report["figures"] == [] and report["notes"] == []
    code = main(["report", str(standard.path)])
    text = capsys.readouterr().out.splitlines()
    assert code == 0
    assert "timing: none in simulated time (every answer is logged at its step's stamp)" in text


def test_plot_writes_the_figures_and_lists_them(
    standard: OfflineRecording, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code, report, _ = _main_json(
        ["report", str(standard.path), "--json", "--plot", str(tmp_path / "figs")], capsys
    )
    assert code == 0
    assert report["figures"] == [
        str(tmp_path / "figs" / name)
        for name in ("positions.png", "errors.png", "volts.png")
    ]
    assert report["figures_left_out"] == [
        "timing figure left out: a simulated-time run has no wall-clock timing"
    ]
    assert all(Path(p).read_bytes()[:4] == b"\x89PNG" for p in report["figures"])


def test_report_never_crashes_on_a_file_cut_at_any_byte(
    standard: OfflineRecording, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    data = standard.path.read_bytes()
    _, length = RECORD_HEADER.unpack_from(data, len(MAGIC))
    header_end = len(MAGIC) + RECORD_HEADER.size + int(length)
    rng = random.Random(1991)
    cuts = sorted({0, 7, header_end - 1, header_end, *rng.sample(range(len(data)), 46)})
    cut = tmp_path / "cut.mcap"
    with_metrics = 0
    for size in cuts:
        cut.write_bytes(data[:size])
        code, report, err = _main_json(["report", str(cut), "--json"], capsys)
        if size < header_end:
            assert code == 2 and err.count("\n") == 1, size
            assert err.startswith(f"error: {cut} is cut short before the end of its MCAP header")
            continue
        assert code == 0, (size, err)
        assert report["truncated"] is True and "is truncated" in report["status"], size
        assert report["notes"][0] == (
            "the file is truncated: every figure covers the recovered part only"
        )
        with BagReader(cut) as bag:
            commands = sum(bag.topics[t].message_count for t in bag.topics if "command" in t)
        assert report["loop"]["ticks"] == commands, size
        with_metrics += bool(report["joints"])
    assert with_metrics > 30  # most cuts fall after the first chunk, which holds the move


def test_a_file_that_is_not_mcap_exits_2_with_one_sentence(tmp_path: Path) -> None:
    path = tmp_path / "run.mcap"
    path.write_bytes(b"PK\x03\x04 a zip file")
    out = subprocess.run([PUMA, "report", str(path)], capture_output=True, text=True,
                         timeout=60, check=False)
    assert out.returncode == 2 and out.stdout == ""
    assert out.stderr.startswith(f"error: {path} is not an MCAP file: it starts with b'PK")
    assert out.stderr.count("\n") == 1


def test_a_complete_recording_without_a_move_exits_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "idle.mcap"
    record_offline(path, RunOptions(scenario="setpoint"), skip=[(topics.SETPOINTS, 0)])
    code = main(["report", str(path)])
    _, err = capsys.readouterr()
    assert code == 2
    assert err == f"error: {path} has no message on /upper/setpoints\n"


_NO_RCLPY = """
import json, sys
from puma_tools.cli import main
from puma_analysis.recording import read_run
path, figures = sys.argv[1], sys.argv[2]
codes = [main(["info", path]), main(["report", path, "--json", "--plot", figures])]
read_run(path).metrics()
loaded = sorted(m for m in sys.modules if m == "rclpy" or m.startswith("rclpy."))
print(json.dumps({"codes": codes, "rclpy": loaded}), file=sys.stderr)
"""


def test_info_report_and_read_run_never_import_rclpy(
    standard: OfflineRecording, tmp_path: Path
) -> None:
    out = subprocess.run(
        [sys.executable, "-c", _NO_RCLPY, str(standard.path), str(tmp_path / "figs")],
        capture_output=True, text=True, timeout=60, check=False, env=os.environ.copy(),
    )
    assert out.returncode == 0, out.stderr
    result = json.loads(out.stderr.splitlines()[-1])
    assert result == {"codes": [0, 0], "rclpy": []}
    assert len(list((tmp_path / "figs").glob("*.png"))) == 3  # no timing in simulated time


# -- a composed graph run, recorded by puma run -----------------------------------------------


@pytest.fixture(scope="module")
def graph_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    """``puma run --composed --json --record``: the standard scenario, PID, lockstep."""
    workdir = tmp_path_factory.mktemp("graph")
    path = workdir / "standard.mcap"
    out = subprocess.run(
        [PUMA, "run", "--composed", "--json", "--record", str(path)], capture_output=True,
        text=True, timeout=120, cwd=workdir, env=os.environ.copy(), check=False,
    )
    assert out.returncode == 0, out.stderr
    summary: dict[str, Any] = json.loads(out.stdout)
    return path, summary


@pytest.mark.ros
def test_report_of_a_graph_recording_gives_exactly_the_metrics_of_its_run(
    graph_run: tuple[Path, dict[str, Any]], capsys: pytest.CaptureFixture[str]
) -> None:
    path, run = graph_run
    code, report, _ = _main_json(["report", str(path), "--json"], capsys)
    assert code == 0
    # The same floats, through the same JSON encoder: bit for bit.
    assert report["joints"] == run["joints"]
    assert report["joints"] == [m.as_dict() for m in read_run(path).metrics()]
    # Ticks as puma run counts them (the DSPs' reports) and as the recording shows them.
    loop = report["loop"]
    assert loop["ticks"] == run["loop"]["ticks"] == loop["reported"]["ticks"] == 3 * 1201
    assert (loop["clock"], loop["steps"], loop["lost_steps"]) == ("sim", 1201, 0)
    assert (loop["missed_steps"], loop["repeated_steps"], loop["late_steps"]) == (0, 0, 0)


@pytest.mark.ros
def test_info_of_a_graph_recording_counts_what_the_reader_counts(
    graph_run: tuple[Path, dict[str, Any]], capsys: pytest.CaptureFixture[str]
) -> None:
    path, _ = graph_run
    code, info, _ = _main_json(["info", str(path), "--json"], capsys)
    assert code == 0
    with BagReader(path) as bag:
        assert {t["topic"]: t["count"] for t in info["topics"]} == {
            name: t.message_count for name, t in bag.topics.items()
        }
        assert info["message_count"] == bag.message_count
    by_topic = {t["topic"]: t for t in info["topics"]}
    # 6 s at h = 5 ms: steps 0 … 1200 on every loop topic, at 200 Hz of simulated time;
    # /clock on every 4th step (the plant's clock_hz 50): steps 0, 4, …, 1200.
    for name in LOOP_TOPICS:
        expected = (301, 50.0) if name == topics.CLOCK else (1201, 200.0)
        assert (by_topic[name]["count"], by_topic[name]["rate_hz"]) == expected, name
    assert info["truncated"] is False and info["duration_s"] == 6.0
