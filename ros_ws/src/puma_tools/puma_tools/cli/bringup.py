"""``puma bringup``: bring the arm up, holding, and keep it up for goals until Ctrl-C.

The arm's graph (plant, board, three DSPs, upper level; the recorder with ``--record``) starts
one process per node (``--composed``: all in this process). Counters are preset (``--homing``:
the DSPs home first); once every DSP listens the upper level releases the brakes and the arm
holds where it is. Send goals on ``/upper/goal`` (``trajectory_msgs/JointTrajectory``) or
``/upper/goal_pose``; follow ``/upper/status``; stop, brake and release with the
``/upper/hold``, ``/upper/brake`` and ``/upper/release`` services (``std_srvs/Trigger``).

``--clock wall`` (default) runs in real time. ``--clock sim`` runs lockstep simulated time:
the plant publishes ``/clock`` and keeps stepping while the arm holds, at most ``--rate``
simulated s per wall s (default 1: real time, for your nodes on ``use_sim_time``; 0: as fast
as the loop goes).

The arm runs on your ``ROS_DOMAIN_ID`` (0 unless set), this host only; start your own nodes
from a shell that ran ``eval "$(puma env)"`` (same domain and Fast DDS profile: see
``puma env --help``).

Ctrl-C or SIGTERM stops every node cleanly, the recorder last (its file is finished), and
exits 0. Exit codes: 0 stopped; 2 bad arguments; 3 a node process ended by itself.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from puma_bringup.options import ABORT_ACTIONS, CLOCKS
from puma_dsp.laws import law_names
from puma_runtime.rundir import RunDir
from puma_tools.cli.parser import (
    add_safety_arguments,
    add_view_argument,
    finite_float,
    non_negative_float,
)
from puma_upper.start_check import DEFAULT_START_TOLERANCE

if TYPE_CHECKING:
    from puma_bringup.forkserver import ForkServer


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``bringup`` to the ``puma`` parser."""
    parser = subparsers.add_parser(
        "bringup", help="bring the arm up, holding, and wait for goals until Ctrl-C",
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--clock", choices=CLOCKS, default="wall",
                        help="wall: real time (default); sim: lockstep simulated time")
    parser.add_argument("--rate", type=non_negative_float, default=1.0, metavar="X",
                        help="sim: most simulated s per wall s (default 1; 0 = unlimited)")
    parser.add_argument("--law", choices=law_names(), default="pid")
    parser.add_argument("--homing", action=argparse.BooleanOptionalAction, default=False,
                        help="home every joint at start-up (default: counters preset)")
    parser.add_argument("--start-q", type=finite_float, nargs=3, default=(0.0, 0.0, 0.0),
                        metavar=("Q1", "Q2", "Q3"),
                        help="the arm's position at power-on, rad (default 0 0 0)")
    parser.add_argument("--start-tolerance", type=non_negative_float,
                        default=DEFAULT_START_TOLERANCE, metavar="RAD",
                        help="largest distance of a goal's first point from the arm, rad "
                             f"(default {DEFAULT_START_TOLERANCE:g}; 0 = unchecked)")
    add_safety_arguments(parser, ABORT_ACTIONS)
    add_view_argument(parser)
    parser.add_argument("--record", type=Path, metavar="BAG",
                        help="record every topic to FILE.mcap, or to a bag directory for any "
                             "other path (default: no recording)")
    parser.add_argument("--namespace", default="", metavar="NS",
                        help="the arm's namespace: its topics and services under /NS, its "
                             "clock on /NS/clock (default: the root, /upper/goal …)")
    parser.add_argument("--composed", action="store_true", help="all nodes in this process")
    parser.set_defaults(func=bringup)


def bringup(args: argparse.Namespace) -> int:
    """Bring the arm up until a signal; 0 after a clean stop."""
    from puma_bringup.forkserver import NODE_EXECUTABLES, ForkServer  # noqa: PLC0415
    from puma_tools.cli.env import arm_environment  # noqa: PLC0415 - before rclpy loads

    if args.record is not None:
        from puma_bag import BagError, check_output  # noqa: PLC0415

        try:
            check_output(args.record)
        except BagError as error:
            raise ValueError(f"--record {error}") from None
    domain = arm_environment()["ROS_DOMAIN_ID"]  # the user's (0 unless set), not a fresh one
    # The node processes' modules load in the server while this process loads its own (the
    # recorder's only when it records).
    needed = [e for e in NODE_EXECUTABLES if args.record is not None or e != "puma_recorder"]
    server = None if args.composed else ForkServer(needed)
    try:
        return _bring_up(args, domain, server)
    finally:
        if server is not None:
            server.close()


def _bring_up(args: argparse.Namespace, domain: str, server: ForkServer | None) -> int:
    from puma_bringup.arm import ArmOptions, describe_arm  # noqa: PLC0415 - imports rclpy
    from puma_bringup.launcher import Outcome, bring_up  # noqa: PLC0415

    options = ArmOptions(
        clock=args.clock, rate=args.rate, law=args.law, homing=args.homing,
        start_q=(args.start_q[0], args.start_q[1], args.start_q[2]),
        start_tolerance=args.start_tolerance,
        path_tolerance=args.path_tolerance, abort_action=args.abort_action,
        watchdog_periods=args.watchdog_periods,
    )
    specs = describe_arm(options, args.record, args.namespace)
    rundir = RunDir("puma-bringup-")  # and the folders of earlier runs that were killed go
    workdir = rundir.path

    def announce(sentence: str) -> None:
        print(f"puma bringup: {sentence}", file=sys.stderr, flush=True)

    announce(f"starting {', '.join(s.name for s in specs)} ({args.clock} time, ROS_DOMAIN_ID "
             f"{domain}); Ctrl-C stops")
    result = bring_up(specs, composed=args.composed, workdir=workdir, announce=announce,
                      server=server, view_port=args.view)
    if result.outcome is Outcome.INTERRUPTED:
        rundir.remove()
        announce("stopped" + (f"; recording: {args.record}" if args.record else ""))
        return 0
    announce(f"{result.reason}; the nodes' logs are kept in {rundir.keep()}")
    return int(result.outcome)
