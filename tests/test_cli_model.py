"""``puma model linear|hold`` and ``puma openloop`` as a user runs them."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from puma_tools.cli import main

PUMA = Path(sys.executable).with_name("puma")


def run_json(capsys: pytest.CaptureFixture[str], argv: list[str]) -> dict[str, object]:
    assert main(argv) == 0
    document: dict[str, object] = json.loads(capsys.readouterr().out)
    return document


def test_model_linear_json_has_each_joints_coefficients_and_zoh(
    capsys: pytest.CaptureFixture[str],
) -> None:
    document = run_json(capsys, ["model", "linear", "--json"])
    assert document["h"] == 0.005
    joints = document["joints"]
    assert isinstance(joints, list)
    assert [j["joint"] for j in joints] == [1, 2, 3]
    assert joints[1]["b"] == pytest.approx(225.9552, rel=1e-6)
    # Reference: G2 poles 1, 0.90312, 0.20899.
    assert joints[1]["zoh"]["poles"] == pytest.approx([1.0, 0.90312, 0.20899], abs=1e-5)
    assert set(joints[0]["zoh"]) >= {"gain", "zeros", "poles"}


def test_model_hold_json_gives_the_holding_volts(capsys: pytest.CaptureFixture[str]) -> None:
    document = run_json(capsys, ["model", "hold", "--q", "0", "0", "0", "--json"])
    assert document["q"] == [0.0, 0.0, 0.0]
    assert document["volts"] == pytest.approx([0.0, -13.693, 0.0281], abs=1e-3)


def test_openloop_json_and_plot(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    plot = tmp_path / "fall.png"
    document = run_json(capsys, ["openloop", "--volts", "0", "0", "0", "--duration", "1",
                                 "--json", "--plot", str(plot)])
    final_q = document["final_q"]
    assert isinstance(final_q, list)
    assert final_q[1] == pytest.approx(0.44, abs=0.01)  # test 2a: the arm falls
    assert len(document["t"]) == 201  # type: ignore[arg-type]
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_openloop_hold_keeps_the_arm_at_rest(capsys: pytest.CaptureFixture[str]) -> None:
    document = run_json(capsys, ["openloop", "--hold", "--duration", "0.5", "--json"])
    final_q = document["final_q"]
    assert isinstance(final_q, list)
    assert max(abs(v) for v in final_q) < 1e-9


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["openloop", "--volts", "0", "nan", "0", "--duration", "1"], "not a finite number"),
        (["openloop", "--volts", "0", "0", "0", "--duration", "-1"], "must be > 0"),
        (["model", "hold", "--q", "0", "0"], "expected 3 arguments"),
        (["model"], "required"),
        (["nonsense"], "invalid choice"),
    ],
)
def test_bad_arguments_exit_2_with_one_line(
    capsys: pytest.CaptureFixture[str], argv: list[str], needle: str
) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and needle in err


def test_the_installed_puma_command_runs_and_exits_2_on_bad_input() -> None:
    ok = subprocess.run([str(PUMA), "model", "hold", "--q", "0", "0", "0", "--json"],
                        capture_output=True, text=True, timeout=60, check=False)
    assert ok.returncode == 0, ok.stderr
    assert json.loads(ok.stdout)["volts"][1] == pytest.approx(-13.693, abs=1e-3)
    bad = subprocess.run([str(PUMA), "openloop", "--duration", "1"], capture_output=True,
                         text=True, timeout=60, check=False)
    assert bad.returncode == 2
    assert bad.stderr.count("\n") == 1
