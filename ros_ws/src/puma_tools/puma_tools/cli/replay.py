"""``puma replay BAG``: republish a recording with its timing, types and QoS.

Like ``ros2 bag play`` (which is not on PyPI): the player node runs in this process, on the
``ROS_DOMAIN_ID`` set in the environment (else a free one is claimed), and publishes every
recorded topic raw at its recorded time / rate, with ``/clock`` from the log time (drop the
recording's own; ``--no-clock`` replays the recorded ``/clock`` instead). While it plays:
``ros2 param set /player paused true`` (``rate 2.0``, ``seek_s 3.0``, ``loop true``).

BAG is an ``.mcap`` file or a bag directory. A truncated recording (a killed run) is replayed
as far as it is readable, with a warning.
Messages published before a subscriber has matched are lost to it: give ``--delay`` for
late joiners, or ``--start-paused`` and resume when the graph is up.

Exit codes: 0 played to the end; 2 bad arguments, a file that is not MCAP or a directory that
is not a readable bag directory; 130 interrupted.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from puma_bag import BagReader, resolve_recording
from puma_bag.replay import ReplayOptions, parse_remap, plan_replay
from puma_tools.cli.parser import CliError, finite_float, positive_float

INTERRUPTED = 130


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``replay`` to the ``puma`` parser."""
    parser = subparsers.add_parser(
        "replay", help="republish a recording (like ros2 bag play)",
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("file", type=Path, metavar="BAG",
                        help="the recording: an .mcap file or a bag directory")
    parser.add_argument("-r", "--rate", type=positive_float, default=1.0,
                        help="playback speed (> 0; default 1 = as recorded)")
    parser.add_argument("-l", "--loop", action="store_true", help="play again from the start")
    parser.add_argument("--topics", nargs="+", default=[], metavar="TOPIC",
                        help="only these topics (names or regular expressions)")
    parser.add_argument("--exclude", nargs="+", default=[], metavar="TOPIC",
                        help="not these topics (names or regular expressions)")
    parser.add_argument("--start-offset", type=finite_float, default=0.0, metavar="S",
                        help="start S s after the first message")
    parser.add_argument("--duration", "--playback-duration", type=positive_float, metavar="S",
                        help="play S s of the recording (default: to the end)")
    parser.add_argument("-d", "--delay", type=finite_float, default=0.0, metavar="S",
                        help="wait S wall seconds before the first message")
    parser.add_argument("-p", "--start-paused", action="store_true",
                        help="start paused (ros2 param set /player paused false)")
    parser.add_argument("-m", "--remap", nargs="+", default=[], metavar="OLD:=NEW",
                        help="publish topic OLD as NEW")
    parser.add_argument("--clock", action=argparse.BooleanOptionalAction, default=True,
                        help="publish /clock from the log time (default; drops the recorded "
                        "/clock)")
    parser.add_argument("--clock-hz", type=positive_float, default=100.0, metavar="HZ",
                        help="/clock messages per wall second (default 100)")
    parser.add_argument("--progress", action=argparse.BooleanOptionalAction, default=True,
                        help="progress line on stderr (default on)")
    parser.set_defaults(func=run)


def _parameters(args: argparse.Namespace) -> dict[str, Any]:
    """The player node's parameters (lists only when given: an empty list has no ROS type)."""
    parameters: dict[str, Any] = {
        "path": str(args.file), "rate": args.rate, "loop": args.loop,
        "start_offset": args.start_offset, "duration": args.duration or 0.0,
        "delay": args.delay, "start_paused": args.start_paused, "clock": args.clock,
        "clock_hz": args.clock_hz, "progress": args.progress,
    }
    for name in ("topics", "exclude", "remap"):
        if getattr(args, name):
            parameters[name] = list(getattr(args, name))
    return parameters


def run(args: argparse.Namespace) -> int:
    """Handler of ``puma replay``."""
    path = resolve_recording(args.file)  # a bag directory: its MCAP file, or one sentence
    if not path.is_file():
        raise CliError(f"{path} does not exist or is not a file")
    options = ReplayOptions(  # a bad option is refused before DDS starts (exit 2)
        rate=args.rate, loop=args.loop, topics=tuple(args.topics), exclude=tuple(args.exclude),
        start_offset=args.start_offset, duration=args.duration, delay=args.delay,
        start_paused=args.start_paused, remap=tuple(parse_remap(r) for r in args.remap),
        clock=args.clock, clock_hz=args.clock_hz,
    )
    try:
        with BagReader(path) as reader:  # NotMcapError (a ValueError): one sentence, exit 2
            plan_replay(reader.topics, reader.start_time_ns, reader.end_time_ns, options)
            from puma_runtime.isolation import isolate  # noqa: PLC0415 - before rclpy loads

            isolate(keep_domain=True)
            from puma_bringup.nodes.player import replay  # noqa: PLC0415 - imports rclpy

            result = replay(_parameters(args), reader=reader)
    except KeyboardInterrupt:  # before the player's own handler (reading, importing)
        print("interrupted", file=sys.stderr)
        return INTERRUPTED
    if not result.finished:
        print(f"interrupted: {result.summary}", file=sys.stderr)
        return INTERRUPTED
    print(f"{args.file}: {result.summary}")
    return 0


__all__ = ["register", "run"]
