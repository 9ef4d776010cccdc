"""Node processes forked from one pre-imported interpreter behave as their console scripts."""

from __future__ import annotations

import signal
import time
from pathlib import Path

import pytest

from puma_bringup.forkserver import ForkedProcess, ForkRequest, ForkServer, ForkServerError


def _fork(tmp_path: Path, *requests: tuple[str, str, list[str]]) -> dict[str, ForkedProcess]:
    with ForkServer(["puma"]) as server:
        return server.fork([ForkRequest(name, executable, argv, str(tmp_path / f"{name}.log"))
                            for name, executable, argv in requests])


def _log(tmp_path: Path, name: str) -> str:
    return (tmp_path / f"{name}.log").read_text()


def test_a_forked_script_gets_its_arguments_and_its_exit_code_is_reported(
    tmp_path: Path,
) -> None:
    handles = _fork(tmp_path, ("env", "puma", ["env"]), ("bad", "puma", ["plan", "--h", "-1"]))
    assert handles["env"].wait(timeout=60) == 0
    assert handles["bad"].wait(timeout=60) == 2
    assert "export ROS_DOMAIN_ID=" in _log(tmp_path, "env")
    assert _log(tmp_path, "bad").startswith("error: ")


def test_an_executable_that_is_not_installed_is_refused_with_its_name(tmp_path: Path) -> None:
    with pytest.raises(ForkServerError, match="no console script named 'puma_nothing'"):
        _fork(tmp_path, ("x", "puma_nothing", []))
    with pytest.raises(ForkServerError, match="no console script named 'puma_nothing'"), \
            ForkServer(["puma_nothing"]) as server:  # refused while it loads, before any request
        server.fork([ForkRequest("x", "puma", ["env"], str(tmp_path / "x.log"))])


def test_a_server_never_asked_to_fork_ends_when_closed() -> None:
    server = ForkServer()
    server.close()
    assert server._server.poll() is not None


def _wait_for(path: Path, text: str, timeout_s: float = 60.0) -> None:
    deadline = time.monotonic() + timeout_s
    while text not in path.read_text():
        assert time.monotonic() < deadline, f"{text!r} never in {path}"
        time.sleep(0.05)


@pytest.mark.ros
def test_a_forked_node_carries_its_node_name_stops_cleanly_on_sigint_and_reports_a_kill(
    tmp_path: Path,
) -> None:
    lockstep = ["--ros-args", "-p", "lockstep:=true"]  # idle until its graph is up
    handles = _fork(tmp_path, ("plant", "puma_plant", lockstep),
                    ("killed", "puma_plant", [*lockstep, "-r", "__node:=killed"]))
    plant, killed = handles["plant"], handles["killed"]
    try:
        _wait_for(tmp_path / "plant.log", "lockstep, h = 0.005 s")  # its node is built
        # (the child names itself right after the fork: read it once the node is up)
        assert Path(f"/proc/{plant.pid}/comm").read_text().strip() == "plant"  # its node's name
        assert plant.poll() is None
        plant.send_signal(signal.SIGINT)
        killed.send_signal(signal.SIGKILL)
        assert plant.wait(timeout=30) == 0
        assert killed.wait(timeout=30) == -signal.SIGKILL
        assert "Traceback" not in _log(tmp_path, "plant")
    finally:  # never leave a plant on this test process's domain for the graph tests after
        for handle in handles.values():
            handle.send_signal(signal.SIGKILL)
