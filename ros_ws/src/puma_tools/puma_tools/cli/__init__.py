"""The ``puma`` command line: one parser, one module per group of subcommands.

Every subcommand module exposes ``register(subparsers)``, which adds its parsers and sets
``func`` to a handler ``(args) -> exit code``. Bad arguments and bad inputs (any ``ValueError``
from the libraries, which name the bad value) print one line on stderr and exit with 2.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence

from puma_tools.cli import (
    bringup,
    env,
    evaluate,
    identify,
    info,
    kinematics,
    model,
    plan,
    replay,
    report,
    run,
)
from puma_tools.cli.parser import CliError, Parser

SUBCOMMAND_MODULES = (
    model, kinematics, plan, run, bringup, env, replay, info, report, evaluate, identify,
)


def build_parser() -> argparse.ArgumentParser:
    """The full ``puma`` parser with every subcommand registered."""
    parser = Parser(prog="puma", description="PUMA 560 controller emulation (Gibbs 1991).")
    subparsers = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    for module in SUBCOMMAND_MODULES:
        module.register(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``puma``; returns the process exit code."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        code: int = args.func(args)
    except (CliError, ValueError) as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # the reader went away (``puma info … | head``): stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    return code


if __name__ == "__main__":
    sys.exit(main())
