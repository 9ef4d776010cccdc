"""Every number a ``puma`` flag takes refuses non-numbers and non-finite values in one line.

Swept over the parser itself, so a flag added later is covered: each option whose type reads
a number gets NaN, ±inf, a word and a number too large for a float, and must exit 2 with one
line naming the flag, before anything runs. (Values that are numbers but out of range are each
command's to refuse: ``test_bad_input_cli.py``.)
"""

from __future__ import annotations

import argparse
from collections.abc import Iterator

import pytest

from puma_tools.cli import build_parser, main
from puma_tools.cli.parser import finite_float, non_negative_float, positive_float, positive_int

#: every refusal well within 10 s (a hang or a long computation before it fails the row)
pytestmark = pytest.mark.timeout(10)

NUMBER_TYPES = (finite_float, non_negative_float, positive_float, positive_int, int, float)
BAD = ("nan", "inf", "-inf", "abc", "1e400")


def _commands(parser: argparse.ArgumentParser, path: tuple[str, ...] = ()) -> Iterator[
        tuple[tuple[str, ...], argparse.ArgumentParser]]:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from _commands(sub, (*path, name))
                yield (*path, name), sub


def _number_flags() -> list[tuple[tuple[str, ...], str, int]]:
    found = []
    for path, parser in _commands(build_parser()):
        for action in parser._actions:
            if action.option_strings and action.type in NUMBER_TYPES:
                nargs = action.nargs if isinstance(action.nargs, int) else 1
                found.append((path, "/".join(action.option_strings), nargs))
    return found


FLAGS = _number_flags()


def test_the_sweep_finds_the_number_flags_of_every_command() -> None:
    commands = {path[0] for path, _, _ in FLAGS}
    assert {"plan", "run", "bringup", "openloop", "model", "fk", "ik", "replay"} <= commands
    assert len(FLAGS) >= 40


@pytest.mark.parametrize("value", BAD)
@pytest.mark.parametrize(("path", "flag", "nargs"), FLAGS,
                         ids=lambda v: " ".join(v) if isinstance(v, tuple) else str(v))
def test_a_number_flag_refuses_a_value_that_is_no_finite_number(
    path: tuple[str, ...], flag: str, nargs: int, value: str,
    capsys: pytest.CaptureFixture[str],
) -> None:
    code = main([*path, flag.rsplit("/", maxsplit=1)[-1], *[value] * nargs])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and err.startswith("error: ") and f"argument {flag}" in err, err
