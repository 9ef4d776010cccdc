"""A run's temporary folder goes however the run ends: removed when it ends well, kept (and
said) when it does not, and removed by the next run when the run was killed (SIGKILL)."""

from __future__ import annotations

import signal
import subprocess
import sys
from pathlib import Path

import pytest

from puma_runtime.rundir import OWNER, RunDir, remove_abandoned

KILLED_RUN = """
import sys, time
from pathlib import Path
from puma_runtime.rundir import RunDir
folder = RunDir("puma-run-", Path(sys.argv[1]))
print(folder.path, flush=True)
time.sleep(60)
"""


def test_a_run_folder_is_removed_or_kept_as_its_run_ends(tmp_path: Path) -> None:
    finished, failed = RunDir("puma-run-", tmp_path), RunDir("puma-bringup-", tmp_path)
    assert (finished.path / OWNER).is_file()
    finished.remove()
    kept = failed.keep()
    assert not finished.path.exists()
    assert kept.is_dir() and not (kept / OWNER).exists()
    assert remove_abandoned(tmp_path) == []  # kept on purpose: its logs say why the run failed
    assert kept.is_dir()


def test_the_folder_of_a_killed_run_is_removed_by_the_next_one(tmp_path: Path) -> None:
    killed = subprocess.Popen([sys.executable, "-c", KILLED_RUN, str(tmp_path)],
                              stdout=subprocess.PIPE, text=True)
    try:
        assert killed.stdout is not None
        folder = Path(killed.stdout.readline().strip())
        (folder / "plant.log").write_text("…")
        running = RunDir("puma-run-", tmp_path)  # the killed run still lives: its folder stays
        assert folder.is_dir()
    finally:
        killed.send_signal(signal.SIGKILL)
        killed.wait(timeout=10)
    after = RunDir("puma-run-", tmp_path)
    assert not folder.exists()
    assert running.path.is_dir() and after.path.is_dir()  # the living runs' own
    running.remove()
    after.remove()


def test_a_run_folder_prefix_not_of_a_run_is_refused() -> None:
    with pytest.raises(ValueError, match=r"run folder prefix 'tmp-' is not one of"):
        RunDir("tmp-")
