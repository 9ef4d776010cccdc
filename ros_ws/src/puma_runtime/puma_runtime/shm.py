"""Fast DDS shared-memory segments that killed processes leave behind (no ROS import).

Every Fast DDS participant maps a segment ``/dev/shm/fastrtps_<16 hex>`` (0.55 MB with the
shipped profile) and holds an exclusive ``flock`` on its lock file ``<segment>_el`` for as long
as it lives (Fast DDS's ``RobustExclusiveLock``). A participant that exits removes both; one
killed with SIGKILL cannot, and nothing else does, so each such kill leaves 0.55 MB of shared
memory until the machine restarts. A segment whose lock file anyone can lock is such a zombie:
what ``fastdds shm clean`` (not shipped in the PyPI wheels) removes.

``puma run`` removes the zombies created during its run (:func:`remove_zombie_segments`),
which are those of the node processes it, or an injected fault, killed. The shared-memory
*ports* (``fastrtps_port<N>``) are left alone: there is one per port number, reused by the
next process given that number, so they do not pile up.
"""

from __future__ import annotations

import fcntl
import os
import re
import time
from pathlib import Path

SHM_DIR = Path("/dev/shm")
_LOCK_FILE = re.compile(r"^fastrtps_[0-9a-z]{16}_el$")
#: a lock file younger than this is left alone: its creator may not have locked it yet
MIN_AGE_S = 1.0


def flock_held(path: Path) -> bool:
    """Whether some process holds an exclusive or shared ``flock`` on ``path``."""
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return True  # gone or unreadable: not ours to judge
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        return True
    finally:
        os.close(fd)  # closing releases the lock taken here
    return False


def zombie_segments(
    directory: Path = SHM_DIR, *, since_s: float = 0.0, now_s: float | None = None
) -> list[Path]:
    """The participant segments in ``directory`` whose owner has died, by name, that were
    created (lock file's mtime, s since the epoch) at or after ``since_s`` and at least
    :data:`MIN_AGE_S` before ``now_s`` (default: now)."""
    latest = (time.time() if now_s is None else now_s) - MIN_AGE_S
    try:
        names = sorted(os.listdir(directory))
    except OSError:
        return []
    zombies = []
    for name in names:
        if not _LOCK_FILE.match(name):
            continue
        lock = directory / name
        try:
            created = lock.stat().st_mtime
        except OSError:
            continue
        if since_s <= created <= latest and not flock_held(lock):
            zombies.append(directory / name.removesuffix("_el"))
    return zombies


def remove_zombie_segments(directory: Path = SHM_DIR, *, since_s: float = 0.0) -> list[Path]:
    """Remove each of :func:`zombie_segments` (the segment and its lock file); return them."""
    zombies = zombie_segments(directory, since_s=since_s)
    for segment in zombies:
        segment.unlink(missing_ok=True)
        segment.with_name(segment.name + "_el").unlink(missing_ok=True)
    return zombies


__all__ = ["MIN_AGE_S", "SHM_DIR", "flock_held", "remove_zombie_segments", "zombie_segments"]
