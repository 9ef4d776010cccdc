"""Argument parsing shared by every ``puma`` subcommand: one-line errors, exit code 2."""

from __future__ import annotations

import argparse
import json
import math
import socket
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NoReturn

Handler = Callable[[argparse.Namespace], int]


class CliError(Exception):
    """A bad argument or input: printed as one line on stderr, exit code 2."""


class Parser(argparse.ArgumentParser):
    """ArgumentParser whose errors raise :class:`CliError` instead of printing usage."""

    def error(self, message: str) -> NoReturn:
        raise CliError(f"{self.prog}: {message}")


def finite_float(text: str) -> float:
    """argparse type: a finite float ("nan", "inf" and non-numbers are refused)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"not a finite number: {text!r}")
    return value


def positive_int(text: str) -> int:
    """argparse type: a whole number >= 1."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number >= 1, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be a whole number >= 1, got {text!r}")
    return value


def non_negative_float(text: str) -> float:
    """argparse type: a finite float ≥ 0."""
    value = finite_float(text)
    if value < 0.0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {text!r}")
    return value


def positive_float(text: str) -> float:
    """argparse type: a finite float > 0."""
    value = finite_float(text)
    if value <= 0.0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text!r}")
    return value


def check_joint_angles(flag: str, q: Sequence[float], ranges: Sequence[Sequence[float]]) -> None:
    """:class:`CliError` naming ``flag`` if an angle of ``q`` (rad) is outside its joint's
    range (``ranges``: (lower, upper) per joint, rad): the arm cannot be there."""
    for joint, (angle, (low, high)) in enumerate(zip(q, ranges, strict=True), start=1):
        if not low <= angle <= high:
            raise CliError(f"{flag}: joint {joint} at {angle:g} rad is outside its range "
                           f"{low:.4f} … {high:.4f} rad")


def check_output_directory(flag: str, path: Path | None) -> None:
    """:class:`CliError` naming ``flag`` if ``path`` exists and is not a directory (an output
    directory is created if missing); checked before any work starts."""
    if path is not None and path.exists() and not path.is_dir():
        raise CliError(f"{flag} {path} is a file; give a directory (created if missing)")


def add_safety_arguments(parser: argparse.ArgumentParser, abort_actions: tuple[str, ...]) -> None:
    """``--path-tolerance``, ``--abort-action`` and ``--watchdog-periods``: what stops a move,
    what a serious fault does to the arm, and the watchdogs' patience (``puma run`` and
    ``puma bringup``)."""
    parser.add_argument("--path-tolerance", type=non_negative_float, default=0.0, metavar="RAD",
                        help="largest |error| of a joint during a move (default 0: unchecked)")
    parser.add_argument("--abort-action", choices=abort_actions, default="hold",
                        help="after a serious fault: every joint holds (default) or brakes")
    parser.add_argument("--watchdog-periods", type=positive_int, default=3, metavar="N",
                        help="missed periods before the watchdogs act (default: the card's 3)")


#: the Foxglove WebSocket's usual port (Foxglove's *Open connection* suggests it)
VIEW_PORT = 8765


def view_port(text: str) -> int:
    """``--view PORT``: a TCP port 0..65535 (0: any free one) that this host can listen on
    now; ``ArgumentTypeError`` naming it otherwise."""
    try:
        port = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a port number: {text!r}") from None
    if not 0 <= port <= 65535:
        raise argparse.ArgumentTypeError(f"port {port} is outside 0..65535 (0: any free one)")
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        try:
            probe.bind(("127.0.0.1", port))
        except OSError as error:
            raise argparse.ArgumentTypeError(
                f"port {port} cannot be listened on ({error.strerror}); give another "
                "(0: any free one)"
            ) from None
    return port


def add_view_argument(parser: argparse.ArgumentParser) -> None:
    """``--view [PORT]``: the live view's Foxglove WebSocket server (``puma run`` and
    ``puma bringup``)."""
    parser.add_argument("--view", type=view_port, nargs="?", const=VIEW_PORT, default=None,
                        metavar="PORT",
                        help="serve a live view to Foxglove on ws://localhost:PORT "
                             f"(default port {VIEW_PORT}; docs/live-view.md)")


def print_json(document: Any) -> None:
    """Write ``document`` as one JSON object on stdout (NaN is not valid JSON: refused)."""
    json.dump(document, sys.stdout, allow_nan=False)
    sys.stdout.write("\n")
