"""Process-wide isolation for the test suite.

Every test process (the main pytest process, each xdist worker, and every subprocess it
starts, which inherits the environment) gets a DDS domain of its own, so that integration
tests running at the same time on this machine cannot cross-talk:

- ``ROS_DOMAIN_ID``: a domain id in 1..100 held with an exclusive ``flock`` on a lock file in
  the temp directory for the life of the process, so two concurrent processes never share one.
- ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``: Fast DDS stays on this host.
- ``AMENT_PREFIX_PATH``: the wheels do not set it; rclpy's ``ament_index_python`` needs it.

The per-test timeout is pytest-timeout's ``timeout`` in pyproject.toml (nothing hangs).
"""

from __future__ import annotations

import fcntl
import os
import sys
import tempfile
from pathlib import Path
from typing import IO

_DOMAIN_IDS = range(1, 101)
_held_locks: list[IO[str]] = []  # kept open (and locked) until the process exits


def claim_domain_id() -> int:
    """Lock and return the first free domain id; raise RuntimeError when all are taken."""
    for domain in _DOMAIN_IDS:
        path = Path(tempfile.gettempdir()) / f"puma560-ros-domain-{domain}.lock"
        handle = path.open("w")
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            handle.close()
            continue
        _held_locks.append(handle)
        return domain
    raise RuntimeError(f"no free ROS_DOMAIN_ID in {_DOMAIN_IDS.start}..{_DOMAIN_IDS.stop - 1}")


def pytest_configure() -> None:
    """Isolate DDS for this process before any test imports rclpy."""
    os.environ["ROS_DOMAIN_ID"] = str(claim_domain_id())
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    os.environ.setdefault("AMENT_PREFIX_PATH", sys.prefix)
    os.environ.setdefault("MPLBACKEND", "Agg")
