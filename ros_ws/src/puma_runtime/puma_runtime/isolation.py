"""DDS isolation of a run or a test process (no ROS import: set before rclpy starts).

- ``ROS_DOMAIN_ID``: :func:`claim_domain_id` locks a domain id in 1..100 with an exclusive
  ``flock`` on a file in the temp directory, held until the process exits, so two concurrent
  runs or test processes on this machine never share one.
- ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``: Fast DDS stays on this host (``SUBNET`` for a
  graph split across hosts, ``puma run --nodes … --discovery subnet``).
- ``AMENT_PREFIX_PATH``: the PyPI wheels do not set it; rclpy's ``ament_index_python`` needs it.
- ``RMW_FASTRTPS_PUBLICATION_MODE=SYNCHRONOUS`` (unless set): Fast DDS sends from the
  publishing thread instead of waking a sender thread for each message.
- ``FASTRTPS_DEFAULT_PROFILES_FILE`` (LOCALHOST, unless set): :data:`FASTDDS_PROFILE`, which
  gives the shared-memory ports a 150 ms health-check timeout (Fast DDS's default: 1000 ms), so
  another process's first send to an idle port waits at most 50 ms (the file says why). SUBNET
  drops the shipped profile if inherited (a user's own is kept).
"""

from __future__ import annotations

import fcntl
import os
import sys
import tempfile
from pathlib import Path
from typing import IO

DOMAIN_IDS = range(1, 101)
FASTDDS_PROFILE = Path(__file__).parent / "data" / "fastdds.xml"
_PROFILES_FILE = "FASTRTPS_DEFAULT_PROFILES_FILE"  # Fast DDS 2.x reads its default profile here
_held_locks: list[IO[str]] = []  # kept open (and locked) until the process exits


def claim_domain_id() -> int:
    """Lock and return the first free domain id; raise RuntimeError when all are taken."""
    for domain in DOMAIN_IDS:
        path = Path(tempfile.gettempdir()) / f"puma560-ros-domain-{domain}.lock"
        handle = path.open("w")
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            handle.close()
            continue
        _held_locks.append(handle)
        return domain
    raise RuntimeError(f"no free ROS_DOMAIN_ID in {DOMAIN_IDS.start}..{DOMAIN_IDS.stop - 1}")


DISCOVERY_RANGES = ("LOCALHOST", "SUBNET")


def isolate(*, keep_domain: bool, discovery: str = "LOCALHOST") -> int:
    """Set the isolation (and transport) variables in ``os.environ``, which children inherit;
    return the domain id.

    ``keep_domain``: keep a ``ROS_DOMAIN_ID`` already set (a user's or a test's choice)
    instead of claiming a fresh one. ``discovery``: ``LOCALHOST`` (this host only) or
    ``SUBNET`` (the hosts of the local network: a graph split across machines).
    """
    if discovery not in DISCOVERY_RANGES:
        raise ValueError(f"discovery range {discovery!r} is not one of {DISCOVERY_RANGES}")
    if not (keep_domain and os.environ.get("ROS_DOMAIN_ID")):
        os.environ["ROS_DOMAIN_ID"] = str(claim_domain_id())
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = discovery
    os.environ.setdefault("AMENT_PREFIX_PATH", sys.prefix)
    os.environ.setdefault("RMW_FASTRTPS_PUBLICATION_MODE", "SYNCHRONOUS")
    if discovery == "LOCALHOST":
        os.environ.setdefault(_PROFILES_FILE, str(FASTDDS_PROFILE))
    elif os.environ.get(_PROFILES_FILE) == str(FASTDDS_PROFILE):
        # Inherited from a LOCALHOST parent. The profile lists shared memory only, and on
        # SUBNET rmw adds no transports of its own: no UDP, so no other host.
        del os.environ[_PROFILES_FILE]
    return int(os.environ["ROS_DOMAIN_ID"])


__all__ = ["DISCOVERY_RANGES", "DOMAIN_IDS", "FASTDDS_PROFILE", "claim_domain_id", "isolate"]
