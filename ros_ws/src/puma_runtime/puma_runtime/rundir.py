"""The temporary folder of a graph run (its nodes' logs, parameters), removed however it ends.

``puma run`` and ``puma bringup`` write each node's log and the parameters file into a fresh
folder in the temporary directory (``puma-run-*``, ``puma-bringup-*``). The run holds an
exclusive ``flock`` on the folder's ``.owner`` file for as long as it lives. It removes the
folder when it ends well, and keeps it (the lock file removed, the user told where) when it does
not: the logs say why. A run killed with SIGKILL can do neither; its lock dies with it, and the
next run removes the folder (:func:`remove_abandoned`), as it removes the killed processes'
shared-memory segments (:mod:`puma_runtime.shm`).
"""

from __future__ import annotations

import fcntl
import os
import shutil
import tempfile
from pathlib import Path

from puma_runtime.shm import flock_held

PREFIXES = ("puma-run-", "puma-bringup-")
OWNER = ".owner"


def remove_abandoned(directory: Path | None = None) -> list[Path]:
    """Remove the run folders in ``directory`` (default: the temporary directory) whose run
    died without removing or keeping them (an unlocked ``.owner``); the folders removed."""
    root = Path(tempfile.gettempdir()) if directory is None else directory
    removed = []
    for prefix in PREFIXES:
        for folder in sorted(root.glob(f"{prefix}*")):
            owner = folder / OWNER
            if owner.is_file() and not flock_held(owner):
                shutil.rmtree(folder, ignore_errors=True)
                removed.append(folder)
    return removed


class RunDir:
    """A fresh run folder, locked by this process until :meth:`remove` or :meth:`keep`."""

    def __init__(self, prefix: str, directory: Path | None = None) -> None:
        if prefix not in PREFIXES:
            raise ValueError(f"run folder prefix {prefix!r} is not one of {PREFIXES}")
        remove_abandoned(directory)
        self.path = Path(tempfile.mkdtemp(prefix=prefix, dir=directory))
        self._fd: int | None = os.open(self.path / OWNER, os.O_CREAT | os.O_RDWR, 0o644)
        fcntl.flock(self._fd, fcntl.LOCK_EX)

    def _release(self) -> None:
        if self._fd is not None:
            os.close(self._fd)  # closing releases the lock
            self._fd = None

    def remove(self) -> None:
        """The run ended well: the folder goes."""
        self._release()
        shutil.rmtree(self.path, ignore_errors=True)

    def keep(self) -> Path:
        """The run did not end well: the folder stays for its logs (no longer a run's, so no
        later run removes it); its path."""
        (self.path / OWNER).unlink(missing_ok=True)
        self._release()
        return self.path


__all__ = ["OWNER", "PREFIXES", "RunDir", "remove_abandoned"]
