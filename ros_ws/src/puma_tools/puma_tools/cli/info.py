"""``puma info BAG``: what a recording holds, like ``ros2 bag info`` (no ROS needed).

BAG is an ``.mcap`` file or a bag directory (``metadata.yaml`` and the MCAP file it names).
Duration, start and end (log time, UTC; simulated time in lockstep runs), message count per
topic with its type and rate, chunk compression. A file a killed run left behind is read up to
its last complete chunk and the output says how much was recovered (exit 0); a file that is not
MCAP, or is cut short inside its header, and a directory that is not a readable bag directory
are refused with one sentence (exit 2).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from puma_analysis.baginfo import bag_info, format_info, open_recording
from puma_tools.cli.parser import print_json


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``info`` to the ``puma`` parser."""
    parser = subparsers.add_parser(
        "info", help="summarise a recording (duration, topics, counts, rates)",
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("file", type=Path, metavar="BAG",
                        help="the recording: an .mcap file or a bag directory")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(func=info)


def info(args: argparse.Namespace) -> int:
    """Handler of ``puma info``."""
    with open_recording(args.file) as bag:
        summary = bag_info(bag)
    if args.json:
        print_json(summary.as_dict())
    else:
        print(format_info(summary))
    return 0


__all__ = ["info", "register"]
