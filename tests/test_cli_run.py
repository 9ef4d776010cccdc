"""``puma run`` started as a user starts it: a subprocess, its JSON, its exit code."""

from __future__ import annotations

import dataclasses
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from puma_bringup.graph import describe_graph
from puma_bringup.launcher import Outcome, run_processes
from puma_bringup.options import RunOptions, plan_run
from puma_dsp.laws import law_names
from puma_runtime import realtime
from puma_runtime.shm import SHM_DIR
from puma_tools.cli import run as run_cli

PUMA = str(Path(sys.executable).with_name("puma"))
DSP = str(Path(sys.executable).with_name("puma_dsp"))


def _puma(*args: str, cwd: Path, timeout: float = 120.0) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [PUMA, *args], capture_output=True, text=True, timeout=timeout, cwd=cwd,
        env=os.environ.copy(), check=False,
    )


@pytest.mark.ros
def test_puma_run_prints_the_metrics_as_json_and_exits_0(tmp_path: Path) -> None:
    record = tmp_path / "standard.mcap"
    out = _puma("run", "--json", "--record", str(record), cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    summary = json.loads(out.stdout)
    assert (summary["scenario"], summary["law"], summary["clock"], summary["sensors"]) == (
        "standard", "pid", "sim", "hardware",
    )
    assert summary["mode"] == "processes" and summary["recording"] == str(record)
    assert record.exists()
    # Three DSPs answered every step 0 … 1200 of the 6 s run, none missed.
    assert summary["loop"]["ticks"] == 3 * 1201 and summary["loop"]["missed"] == 0
    assert summary["recording_missing_steps"] == 0  # every step's state recorded
    # Every node process's peak RSS, and the recorder's writer process as its child.
    rss = summary["loop"]["peak_rss_mb"]
    assert set(rss) == {"plant", "board", "dsp1", "dsp2", "dsp3", "upper", "recorder",
                        "recorder:children"}
    assert 0.0 < rss["recorder:children"] < rss["recorder"]  # the writer is the smaller
    assert [j["joint"] for j in summary["joints"]] == [1, 2, 3]
    # The hardware-sensor PID figures (offline: 0.0027 / 0.0108 / 0.0015 rad).
    for joint in summary["joints"]:
        assert 0.0 < joint["peak_error_rad"] < 0.015
        assert joint["static_error_rad"] < 1e-4


def test_puma_run_offline_needs_no_ros_and_matches_the_graph_figures(tmp_path: Path) -> None:
    out = _puma("run", "--offline", "--json", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    summary = json.loads(out.stdout)
    assert summary["mode"] == "offline" and summary["recording"] is None
    assert round(summary["joints"][1]["peak_error_rad"], 4) == 0.0108


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--law", "lqr"], "invalid choice: 'lqr'"),
        (["--sensors", "ideal"], "--sensors ideal is the thesis's simulation: offline only"),
        (["--scenario", "nope"], "--scenario 'nope' is neither a built-in scenario"),
    ],
)
def test_puma_run_refuses_bad_arguments_with_exit_2(
    args: list[str], message: str, tmp_path: Path
) -> None:
    out = _puma("run", *args, cwd=tmp_path)
    assert out.returncode == 2
    assert message in out.stderr


@pytest.mark.ros
def test_a_dsp_started_with_an_unknown_law_exits_2_naming_the_valid_laws() -> None:
    out = subprocess.run(
        [DSP, "--ros-args", "-p", "law:=lqr"], capture_output=True, text=True, timeout=60,
        env=os.environ.copy(), check=False,
    )
    assert out.returncode == 2
    valid = ", ".join(law_names())
    assert f"unknown control law 'lqr'; the valid names are {valid}" in out.stderr


def _children(pid: int) -> list[int]:
    """PIDs whose parent is ``pid`` (from /proc)."""
    found = []
    for status in Path("/proc").glob("[0-9]*/status"):
        try:
            fields = dict(
                line.split(":\t", 1) for line in status.read_text().splitlines() if ":\t" in line
            )
        except OSError:
            continue
        if fields.get("PPid", "").strip() == str(pid):
            found.append(int(status.parent.name))
    return found


def _node_processes(launcher: int) -> list[int]:
    """The node processes of the run ``launcher`` started: the children of its fork server."""
    return [node for server in _children(launcher)
            if "puma_bringup.forkserver" in Path(f"/proc/{server}/cmdline").read_text()
            for node in _children(server)]


def _start_run(
    tmp_path: Path, clock: str = "wall"
) -> tuple[subprocess.Popen[str], list[int]]:
    """Start a long ``puma run``; return it once its seven nodes are running."""
    process = subprocess.Popen(
        [PUMA, "run", "--clock", clock, "--run-length", "60", "--json"], cwd=tmp_path,
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=os.environ.copy(),
    )
    deadline = time.monotonic() + 60.0
    children: list[int] = []
    while len(children) < 7 and time.monotonic() < deadline:
        children = _node_processes(process.pid)
        time.sleep(0.1)  # polling /proc for the node processes, bounded by the deadline
    assert len(children) == 7, f"only {len(children)} node processes started"
    return process, children


def _alive(pids: list[int]) -> list[int]:
    return [pid for pid in pids if Path(f"/proc/{pid}").exists()
            and "zombie" not in Path(f"/proc/{pid}/status").read_text().lower()]


@pytest.mark.ros
@pytest.mark.parametrize(("clock", "signum"), [
    ("wall", signal.SIGINT), ("wall", signal.SIGTERM), ("sim", signal.SIGINT),
    ("sim", signal.SIGTERM),
])
def test_ctrl_c_or_sigterm_stops_every_node_process_cleanly_and_exits_130(
    tmp_path: Path, clock: str, signum: signal.Signals
) -> None:
    process, children = _start_run(tmp_path, clock)
    time.sleep(1.0)  # the loop running, the move under way
    process.send_signal(signum)
    out, err = process.communicate(timeout=60)
    assert process.returncode == 130, err
    assert json.loads(out)["outcome"] == "interrupted"
    assert _alive(children) == []
    # Every node stopped without a traceback (the logs of a run that did not finish are kept).
    kept = Path(err.split("the nodes' logs are kept in ")[1].split()[0])
    try:
        logs = {log.name: log.read_text() for log in kept.glob("*.log")}
        assert len(logs) == 7
        assert {name: "Traceback" in text for name, text in logs.items()} == dict.fromkeys(
            logs, False)
    finally:
        shutil.rmtree(kept, ignore_errors=True)


@pytest.mark.ros
def test_a_node_process_that_dies_stops_the_run_with_exit_3_naming_it(tmp_path: Path) -> None:
    process, children = _start_run(tmp_path)
    dsp = next(pid for pid in children if Path(f"/proc/{pid}/comm").read_text() == "dsp2\n")
    os.kill(dsp, signal.SIGKILL)
    out, err = process.communicate(timeout=60)
    assert process.returncode == 3, err
    assert "exited with code -9" in json.loads(out)["outcome"]
    assert _alive(children) == []


@pytest.mark.parametrize(("priority", "refusal", "warned"), [
    (50, "SCHED_FIFO priority 50 refused ([Errno 1] Operation not permitted); running "
         "unprioritised (grant CAP_SYS_NICE …)", True),
    (50, "", False),  # granted: nothing to say
    (0, "never asked", False),  # the option's default: the host is not asked
])
def test_puma_run_says_when_the_host_refuses_the_lockstep_priority(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str],
    priority: int, refusal: str, warned: bool,
) -> None:
    # The nodes log a refusal only in their own logs; puma run asks the host first and says it.
    asked: list[int] = []

    def refuse(p: int) -> str:
        asked.append(p)
        return refusal

    monkeypatch.setattr(realtime, "realtime_refusal", refuse)
    run_cli._warn_if_unprioritised(priority)
    err = capsys.readouterr().err
    assert (err == f"warning: --lockstep-priority 50: {refusal}\n") if warned else err == ""
    assert asked == ([priority] if priority else [])


@pytest.mark.ros
def test_a_run_removes_the_shared_memory_an_earlier_killed_run_left(tmp_path: Path) -> None:
    # A SIGKILLed run cannot remove its Fast DDS segments; the next run does, before it starts.
    # An unlocked segment an hour old is such a zombie (puma_runtime.shm).
    segment = SHM_DIR / "fastrtps_zombie0123456789"
    lock = segment.with_name(segment.name + "_el")
    for path in (segment, lock):
        path.write_bytes(b"")
        os.utime(path, (time.time() - 3600.0,) * 2)
    try:
        out = subprocess.run([PUMA, "run", "--composed", "--json", "--run-length", "4"],
                             cwd=tmp_path, capture_output=True, text=True, timeout=100,
                             env=os.environ.copy(), check=False)
        assert out.returncode == 0, out.stderr
        assert not segment.exists() and not lock.exists()
    finally:
        segment.unlink(missing_ok=True)
        lock.unlink(missing_ok=True)


@pytest.mark.ros
def test_a_node_that_refuses_its_parameters_ends_the_run_at_once_saying_why(
    tmp_path: Path,
) -> None:
    specs = describe_graph(plan_run(RunOptions()), None)
    bad = [dataclasses.replace(s, parameters={**s.parameters, "h": 0.5}) if s.name == "dsp2"
           else s for s in specs]
    result = run_processes(bad, 60.0, True, tmp_path / "run")
    assert result.outcome is Outcome.NODE_EXITED  # at once, not a timeout of the others
    assert result.reason == (
        "node dsp2 exited with code 2: error: parameter h: 0.5 is outside its range "
        f"0.0001..0.1 (log: {tmp_path / 'run' / 'dsp2.log'})"
    )
