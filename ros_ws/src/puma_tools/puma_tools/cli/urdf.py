"""``puma urdf``: the PUMA 560's URDF (:mod:`puma_description.urdf`) on stdout or in a file.

The same text the plant publishes on ``/robot_description``. ``--out FILE`` writes it to a new
file; an existing one is refused with one line and exit 2.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from puma_description.urdf import puma560_urdf
from puma_tools.cli.parser import CliError


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``urdf`` to the ``puma`` parser."""
    urdf = subparsers.add_parser(
        "urdf", help="the arm's URDF, generated from the DH table and the link data",
        description="The PUMA 560 as a URDF: links base_link, link1..link6, revolute joints "
        "joint1..joint6 from the DH table and joint ranges of thesis Fig. 3.1, inertials of "
        "links 1-3 from Tables 2.1/2.2 (SI units). What the plant publishes on "
        "/robot_description.",
    )
    urdf.add_argument("--out", type=Path, metavar="FILE",
                      help="write it to FILE, which must not exist (default: stdout)")
    urdf.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    text = puma560_urdf()
    if args.out is None:
        sys.stdout.write(text)
        return 0
    try:
        with args.out.open("x", encoding="utf-8") as file:
            file.write(text)
    except FileExistsError:
        raise CliError(f"{args.out} exists already, not overwriting") from None
    except OSError as error:
        raise CliError(f"--out {args.out}: {error.strerror}") from None
    return 0
