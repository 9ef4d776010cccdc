"""Another graph on the run's domain is detected and named: its nodes' statuses come from
processes the run did not start (every status carries its publisher's ``host:pid``), and both
runs stop with exit code 6 saying so. A node that ended is not heard, so a stale discovery
entry is never taken for one."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
import rclpy
from rclpy.context import Context

from puma_bringup.monitor import RunMonitor
from puma_msgs_py.codecs.diagnostics import (
    OK,
    PROCESS_KEY,
    Status,
    diagnostics_from_msg,
    diagnostics_to_msg,
    process_id,
    status_from_msg,
    status_to_msg,
)
from puma_msgs_py.faults import Fault, FaultKind, fault_status

pytestmark = pytest.mark.ros

PUMA = str(Path(sys.executable).with_name("puma"))


def test_every_published_status_names_its_process_and_decoding_takes_it_out_of_the_values(
) -> None:
    msg = status_to_msg(Status("plant", OK, "ready", {"state": "running"}))
    assert (msg.values[-1].key, msg.values[-1].value) == (PROCESS_KEY, process_id())
    assert process_id() == process_id(os.getpid()) and process_id().endswith(f":{os.getpid()}")
    status = status_from_msg(msg)
    assert status.values == {"state": "running"}
    assert status.process == process_id()


@pytest.fixture
def monitor() -> Iterator[RunMonitor]:
    context = Context()
    rclpy.init(context=context)
    node = RunMonitor(context=context)
    try:
        yield node
    finally:
        node.destroy_node()  # type: ignore[no-untyped-call]
        rclpy.shutdown(context=context)


def _heard(monitor: RunMonitor, status: Status, process: str) -> None:
    msg = diagnostics_to_msg(0, [status])
    msg.status[0].values[-1].value = process  # as that process would have published it
    monitor._on_diagnostics(msg)


def test_a_status_from_a_process_the_run_did_not_start_is_foreign_and_not_the_runs(
    monitor: RunMonitor, monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setenv("ROS_DOMAIN_ID", "7")
    monitor.expect("plant", "vm:100")
    monitor.expect("dsp2", "vm:102")
    _heard(monitor, Status("plant", OK, "ready", {}), "vm:100")
    _heard(monitor, Status("dsp3", OK, "ready", {}), "vm:999")  # not started here: no claim
    assert monitor.foreign == {} and not monitor.settled.done()  # type: ignore[no-untyped-call]
    _heard(monitor, fault_status(Fault(1, FaultKind.WATCHDOG, "tripped", "dsp2")), "vm:555")
    _heard(monitor, Status("plant", 2, "stalled", {}), "vm:556")
    assert monitor.foreign == {"dsp2": "vm:555", "plant": "vm:556"}
    assert monitor.settled.done()  # type: ignore[no-untyped-call]
    assert monitor.faults == [] and monitor.errors == {}  # the other graph's, not this run's
    assert monitor.latest["plant"].message == "ready"
    assert monitor.cross_talk() == (
        "another graph runs on ROS_DOMAIN_ID 7: /dsp2 is heard from process vm:555, not from "
        "this run's vm:102; give each run its own domain (unset ROS_DOMAIN_ID and puma run "
        "claims a free one) or a namespace"
    )


def test_the_first_foreign_status_is_announced_once_under_the_operators_name_for_the_other_run(
    monitor: RunMonitor, monkeypatch: pytest.MonkeyPatch,
) -> None:
    sent: list[object] = []
    monkeypatch.setattr(monitor._diagnostics, "publish", sent.append)
    monitor.expect("plant", "vm:100")
    _heard(monitor, Status("plant", 2, "stalled", {}), "vm:556")
    _heard(monitor, Status("plant", OK, "ready", {}), "vm:557")
    assert len(sent) == 1
    (announced,) = diagnostics_from_msg(sent[0])[1]
    assert announced.name == "operator" and announced.process == process_id()
    assert announced.message == monitor.cross_talk()


def test_another_runs_operator_announcing_cross_talk_is_foreign_here(monitor: RunMonitor) -> None:
    _heard(monitor, Status("operator", 1, "another graph runs on …", {}), "vm:556")
    assert monitor.foreign == {"operator": "vm:556"}
    _heard(monitor, Status("operator", 1, "its own word", {}), process_id())
    assert monitor.foreign == {"operator": "vm:556"}


def test_two_runs_on_one_exported_domain_both_stop_with_exit_6_naming_the_other(
    tmp_path: Path,
) -> None:
    command = [PUMA, "run", "--run-length", "30", "--timeout", "60"]
    runs: list[subprocess.Popen[str]] = []
    try:
        for k in range(2):  # the second once the first is up: it hears the first at once
            runs.append(subprocess.Popen(
                [*command, "--record", str(tmp_path / f"{k}.mcap")], cwd=tmp_path,
                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
            ))
            time.sleep(1.5)
        errors = [run.communicate(timeout=90)[1] for run in runs]
    finally:
        for run in runs:
            if run.poll() is None:
                run.kill()
                run.wait()
    domain = os.environ["ROS_DOMAIN_ID"]
    for run, stderr in zip(runs, errors, strict=True):
        assert run.returncode == 6, stderr
        assert f"outcome: another graph runs on ROS_DOMAIN_ID {domain}: /" in stderr
        assert "Traceback" not in stderr


def test_an_upper_status_whose_start_is_not_a_time_gives_no_origin_and_raises_nothing(
    monitor: RunMonitor,
) -> None:
    monitor._on_status(status_to_msg(Status("upper", OK, "downloaded", {"start": "soon"})))
    assert monitor.move_start_ns is None
    monitor._on_status(status_to_msg(Status("upper", OK, "downloaded", {"start": "1.5"})))
    assert monitor.move_start_ns == 1_500_000_000
