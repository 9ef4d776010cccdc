"""Files the system will not let a command read or write: one line, exit 1 (read) or 2 (write).

A recording without read permission given to ``info``, ``report``, ``replay`` or ``identify``,
and a ``--record`` path in a directory without write permission, as an unprivileged user meets
them. When the tests run as root (who reads any file) the commands run without the
capabilities that let root past file permissions (``setpriv``), so the kernel refuses as it
would refuse a user.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

PUMA = Path(sys.executable).with_name("puma")
AS_USER = (
    ["setpriv", "--inh-caps=-all", "--bounding-set=-dac_override,-dac_read_search"]
    if os.geteuid() == 0 else []
)

pytestmark = [
    pytest.mark.skipif(os.geteuid() == 0 and shutil.which("setpriv") is None,
                       reason="running as root without setpriv: root reads every file"),
    pytest.mark.timeout(10),  # each refusal well within 10 s, start-up included
]


@pytest.fixture
def locked(tmp_path: Path) -> Iterator[Path]:
    """A directory holding an unreadable recording and a directory nobody may write in."""
    (tmp_path / "secret.mcap").write_bytes(b"\x89MCAP0\r\n")
    (tmp_path / "secret.mcap").chmod(0)
    (tmp_path / "readonly").mkdir(mode=0o555)
    yield tmp_path
    (tmp_path / "readonly").chmod(0o755)  # so that pytest can remove it


def _puma(*argv: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [*AS_USER, str(PUMA), *argv], capture_output=True, text=True, timeout=9, check=False,
    )


@pytest.mark.parametrize("command", [
    ["info"], ["report"], ["replay"], ["identify", "--out", "{d}/out"],
])
def test_an_unreadable_recording_is_refused_in_one_line_with_exit_1(
    command: list[str], locked: Path
) -> None:
    name, *options = command
    done = _puma(name, str(locked / "secret.mcap"), *(o.format(d=locked) for o in options))
    assert done.returncode == 1, done.stderr
    assert done.stderr == f"error: {locked / 'secret.mcap'}: Permission denied\n"


@pytest.mark.parametrize("command", [["run"], ["bringup", "--clock", "sim"]])
def test_a_recording_into_a_read_only_directory_is_refused_before_any_node_starts(
    command: list[str], locked: Path
) -> None:
    path = locked / "readonly" / "run.mcap"
    done = _puma(*command, "--record", str(path))
    assert done.returncode == 2, done.stderr
    assert done.stderr == (
        f"error: --record {path}: cannot write in {path.parent} (Permission denied)\n"
    )
    assert done.stdout == ""  # nothing started: no scenario line, no node
