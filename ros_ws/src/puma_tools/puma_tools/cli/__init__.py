"""The ``puma`` command line: one parser, one module per group of subcommands.

Every subcommand module exposes ``register(subparsers)``, which adds its parsers and sets
``func`` to a handler ``(args) -> exit code``. Only the module of the subcommand given is
imported (each imports the libraries it runs: all of them take ≈ 0.3 s before any command
starts); ``puma --help`` and an unknown subcommand register them all. Bad arguments and bad
inputs (any ``ValueError`` from the libraries, which name the bad value) print one line on
stderr and exit with 2; a file the system will not let it read or write (no permission, a
directory where a file belongs) prints one line and exits with 1; Ctrl-C (SIGINT) prints
``interrupted`` and exits with 130.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from collections.abc import Sequence

from puma_tools.cli.parser import CliError, Parser

COMMANDS = {
    "model": "model", "openloop": "model", "fk": "kinematics", "ik": "kinematics",
    "urdf": "urdf", "plan": "plan", "run": "run", "bringup": "bringup", "env": "env",
    "replay": "replay", "info": "info", "report": "report", "evaluate": "evaluate",
    "identify": "identify",
}
"""Each subcommand, in ``puma --help``'s order, and the module of this package that registers it."""


def build_parser(argv: Sequence[str] = ()) -> argparse.ArgumentParser:
    """The ``puma`` parser for the command line ``argv``: only the subcommand it names
    registered, or every one when it names none that exists."""
    parser = Parser(prog="puma", description="PUMA 560 controller emulation (Gibbs 1991).")
    subparsers = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    command = next((word for word in argv if not word.startswith("-")), "")
    modules = [COMMANDS[command]] if command in COMMANDS else dict.fromkeys(COMMANDS.values())
    for module in modules:
        importlib.import_module(f"puma_tools.cli.{module}").register(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``puma``; returns the process exit code."""
    argv = sys.argv[1:] if argv is None else argv
    parser = build_parser(argv)
    try:
        args = parser.parse_args(argv)
        code: int = args.func(args)
    except (CliError, ValueError) as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:  # Ctrl-C or SIGINT: what was finished is kept (a campaign's cache)
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader went away (``puma info … | head``): stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except OSError as error:  # a file that cannot be read or written: no permission, …
        where = f"{error.filename}: " if error.filename else ""
        print(f"error: {where}{error.strerror or error}", file=sys.stderr)
        return 1
    return code


if __name__ == "__main__":
    sys.exit(main())
