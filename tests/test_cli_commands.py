"""``puma`` registers only the subcommand it is given; its help and its refusals name them all."""

from __future__ import annotations

import subprocess
import sys

import pytest

from puma_tools.cli import COMMANDS, main

_MODULES_AFTER = """
import sys
from puma_tools.cli import build_parser
build_parser(sys.argv[1:])
print(" ".join(sorted(m for m in sys.modules if m.startswith("puma_tools.cli."))))
"""


@pytest.mark.parametrize(("argv", "modules"), [
    (["env"], "puma_tools.cli.env puma_tools.cli.parser"),
    (["openloop", "--test", "1a"], "puma_tools.cli.model puma_tools.cli.parser"),
    (["--help"], " ".join(sorted({f"puma_tools.cli.{m}" for m in [*COMMANDS.values(), "parser"]}))),
    (["runn"], " ".join(sorted({f"puma_tools.cli.{m}" for m in [*COMMANDS.values(), "parser"]}))),
])
def test_the_parser_imports_only_the_module_of_the_subcommand_given(
    argv: list[str], modules: str,
) -> None:
    out = subprocess.run([sys.executable, "-c", _MODULES_AFTER, *argv], capture_output=True,
                         text=True, timeout=60, check=True)
    assert out.stdout.split("\n")[0] == modules


def test_help_lists_every_subcommand(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        main(["--help"])
    usage = capsys.readouterr().out.split("\n\n")[0]
    assert "{" + ",".join(COMMANDS) + "}" in usage.replace("\n", "").replace(" ", "")


def test_an_unknown_subcommand_is_refused_naming_the_valid_ones(
    capsys: pytest.CaptureFixture[str],
) -> None:
    assert main(["runn"]) == 2
    valid = ", ".join(repr(command) for command in COMMANDS)
    assert f"invalid choice: 'runn' (choose from {valid})" in capsys.readouterr().err
