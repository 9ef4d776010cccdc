"""``puma env``: the environment the arm's nodes run in, as shell ``export`` lines.

``eval "$(puma env)"`` gives a shell, and every ROS 2 node started from it, what ``puma
bringup`` gives the arm: this host only (``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``), the
same ``ROS_DOMAIN_ID`` (0 unless set), and the project's Fast DDS profile. A node of another
profile makes each arm process that first sends to it wait up to a third of that node's
shared-memory health-check timeout (Fast DDS's default 1000 ms: 333 ms), which trips the
card's 15 ms watchdog; with the project's profile the wait is at most 50 ms.
"""

from __future__ import annotations

import argparse
import os
import shlex

VARIABLES = (
    "ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE", "AMENT_PREFIX_PATH",
    "RMW_FASTRTPS_PUBLICATION_MODE", "FASTRTPS_DEFAULT_PROFILES_FILE",
)


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``env`` to the ``puma`` parser."""
    parser = subparsers.add_parser(
        "env", help="print the arm's environment as export lines (eval \"$(puma env)\")",
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.set_defaults(func=env)


def arm_environment() -> dict[str, str]:
    """The variables of :data:`VARIABLES` as ``puma bringup`` sets them for the arm (this
    process's environment is changed the same way)."""
    from puma_runtime.isolation import isolate  # noqa: PLC0415 - sets os.environ

    os.environ.setdefault("ROS_DOMAIN_ID", "0")  # the user's domain, as every ROS 2 node's
    isolate(keep_domain=True)
    return {name: os.environ[name] for name in VARIABLES if name in os.environ}


def env(args: argparse.Namespace) -> int:
    """Print one ``export NAME=value`` line per variable."""
    for name, value in arm_environment().items():
        print(f"export {name}={shlex.quote(value)}")
    return 0
