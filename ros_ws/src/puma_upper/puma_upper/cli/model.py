"""``puma model …`` and ``puma openloop``: the plant model from the command line."""

from __future__ import annotations

import argparse


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``model`` and ``openloop`` to the ``puma`` parser."""
