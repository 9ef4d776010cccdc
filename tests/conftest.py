"""Process-wide isolation for the test suite.

Every test process (the main pytest process, each xdist worker, and every subprocess it
starts, which inherits the environment) gets a DDS domain of its own, so that integration
tests running at the same time on this machine cannot cross-talk:

- ``ROS_DOMAIN_ID``: a domain id in 1..100 held with an exclusive ``flock`` on a lock file in
  the temp directory for the life of the process, so two concurrent processes never share one.
- ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``: Fast DDS stays on this host.
- ``AMENT_PREFIX_PATH``: the wheels do not set it; rclpy's ``ament_index_python`` needs it.

The per-test timeout is pytest-timeout's ``timeout`` in pyproject.toml (nothing hangs). At
the end, the Fast DDS shared-memory segments of the processes tests killed during the session
are removed (:mod:`puma_runtime.shm`), so repeated runs leave nothing in ``/dev/shm``.
"""

from __future__ import annotations

import os
import time

from puma_runtime.isolation import claim_domain_id, isolate
from puma_runtime.shm import remove_zombie_segments

_STARTED_S = time.time()


def pytest_configure() -> None:
    """Isolate DDS for this process before any test imports rclpy."""
    isolate(keep_domain=False)
    os.environ.setdefault("MPLBACKEND", "Agg")


def pytest_sessionfinish() -> None:
    """Remove the segments of the node processes killed during the session."""
    remove_zombie_segments(since_s=_STARTED_S)


__all__ = ["claim_domain_id"]
