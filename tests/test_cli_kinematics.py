"""``puma fk`` and ``puma ik`` (thesis §3.1 from the command line)."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from puma_tools.cli import main
from puma_upper.kinematics import forward

# Fig. 3.1: at q = 0, T = [I | (a2 + a3, d2, d4 + d6)] = [I | (0.41148, 0.14909, 0.48932)] m
P_AT_ZERO = [0.4318 - 0.02032, 0.14909, 0.43307 + 0.05625]
Q = [0.3, -0.5, 0.8, 0.4, 0.9, -1.2]


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def angle_gap(a: list[float], b: list[float]) -> float:
    d = np.asarray(a) - np.asarray(b)
    return float(np.max(np.abs(np.arctan2(np.sin(d), np.cos(d)))))


def test_fk_json_at_q_zero_gives_identity_orientation_and_the_fig_3_1_position(
    capsys: pytest.CaptureFixture[str],
) -> None:
    code, out, _ = run(capsys, "fk", "--q", "0", "0", "0", "0", "0", "0", "--json")
    assert code == 0
    document = json.loads(out)
    expected = np.eye(4)
    expected[:3, 3] = P_AT_ZERO
    np.testing.assert_allclose(document["T"], expected, atol=1e-15)
    assert document["p"] == pytest.approx(P_AT_ZERO, abs=1e-15)


def test_fk_text_prints_the_matrix_and_the_position(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "fk", "--q", "0", "0", "0", "0", "0", "0")
    assert code == 0
    assert "p = [0.411480, 0.149090, 0.489320] m" in out


def test_ik_of_an_fk_pose_lists_eight_solutions_one_of_them_the_start(
    capsys: pytest.CaptureFixture[str],
) -> None:
    T = forward(Q)
    code, out, _ = run(capsys, "ik", "--T", *map(repr, T.ravel().tolist()), "--json")
    assert code == 0
    solutions = json.loads(out)["solutions"]
    assert [s["config"] for s in solutions] == [
        "lun", "luf", "ldn", "ldf", "run", "ruf", "rdn", "rdf",
    ]
    assert set(solutions[0]) == {"config", "q", "in_range", "degenerate"}
    assert min(angle_gap(s["q"], Q) for s in solutions) < 1e-9
    for s in solutions:
        np.testing.assert_allclose(forward(s["q"]), T, atol=1e-9)


def test_ik_xyz_rpy_in_one_configuration(capsys: pytest.CaptureFixture[str]) -> None:
    # hand 0.5 m out, 0.2 m left, 0.1 m up, pointing down (roll π)
    code, out, _ = run(
        capsys, "ik", "--xyz", "0.5", "0.2", "0.1", "--rpy", str(math.pi), "0", "0",
        "--config", "lun", "--json",
    )
    assert code == 0
    (solution,) = json.loads(out)["solutions"]
    assert solution["config"] == "lun"
    T = forward(solution["q"])
    np.testing.assert_allclose(T[:3, 3], [0.5, 0.2, 0.1], atol=1e-9)
    np.testing.assert_allclose(T[:3, 2], [0.0, 0.0, -1.0], atol=1e-9)


def test_ik_in_range_leaves_out_the_flagged_solutions(capsys: pytest.CaptureFixture[str]) -> None:
    T = forward(Q)
    _, out, _ = run(capsys, "ik", "--T", *map(repr, T.ravel().tolist()), "--json")
    every = json.loads(out)["solutions"]
    _, out, _ = run(capsys, "ik", "--T", *map(repr, T.ravel().tolist()), "--json", "--in-range")
    kept = json.loads(out)["solutions"]
    assert kept == [s for s in every if s["in_range"]]
    assert 0 < len(kept) < 8


def test_ik_nearest_returns_the_solution_nearest_near(capsys: pytest.CaptureFixture[str]) -> None:
    T = forward(Q)
    code, out, _ = run(
        capsys, "ik", "--T", *map(repr, T.ravel().tolist()), "--config", "nearest",
        "--near", *map(str, Q), "--json",
    )
    assert code == 0
    (solution,) = json.loads(out)["solutions"]
    assert solution["config"] == "ldn"
    assert angle_gap(solution["q"], Q) < 1e-9


def test_ik_text_marks_out_of_range_solutions(capsys: pytest.CaptureFixture[str]) -> None:
    T = forward(Q)
    code, out, _ = run(capsys, "ik", "--T", *map(repr, T.ravel().tolist()))
    assert code == 0
    lines = out.splitlines()
    assert len(lines) == 8
    assert lines[3].startswith("ldf") and "OUT OF RANGE" in lines[3]  # q4 = -157°


def test_ik_out_of_reach_exits_2_with_one_unreachable_line(
    capsys: pytest.CaptureFixture[str],
) -> None:
    code, out, err = run(capsys, "ik", "--xyz", "2", "0", "0")
    assert code == 2
    assert out == ""
    assert err.startswith("unreachable: ")
    assert err.count("\n") == 1
    assert "1.9952 m from the shoulder, beyond the reach 0.8653 m" in err


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["ik", "--xyz", "0.5", "0", "0", "--config", "lux"], "bad configuration 'lux'"),
        (["ik", "--xyz", "0.5", "0", "0", "--config", "nearest"], "needs --near"),
        (["ik", "--T", *["0"] * 16, "--rpy", "0", "0", "0"], "--rpy goes with --xyz"),
        (["ik", "--T", *["0"] * 16], "bottom row must be"),
        (["ik", "--xyz", "0.5", "nan", "0"], "not a finite number: 'nan'"),
        (["ik"], "one of the arguments --xyz --T is required"),
        (["fk", "--q", "0", "0", "0"], "--q: expected 6 arguments"),
    ],
)
def test_bad_input_exits_2_with_one_error_line_naming_it(
    capsys: pytest.CaptureFixture[str], argv: list[str], message: str
) -> None:
    code, _, err = run(capsys, *argv)
    assert code == 2
    assert err.startswith("error: ")
    assert err.count("\n") == 1
    assert message in err


def test_the_installed_puma_command_runs_fk() -> None:
    puma = Path(sys.executable).parent / "puma"
    result = subprocess.run(
        [str(puma), "fk", "--q", "0", "0", "0", "0", "0", "0", "--json"],
        capture_output=True, text=True, timeout=60, check=False,
    )
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout)["p"] == pytest.approx(P_AT_ZERO, abs=1e-15)
